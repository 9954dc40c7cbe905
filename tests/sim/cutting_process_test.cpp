// The machine's cutting process: agreement with the milling force model when true = nominal,
// forces on the tables (motor current) and spindle, the dynamometer, scripted breakage, tip
// loss, wear and chatter, and failures (fixture, unknown tool).

#include "drivecal/sim/cutting_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

#include "allocation_guard.hpp"
#include "cutting_fixture.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/cutting/milling_force.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::sim {
namespace {

using namespace drivecal::sim::testing;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRpm = 1000.0;
constexpr double kFeedPerTooth_m = 0.2e-3;

// Samples of one run, taken after every step while the true X position lies in a window.
struct Record {
  std::vector<double> t_s, angle_rad, x_mm;
  std::vector<Eigen::Vector3d> force_N, dynamometer_N;
  std::vector<double> torque_Nm, x_current_A, spindle_current_A, deflection_y_m;
  void add(const Machine& m) {
    const CuttingSignals& c = m.signals().cutting;
    t_s.push_back(m.time_s());
    angle_rad.push_back(m.spindle().true_angle_rad());
    x_mm.push_back(true_x_mm(m));
    force_N.emplace_back(c.force_on_workpiece_N[0], c.force_on_workpiece_N[1],
                         c.force_on_workpiece_N[2]);
    dynamometer_N.emplace_back(c.dynamometer_N[0], c.dynamometer_N[1], c.dynamometer_N[2]);
    torque_Nm.push_back(c.torque_Nm);
    x_current_A.push_back(m.signals().axes[0].nominal_current_A);
    spindle_current_A.push_back(m.signals().spindle.nominal_current_A);
    deflection_y_m.push_back(c.tool_tip_deflection_m[1]);
    feed_m.push_back(c.feed_per_tooth_m);
    speed.push_back(m.spindle().true_speed_rad_per_s());
  }
  std::vector<double> feed_m, speed;
  // Index range [first, last) of whole spindle revolutions.
  std::pair<std::size_t, std::size_t> whole_revolutions() const {
    std::vector<std::size_t> starts;
    for (std::size_t i = 1; i < angle_rad.size(); ++i) {
      if (std::floor(angle_rad[i] / kTwoPi) != std::floor(angle_rad[i - 1] / kTwoPi)) {
        starts.push_back(i);
      }
    }
    if (starts.size() < 2) return {0, 0};
    return {starts.front(), starts.back()};
  }
  template <class F>
  double mean(std::size_t a, std::size_t b, F f) const {
    double s = 0.0;
    for (std::size_t i = a; i < b; ++i) s += f(i);
    return s / static_cast<double>(b - a);
  }
};

// Runs the slot program and records while x_lo <= true X <= x_hi (mm). `at_x` is called once
// when X first passes at_x_mm (events).
Record run_slot(Machine& m, double x_lo, double x_hi, double x_end = 60.0,
                const std::function<void(Machine&)>& at_x = {}, double at_x_mm = 1e9) {
  load_and_start(m, slot_program(x_end, kRpm));
  Record r;
  bool called = false;
  run_until(
      m, 60.0,
      [&] {
        return m.signals().program_state != ProgramState::kRunning || true_x_mm(m) > x_hi + 0.5;
      },
      [&] {
        const double x = true_x_mm(m);
        if (!called && at_x && x >= at_x_mm) {
          at_x(m);
          called = true;
        }
        if (x >= x_lo && x <= x_hi && m.signals().block_number == 60) r.add(m);
      });
  return r;
}

TEST(CuttingProcess, MeanForcesPerRevolutionMatchTheVirtualModelWhenTrueEqualsNominal) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  const Record r = run_slot(m, 20.0, 40.0);
  const auto [a, b] = r.whole_revolutions();
  ASSERT_GT(b, a + 10000) << "too few whole revolutions";
  // The engagement of the steady slot: full immersion, 4 mm deep.
  const cutting::Engagement& e = m.cutting()->engagement();
  EXPECT_NEAR(e.axial_depth_m, 4e-3, 0.3e-3);
  EXPECT_NEAR(e.radial_depth_m, 20e-3, 0.6e-3);
  const cutting::MillingForceModel model(d20(), al7075());
  const cutting::RevolutionForces expected =
      model.revolution(e, Eigen::Vector2d(kFeedPerTooth_m, 0.0), kRpm * kTwoPi / 60.0, 64);
  const Eigen::Vector3d expected_wp = -expected.mean_force_N;
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();
  for (std::size_t i = a; i < b; ++i) measured += r.force_N[i];
  measured /= static_cast<double>(b - a);
  const double scale = expected_wp.head<2>().norm();
  EXPECT_NEAR(r.mean(a, b, [&](std::size_t i) { return r.feed_m[i]; }), kFeedPerTooth_m,
              0.002 * kFeedPerTooth_m);
  ASSERT_GT(scale, 100.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(measured(i), expected_wp(i), 0.03 * scale) << "component " << i;
  }
  const double torque = r.mean(a, b, [&](std::size_t i) { return r.torque_Nm[i]; });
  EXPECT_NEAR(torque, expected.mean_torque_Nm, 0.03 * expected.mean_torque_Nm);
}

