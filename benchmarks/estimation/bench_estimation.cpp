// Per-sample cost of drivecal::estimation (docs/estimation.md, "Cost"; issue 5 §8).
//   build/<dir>/benchmarks/estimation/bench_estimation [--benchmark_repetitions=5]
// The profile: three seed-like axes (modes 40/64/175 Hz) with the Kalman compensator of
// docs/compensator.md §4–§6 and its band limit (F1), 11 states each, designed in
// tests/estimation/estimation_fixture.cpp; the spindle with inertia and LuGre bearing friction.
// The scope data (one second at 10 kHz: 150 Hz load ripple, slow reversals through standstill,
// every other sample with a nominal acceleration) is generated once, untimed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "drivecal/estimation/force_estimator.hpp"
#include "estimation/estimation_fixture.hpp"

namespace {

using namespace drivecal;
using namespace drivecal::estimation;
constexpr double kRate = 10000.0;

ForceEstimatorOptions options() {
  ForceEstimatorOptions o;
  SpindleParameters spindle;
  spindle.torque_constant_Nm_per_A = 0.9;
  spindle.inertia_kgm2 = 0.012;
  spindle.friction = physics::LuGreParameters{};
  o.spindle = spindle;
  return o;
}

std::vector<ScopeSample> scope_data() {
  std::vector<ScopeSample> data(static_cast<std::size_t>(kRate));
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double t = static_cast<double>(k) / kRate;
    ScopeSample& s = data[k];
    for (int a = 0; a < 3; ++a) {
      s.axes[a].current_A = 0.6 + 0.4 * std::sin(2 * M_PI * 150.0 * t + a);
      s.axes[a].velocity_rad_per_s = 15.0 * std::sin(2 * M_PI * 0.5 * t + a);
      if (k % 2 == 0) {
        s.axes[a].nominal_acceleration_rad_per_s2 = 15.0 * M_PI * std::cos(2 * M_PI * 0.5 * t + a);
      }
    }
    s.spindle = {9.0 + std::sin(2 * M_PI * 66.6 * t), 209.4, std::nullopt};
  }
  return data;
}

const profile::Profile& machine_profile() {
  static const profile::Profile p = estimation::testing::three_axis_profile(kRate);
  return p;
}

// One scope sample of the whole machine: three axes, spindle, Cartesian mapping.
void BM_ForceEstimatorStep(benchmark::State& state) {
  ForceEstimator estimator(machine_profile(), options());
  const std::vector<ScopeSample> data = scope_data();
  std::size_t k = 0;
  for (auto _ : state) {
    const ForceEstimate& e = estimator.step(data[k]);
    benchmark::DoNotOptimize(e.tool_tip_force_N.data());
    if (++k == data.size()) k = 0;
  }
  state.counters["states_per_axis"] = estimator.axis(0).compensator().state_count();
  // Share of one core at 10 kHz: CPU time per sample × 10⁴ /s (the counter is
  // time / (value · iterations) with value = 1/10⁴ s).
  state.counters["core_share_at_10kHz"] = benchmark::Counter(
      1.0 / kRate, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_ForceEstimatorStep);

// One feed axis alone.
void BM_AxisForceEstimatorStep(benchmark::State& state) {
  AxisForceEstimator estimator(machine_profile().axis("X"), kRate);
  const std::vector<ScopeSample> data = scope_data();
  std::size_t k = 0;
  for (auto _ : state) {
    const AxisEstimate e = estimator.step(data[k].axes[0]);
    benchmark::DoNotOptimize(e.force_N);
    if (++k == data.size()) k = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_AxisForceEstimatorStep);

// A scope block of 1000 samples (what the runtime's processing stage gets per block).
void BM_ForceEstimatorBlock(benchmark::State& state) {
  ForceEstimator estimator(machine_profile(), options());
  const std::vector<ScopeSample> data = scope_data();
  std::size_t k = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i) {
      benchmark::DoNotOptimize(estimator.step(data[k]).tool_tip_force_N.data());
      if (++k == data.size()) k = 0;
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 1000);
}
BENCHMARK(BM_ForceEstimatorBlock);

}  // namespace

BENCHMARK_MAIN();
