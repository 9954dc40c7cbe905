#include "drivecal/sim/impulse_hammer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "drivecal/core/error.hpp"

namespace drivecal::sim {
namespace {

struct Record {
  std::vector<double> table_N;  // step means on the hit axis
  std::vector<double> sensor_N;
};

Record record(ImpulseHammer& hammer, int axis, double step_s, double duration_s) {
  Record r;
  const int n = static_cast<int>(std::lround(duration_s / step_s));
  for (int k = 0; k < n; ++k) {
    hammer.step(k * step_s);
    r.table_N.push_back(hammer.table_force_N(axis));
    r.sensor_N.push_back(hammer.sensor_N());
  }
  return r;
}

double impulse(const std::vector<double>& f, double step_s) {
  double s = 0.0;
  for (double x : f) s += x * step_s;
  return s;
}

// Number of separate pulses (runs above `threshold`).
int pulses(const std::vector<double>& f, double threshold) {
  int count = 0;
  bool above = false;
  for (double x : f) {
    if (!above && x > threshold) ++count;
    above = x > threshold;
  }
  return count;
}

MachineDefinition quiet() {
  MachineDefinition d = default_machine();
  d.switches = {true, false, false};
  d.hammer.pulse_width_spread = 0.0;
  return d;
}

TEST(ImpulseHammer, HalfSinePulseHasItsWidthAndImpulse) {
  MachineDefinition d = quiet();
  d.hammer.tip = "rubber";  // half-sine, 3 ms
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 1);
  const HammerHit hit = hammer.schedule({0, 300.0, false, false, {}}, 0.0);
  EXPECT_EQ(hit.tip, "rubber");
  EXPECT_DOUBLE_EQ(hit.pulse_width_s, 0.003);
  const Record r = record(hammer, 0, d.step_s(), 0.02);
  // ∫ F̂ sin(πt/τ) dt = 2 F̂ τ/π.
  EXPECT_NEAR(impulse(r.table_N, d.step_s()), 2 * 300.0 * 0.003 / std::numbers::pi, 1e-4);
  EXPECT_NEAR(*std::max_element(r.table_N.begin(), r.table_N.end()), 300.0, 1.0);
  // Contact time: steps with force.
  long steps = std::count_if(r.table_N.begin(), r.table_N.end(), [](double f) { return f > 0; });
  EXPECT_NEAR(steps * d.step_s(), 0.003, 2 * d.step_s());
  EXPECT_EQ(pulses(r.sensor_N, 30.0), 1);
  EXPECT_NEAR(*std::max_element(r.sensor_N.begin(), r.sensor_N.end()), 300.0, 6.0);
}

TEST(ImpulseHammer, HertzPulseIsShorterForHarderHits) {
  const MachineDefinition d = quiet();  // hard plastic: 0.6 ms at 500 N
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 1);
  const HammerHit soft = hammer.schedule({0, 100.0, false, false, {}}, 0.0);
  const HammerHit hard = hammer.schedule({0, 1600.0, false, false, {}}, 0.0);
  EXPECT_GT(hard.start_s, soft.start_s + soft.pulse_width_s);  // the operator swings again later
  EXPECT_NEAR(soft.pulse_width_s, 0.0006 * std::pow(100.0 / 500.0, -1.0 / 6.0), 1e-12);
  EXPECT_NEAR(hard.pulse_width_s, 0.0006 * std::pow(1600.0 / 500.0, -1.0 / 6.0), 1e-12);
  EXPECT_LT(hard.pulse_width_s, soft.pulse_width_s);
}

TEST(ImpulseHammer, HertzShapeIsASmoothSymmetricPulse) {
  EXPECT_EQ(pulse_shape(PulseShape::kHertz, 0.0), 0.0);
  EXPECT_EQ(pulse_shape(PulseShape::kHertz, 1.0), 0.0);
  EXPECT_NEAR(pulse_shape(PulseShape::kHertz, 0.5), 1.0, 1e-4);
  for (double u : {0.1, 0.25, 0.4}) {
    EXPECT_NEAR(pulse_shape(PulseShape::kHertz, u), pulse_shape(PulseShape::kHertz, 1.0 - u), 1e-3);
  }
  // The force goes with the deflection to the 3/2: close to sin^{3/2}, more peaked than a
  // half-sine, so its area is smaller.
  double area = 0.0, area_sine = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double u = (k + 0.5) / 1000.0;
    area += pulse_shape(PulseShape::kHertz, u) / 1000.0;
    area_sine += pulse_shape(PulseShape::kHalfSine, u) / 1000.0;
    EXPECT_NEAR(pulse_shape(PulseShape::kHertz, u), std::pow(std::sin(std::numbers::pi * u), 1.5),
                0.03);
  }
  EXPECT_NEAR(area_sine, 2.0 / std::numbers::pi, 1e-6);
  EXPECT_GT(area, 0.5);
  EXPECT_LT(area, 0.56);
}