TEST(CuttingProcess, CuttingForcesReachTheFeedMotorAndTheSpindleCurrents) {
  const MachineDefinition d = ideal_cutting_machine();
  Machine cut(d);
  cut.set_up_job(slot_job());
  Machine air(d);  // same seed and program, no job: the same friction and noise
  const Record rc = run_slot(cut, 20.0, 40.0);
  const Record ra = run_slot(air, 20.0, 40.0);
  const std::size_t n = std::min(rc.t_s.size(), ra.t_s.size());
  ASSERT_GT(n, 20000u);
  const double force = rc.mean(0, n, [&](std::size_t i) { return rc.force_N[i].x(); });
  const double di = rc.mean(0, n, [&](std::size_t i) { return rc.x_current_A[i]; }) -
                    ra.mean(0, n, [&](std::size_t i) { return ra.x_current_A[i]; });
  const AxisDefinition& x = d.axes[0];
  // T_c = F·l/(2π·η) held by K_t·i (contract eq. 2).
  const double expected =
      physics::torque_from_force_Nm(force, x.screw.lead_mm, x.screw.efficiency) /
      x.motor.torque_constant_Nm_per_A;
  ASSERT_GT(std::abs(expected), 0.05);
  EXPECT_NEAR(di, expected, 0.05 * std::abs(expected) + 0.005);
  const double torque = rc.mean(0, n, [&](std::size_t i) { return rc.torque_Nm[i]; });
  const double dis = rc.mean(0, n, [&](std::size_t i) { return rc.spindle_current_A[i]; }) -
                     ra.mean(0, n, [&](std::size_t i) { return ra.spindle_current_A[i]; });
  EXPECT_NEAR(dis, torque / d.spindle.motor.torque_constant_Nm_per_A,
              0.05 * torque / d.spindle.motor.torque_constant_Nm_per_A);
}

TEST(CuttingProcess, TheDynamometerMeasuresTheForceOnTheWorkpiece) {
  MachineDefinition d = ideal_cutting_machine();
  d.cutting.dynamometer.noise_std_N = 0.5;
  Machine m(d);
  m.set_up_job(slot_job());
  const Record r = run_slot(m, 20.0, 30.0);
  const auto [a, b] = r.whole_revolutions();
  ASSERT_GT(b, a);
  for (int k = 0; k < 3; ++k) {
    const double truth = r.mean(a, b, [&](std::size_t i) { return r.force_N[i](k); });
    const double measured = r.mean(a, b, [&](std::size_t i) { return r.dynamometer_N[i](k); });
    EXPECT_NEAR(measured, truth, 0.5 + 0.005 * std::abs(truth)) << k;
  }
  // Sample by sample it follows the force within its 3 kHz bandwidth and noise.
  double err = 0.0, ref = 0.0;
  for (std::size_t i = a; i < b; ++i) {
    err += (r.dynamometer_N[i] - r.force_N[i]).squaredNorm();
    ref += r.force_N[i].squaredNorm();
  }
  EXPECT_LT(std::sqrt(err / ref), 0.1);
}

// Once-per-revolution harmonic of |F_xy| over [a, b), relative to its mean: about 0 when every
// tooth cuts the same chip (no runout), large when one tooth does not cut.
double once_per_revolution(const Record& r, std::size_t a, std::size_t b) {
  std::complex<double> c = 0.0;
  double mean = 0.0;
  for (std::size_t i = a; i < b; ++i) {
    const double f = r.force_N[i].head<2>().norm();
    c += f * std::polar(1.0, -r.angle_rad[i]);
    mean += f;
  }
  return 2.0 * std::abs(c) / mean;
}

double peak_resultant(const Record& r, std::size_t a, std::size_t b) {
  double p = 0.0;
  for (std::size_t i = a; i < b; ++i) p = std::max(p, r.force_N[i].head<2>().norm());
  return p;
}

TEST(CuttingProcess, ABrokenToothLeavesItsChipToTheNextTooth) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  CuttingEvent breakage;
  breakage.type = CuttingEventType::kToothBreakage;
  breakage.tooth = 1;
  const Record r = run_slot(
      m, 20.0, 40.0, 60.0, [&](Machine& mm) { mm.add_cutting_event(breakage); }, 30.0);
  std::size_t split = 0;
  while (split < r.x_mm.size() && r.x_mm[split] < 30.0) ++split;
  ASSERT_GT(split, 20000u);
  EXPECT_LT(once_per_revolution(r, 0, split), 0.05);
  EXPECT_GT(once_per_revolution(r, split + 2000, r.x_mm.size()), 0.5);
  // The intact tooth now takes both chips: its peak force about doubles.
  EXPECT_GT(peak_resultant(r, split + 2000, r.x_mm.size()), 1.6 * peak_resultant(r, 0, split));
  EXPECT_EQ(m.signals().cutting.events_fired, 1);
}

TEST(CuttingProcess, LosingTheToolTipDropsTheForceToZero) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  CuttingEvent now;
  now.type = CuttingEventType::kTipLoss;
  const Record r = run_slot(
      m, 20.0, 40.0, 60.0, [&](Machine& mm) { mm.add_cutting_event(now); }, 30.0);
  std::size_t split = 0;
  while (split < r.x_mm.size() && r.x_mm[split] < 30.0) ++split;
  const double before =
      r.mean(0, split, [&](std::size_t i) { return r.force_N[i].head<2>().norm(); });
  const double after = r.mean(split + 10, r.x_mm.size(),
                              [&](std::size_t i) { return r.force_N[i].head<2>().norm(); });
  EXPECT_GT(before, 200.0);
  EXPECT_LT(after, 0.01 * before);
  EXPECT_FALSE(m.signals().cutting.engaged);
}

TEST(CuttingProcess, FlankWearGrowsTheForceWithCuttingTime) {
  MachineDefinition d = ideal_cutting_machine();
  d.cutting.wear = {30.0, 3.0};  // exaggerated so that a few seconds show it
  Machine m(d);
  m.set_up_job(slot_job());
  const Record r = run_slot(m, 15.0, 45.0);
  const std::size_t n = r.x_mm.size();
  ASSERT_GT(n, 40000u);
  const double early =
      r.mean(0, n / 5, [&](std::size_t i) { return r.force_N[i].head<2>().norm(); });
  const double late =
      r.mean(n - n / 5, n, [&](std::size_t i) { return r.force_N[i].head<2>().norm(); });
  EXPECT_GT(late, 1.1 * early);
  const double t_cut = m.cutting()->cutting_time_s(1);
  EXPECT_GT(t_cut, 4.0);
  EXPECT_NEAR(m.signals().cutting.edge_factor, 1.0 + 30.0 * t_cut / 60.0, 0.01);
  EXPECT_NEAR(m.signals().cutting.cutting_factor, 1.0 + 3.0 * t_cut / 60.0, 0.01);
}

// Largest spectral line of x (sampled at fs) in [f_lo, f_hi], skipping ±guard Hz around the
// harmonics of f_tooth.
std::pair<double, double> peak_away_from_harmonics(const std::vector<double>& x, double fs,
                                                   double f_lo, double f_hi, double f_tooth,
                                                   double guard) {
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double best = 0.0, best_f = 0.0;
  for (double f = f_lo; f <= f_hi; f += 2.0) {
    const double h = std::round(f / f_tooth) * f_tooth;
    if (std::abs(f - h) < guard) continue;
    std::complex<double> s = 0.0;
    const std::complex<double> w = std::polar(1.0, -kTwoPi * f / fs);
    std::complex<double> z = 1.0;
    for (double v : x) {
      s += (v - mean) * z;
      z *= w;
    }
    if (std::abs(s) > best) {
      best = std::abs(s);
      best_f = f;
    }
  }
  return {best_f, best / static_cast<double>(x.size())};
}

double rms_detrended(const std::vector<double>& x, std::size_t a, std::size_t b) {
  double m = 0.0;
  for (std::size_t i = a; i < b; ++i) m += x[i];
  m /= static_cast<double>(b - a);
  double s = 0.0;
  for (std::size_t i = a; i < b; ++i) s += (x[i] - m) * (x[i] - m);
  return std::sqrt(s / static_cast<double>(b - a));
}