TEST(ImpulseHammer, DoubleHitShowsASecondWeakerPulse) {
  const MachineDefinition d = quiet();
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 5);
  const HammerHit hit = hammer.schedule({1, 500.0, true, false, {}}, 0.0);
  ASSERT_TRUE(hit.double_hit);
  EXPECT_GE(hit.second_start_s - hit.start_s, d.hammer.double_hit_delay_min_s);
  EXPECT_LE(hit.second_start_s - hit.start_s, d.hammer.double_hit_delay_max_s);
  EXPECT_GE(hit.second_peak_force_N, d.hammer.double_hit_ratio_min * 500.0);
  EXPECT_LE(hit.second_peak_force_N, d.hammer.double_hit_ratio_max * 500.0);
  const Record r = record(hammer, 1, d.step_s(), 0.02);
  EXPECT_EQ(pulses(r.table_N, 20.0), 2);
  EXPECT_EQ(pulses(r.sensor_N, 20.0), 2);
}

TEST(ImpulseHammer, OverloadClipsTheSensorAtFullScaleForSeveralSamples) {
  MachineDefinition d = default_machine();  // noise and quantisation on
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 9);
  const HammerHit hit = hammer.schedule({0, {}, false, true, {}}, 0.0);
  EXPECT_TRUE(hit.overload);
  EXPECT_GE(hit.peak_force_N, d.hammer.overload_factor_min * d.hammer.sensor_full_scale_N);
  const Record r = record(hammer, 0, d.step_s(), 0.01);
  const double fs = d.hammer.sensor_full_scale_N;
  const long clipped = std::count(r.sensor_N.begin(), r.sensor_N.end(), fs);
  EXPECT_GE(clipped, 3);  // several samples flat at full scale
  EXPECT_LE(*std::max_element(r.sensor_N.begin(), r.sensor_N.end()), fs);
  // The table still feels the whole force.
  EXPECT_GT(*std::max_element(r.table_N.begin(), r.table_N.end()), 1.2 * fs);
}

TEST(ImpulseHammer, RandomSwingsAreOccasionallyDoubleOrOverloaded) {
  MachineDefinition d = default_machine();
  d.hammer.double_hit_probability = 0.2;
  d.hammer.overload_probability = 0.1;
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 3);
  int doubles = 0, overloads = 0;
  std::vector<double> peaks;
  for (int k = 0; k < 400; ++k) {
    const HammerHit hit = hammer.schedule({0, {}, {}, {}, {}}, k * 1.0);
    doubles += hit.double_hit;
    overloads += hit.overload;
    if (!hit.overload) peaks.push_back(hit.peak_force_N);
    hammer.step(k * 1.0 + 0.5);  // drop the finished pulses
  }
  EXPECT_NEAR(doubles / 400.0, 0.2, 0.06);
  EXPECT_NEAR(overloads / 400.0, 0.1, 0.05);
  std::sort(peaks.begin(), peaks.end());
  EXPECT_NEAR(peaks[peaks.size() / 2], d.hammer.peak_force_N, 0.1 * d.hammer.peak_force_N);
}

TEST(ImpulseHammer, DefaultOperatorHitsLikeAMachineToolModalHammerWithinTheSensorRange) {
  // A machine-tool modal hammer (PCB 086D05 class) hits with 1-5 kN; the sensor's range leaves
  // ordinary hits unclipped, so only the deliberate overloads clip.
  MachineDefinition d = default_machine();
  EXPECT_GE(d.hammer.peak_force_N, 1000.0);
  EXPECT_LE(d.hammer.peak_force_N, 5000.0);
  d.hammer.overload_probability = 0.0;
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 17);
  std::vector<double> peaks;
  for (int k = 0; k < 400; ++k) {
    const HammerHit hit = hammer.schedule({0, {}, false, {}, {}}, k * 1.0);
    EXPECT_FALSE(hit.overload) << hit.peak_force_N;
    peaks.push_back(hit.peak_force_N);
    hammer.step(k * 1.0 + 0.5);
  }
  std::sort(peaks.begin(), peaks.end());
  EXPECT_NEAR(peaks[200], d.hammer.peak_force_N, 0.1 * d.hammer.peak_force_N);
  EXPECT_LT(peaks.back(), 0.5 * d.hammer.sensor_full_scale_N);
  EXPECT_GT(peaks[380] / peaks[20], 1.8);  // still the operator's log-normal spread (σ 0.25)
}

TEST(ImpulseHammer, SensorReadsInTheContractSign) {
  MachineDefinition d = quiet();
  d.hammer.direction = -1.0;  // hitting from the other side: pushes toward positive
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 1);
  hammer.schedule({2, 400.0, false, false, {}}, 0.0);
  const Record r = record(hammer, 2, d.step_s(), 0.005);
  EXPECT_LT(*std::min_element(r.sensor_N.begin(), r.sensor_N.end()), -350.0);
  EXPECT_LT(*std::min_element(r.table_N.begin(), r.table_N.end()), -350.0);
  EXPECT_EQ(hammer.table_force_N(0), 0.0);
}

TEST(ImpulseHammer, RejectsBadSwings) {
  const MachineDefinition d = quiet();
  ImpulseHammer hammer(d.hammer, d.analog_input, d.switches, d.step_s(), 1);
  EXPECT_THROW(hammer.schedule({5, {}, {}, {}, {}}, 0.0), InputError);
  EXPECT_THROW(hammer.schedule({0, {}, {}, {}, std::string("wood")}, 0.0), InputError);
  EXPECT_THROW(hammer.schedule({0, -3.0, {}, {}, {}}, 0.0), InputError);
}

}  // namespace
}  // namespace drivecal::sim