TEST(CuttingProcess, DefaultToolTipModeKeepsTheFigureThreeSlotStableAndALooseHolderDoesNot) {
  const MachineDefinition d = default_machine();
  const double kr = al7075().Krc_N_per_m2 / al7075().Ktc_N_per_m2;
  const double stable =
      zero_order_critical_depth_m(d.cutting.tool_tip.x, d.cutting.tool_tip.y, 2,
                                  al7075().Ktc_N_per_m2 * 1.15, kr, 0.0, std::numbers::pi);
  EXPECT_GT(stable, 2.0 * 4e-3) << "the 4 mm slot must keep a safety factor of 2";
  auto loose = [&](ToolTipModeDefinition m) {
    m.stiffness_N_per_m *= d.cutting.chatter_event.stiffness_factor;
    m.natural_frequency_hz *= std::sqrt(d.cutting.chatter_event.stiffness_factor);
    m.damping_ratio = d.cutting.chatter_event.damping_ratio;
    return m;
  };
  const double unstable =
      zero_order_critical_depth_m(loose(d.cutting.tool_tip.x), loose(d.cutting.tool_tip.y), 2,
                                  al7075().Ktc_N_per_m2 * 0.85, kr, 0.0, std::numbers::pi);
  EXPECT_LT(unstable, 0.8 * 4e-3);
  // For a single lightly damped mode the floor scales with k·ζ (the most negative real part of
  // the FRF is −1/(4kζ(1+ζ))): halving the damping about halves it.
  ToolTipModeDefinition half = d.cutting.tool_tip.x;
  half.damping_ratio *= 0.5;
  const double floor_half = zero_order_critical_depth_m(half, half, 2, al7075().Ktc_N_per_m2 * 1.15,
                                                        kr, 0.0, std::numbers::pi);
  EXPECT_NEAR(floor_half / stable, 0.5, 0.05);
}

TEST(CuttingProcess, AChatterEventGrowsAVibrationNearTheLoosenedToolTipMode) {
  MachineDefinition d = ideal_cutting_machine();
  d.cutting.tool_tip.rigid = false;
  const double fs = d.step_rate_hz;
  const double f_tooth = kRpm / 60.0 * 2.0;
  const double f_loose = d.cutting.tool_tip.x.natural_frequency_hz *
                         std::sqrt(d.cutting.chatter_event.stiffness_factor);

  Machine stable(d);
  stable.set_up_job(slot_job());
  const Record rs = run_slot(stable, 20.0, 32.0);

  Machine chatter(d);
  CuttingJob job = slot_job();
  chatter.set_up_job(job);
  CuttingEvent loosen;
  loosen.type = CuttingEventType::kChatter;
  const Record rc = run_slot(
      chatter, 20.0, 32.0, 60.0, [&](Machine& mm) { mm.add_cutting_event(loosen); }, 22.0);
  EXPECT_TRUE(chatter.signals().cutting.chatter);
  ASSERT_EQ(chatter.signals().program_state, ProgramState::kRunning)
      << chatter.cutting_error() << " fault " << static_cast<int>(chatter.signals().fault)
      << " axis " << chatter.signals().fault_axis << " x " << true_x_mm(chatter);

  const std::size_t n = std::min(rs.t_s.size(), rc.t_s.size());
  ASSERT_GT(n, 30000u);
  const std::size_t w = 6000;  // 0.3 s windows
  // Stable: the forced vibration does not grow.
  EXPECT_LT(rms_detrended(rs.deflection_y_m, n - w, n),
            1.3 * rms_detrended(rs.deflection_y_m, n / 2 - w, n / 2));
  // Chatter: grows well above the stable cut's and peaks near the loosened mode, away from the
  // tooth-passing harmonics.
  const double rms_stable = rms_detrended(rs.deflection_y_m, n - w, n);
  const double rms_chatter = rms_detrended(rc.deflection_y_m, n - w, n);
  EXPECT_GT(rms_chatter, 5.0 * rms_stable);
  std::vector<double> fy_c(w), fy_s(w);
  for (std::size_t i = 0; i < w; ++i) {
    fy_c[i] = rc.dynamometer_N[n - w + i].y();
    fy_s[i] = rs.dynamometer_N[n - w + i].y();
  }
  const auto [f_peak, a_peak] =
      peak_away_from_harmonics(fy_c, fs, 0.5 * f_loose, 2.0 * f_loose, f_tooth, 6.0);
  const auto [f_stable, a_stable] =
      peak_away_from_harmonics(fy_s, fs, 0.5 * f_loose, 2.0 * f_loose, f_tooth, 6.0);
  EXPECT_GT(f_peak, 0.9 * f_loose);
  EXPECT_LT(f_peak, 1.3 * f_loose);
  EXPECT_GT(a_peak, 10.0 * a_stable) << "stable line at " << f_stable << " Hz";
}

TEST(CuttingProcess, CuttingIntoTheFixtureStopsTheProgramWithAnError) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  const std::string program =
      "%PLUNGE G71 *\nN10 G90 *\nN20 T1 M6 *\nN30 S3000 M3 *\nN40 G00 X50 Y0 Z5 *\n"
      "N50 G01 Z-25 F300 *\nN60 M30 *\nN99999 %PLUNGE G71 *\n";
  load_and_start(m, program);
  run_until(m, 20.0, [&] { return m.signals().program_state != ProgramState::kRunning; });
  EXPECT_EQ(m.signals().program_state, ProgramState::kError);
  EXPECT_EQ(m.signals().fault, MachineFault::kCutting);
  EXPECT_FALSE(m.cutting_error().empty());
  EXPECT_LT(true_x_mm(m), 51.0);
  // The machine keeps running (stepping) without the cut.
  for (int i = 0; i < 2000; ++i) m.step();
  EXPECT_TRUE(std::isfinite(m.signals().axes[2].position_mm));
}

TEST(CuttingProcess, RefusesAProgramThatCallsAToolOutsideTheJob) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  std::string program = slot_program(30.0);
  program.replace(program.find("T1"), 2, "T7");
  m.load_program(nc::parse_program(program, "SLOT.I", m.setpoint_mm()));
  try {
    m.cycle_start();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("T7"), std::string::npos) << e.what();
  }
}

TEST(CuttingProcess, WithoutAToolInTheSpindleNothingIsCut) {
  Machine m(ideal_cutting_machine());
  m.set_up_job(slot_job());
  std::string program = slot_program(30.0);
  program.replace(program.find("T1 M6"), 5, "T0   ");
  load_and_start(m, program);
  double peak = 0.0;
  run_until(
      m, 30.0, [&] { return m.signals().program_state != ProgramState::kRunning; },
      [&] { peak = std::max(peak, std::abs(m.signals().cutting.force_on_workpiece_N[1])); });
  EXPECT_EQ(m.signals().program_state, ProgramState::kFinished);
  EXPECT_EQ(peak, 0.0);
  EXPECT_NEAR(m.cutting()->workpiece().removed_volume_m3(), 0.0, 1e-12);
}

TEST(CuttingProcess, TheForceOfAStepNeedsNoAllocationBetweenEngagementUpdates) {
  MachineDefinition d = ideal_cutting_machine();
  d.cutting.tool_tip.rigid = false;
  d.cutting.engagement.max_period_s = 0.1;
  Machine m(d);
  m.set_up_job(slot_job());
  load_and_start(m, slot_program(40.0));
  run_until(m, 30.0, [&] { return true_x_mm(m) > 20.0; });
  ASSERT_TRUE(m.signals().cutting.engaged)
      << m.cutting_error() << " x=" << true_x_mm(m) << " block=" << m.signals().block_number
      << " updates=" << m.cutting()->engagement_updates();
  long quiet_steps = 0;
  for (int k = 0; k < 200; ++k) {
    const auto before = m.cutting()->engagement_updates();
    long allocations = 0;
    {
      test::AllocationCounter counter;
      m.step();
      allocations = counter.count();
    }
    if (m.cutting()->engagement_updates() == before) {
      ++quiet_steps;
      EXPECT_EQ(allocations, 0);
    }
  }
  EXPECT_GT(quiet_steps, 150);
}

TEST(CuttingProcess, TrueCoefficientsDifferFromNominalByTheSeedsFactors) {
  const MachineDefinition d = default_machine();
  const CoefficientFactors f = resolved_coefficient_factors(d);
  for (double x : {f.Ktc, f.Krc, f.Kac, f.Kte, f.Kre, f.Kae}) {
    EXPECT_GE(std::abs(x - 1.0), 0.03 - 1e-12);
    EXPECT_LE(std::abs(x - 1.0), 0.15 + 1e-12);
  }
  Machine m(d);
  m.set_up_job(slot_job());
  EXPECT_DOUBLE_EQ(m.cutting()->true_coefficients().Ktc_N_per_m2, f.Ktc * al7075().Ktc_N_per_m2);
  MachineDefinition other = d;
  other.seed = 2;
  EXPECT_NE(resolved_coefficient_factors(other).Ktc, f.Ktc);
  EXPECT_EQ(resolved_coefficient_factors(d).Ktc, f.Ktc);  // deterministic
}

}  // namespace
}  // namespace drivecal::sim
