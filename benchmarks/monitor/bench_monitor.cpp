// Cost of drivecal-monitor's real-time path (docs/monitor.md, "Cost"; issue 5 §8).
//   build/<dir>/benchmarks/monitor/bench_monitor [--benchmark_repetitions=5]
// The machine: three seed-like axes with 11-state Kalman compensators
// (tests/estimation/estimation_fixture.cpp) and the spindle; the virtual process: the monitor
// tests' synthetic program (tests/monitor/synthetic_process.cpp: rapid, linear cut, arc, cut at
// twice the load). The scope data (two seconds at 10 kHz in the cut, made by the tests'
// synthetic_sample) is generated once, untimed.
//   BM_SampleProcessorProcess: one sample through every per-sample stage (estimation, tracking,
//     breakage, baseline, wear, chatter with its FFT every hop, control window, run-log row).
//   BM_BlockToOverrideDecision: one S_OD block (32 samples) processed, then the control stage's
//     decision from the newest window (the feed controller's step); the time from a block's
//     arrival to the override value, without the network.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "drivecal/afc/feed_controller.hpp"
#include "drivecal/afc/limits.hpp"
#include "drivecal/monitor/sample_processor.hpp"
#include "estimation/estimation_fixture.hpp"
#include "monitor_fixture.hpp"
#include "synthetic_process.hpp"

namespace {

using namespace drivecal;
using namespace drivecal::monitor;
constexpr double kRate = 10000.0;

const profile::Profile& machine_profile() {
  static const profile::Profile p = estimation::testing::three_axis_profile(kRate);
  return p;
}

const process::ProcessData& process_data() {
  static const process::ProcessData d = testing::synthetic_process();
  return d;
}

SampleProcessorOptions options() {
  SampleProcessorOptions o;
  estimation::SpindleParameters spindle;
  spindle.torque_constant_Nm_per_A = 0.3;
  spindle.inertia_kgm2 = 0.012;
  o.spindle = spindle;
  return o;
}

std::vector<RawSample> scope_data() {
  std::vector<RawSample> data;
  data.reserve(static_cast<std::size_t>(2 * kRate));
  for (int k = 0; k < static_cast<int>(2 * kRate); ++k) {
    data.push_back(
        testing::synthetic_sample(process_data(), 2.0 + k / kRate, 1.0, machine_profile()));
  }
  return data;
}

void BM_SampleProcessorProcess(benchmark::State& state) {
  SampleProcessor processor(machine_profile(), process_data(), options());
  const std::vector<RawSample> data = scope_data();
  std::size_t k = 0;
  for (auto _ : state) {
    processor.process(data[k]);
    benchmark::ClobberMemory();
    if (++k == data.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SampleProcessorProcess);

void BM_BlockToOverrideDecision(benchmark::State& state) {
  constexpr std::size_t kBlock = 32;  // samples per S_OD block
  SampleProcessor processor(machine_profile(), process_data(), options());
  afc::FeedController controller(afc::FeedControllerOptions{});
  const afc::ToolLimits limits = afc::LimitsTable{}.for_tool(1);
  controller.select_tool(limits, 400.0);
  const std::vector<RawSample> data = scope_data();
  const auto& states = process_data().states;
  std::vector<afc::VirtualLoad> upcoming(64);
  std::size_t k = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < kBlock; ++i) {
      processor.process(data[k]);
      if (++k == data.size()) k = 0;
    }
    const ControlWindow w = processor.latest_window();
    std::size_t n = 0;
    for (std::size_t i = w.state_index; i < states.size() && n < upcoming.size(); ++i, ++n) {
      upcoming[n] = afc::make_virtual_load(
          limits.quantity, states.t_nominal_s[i], states.engaged[i] != 0,
          states.peak_resultant_N[i], states.mean_resultant_N[i], states.resultant_gain_N_per_m[i],
          states.mean_torque_Nm[i], states.torque_gain_Nm_per_m[i], states.feed_per_tooth_m[i]);
    }
    afc::ControlInput in;
    in.t_s = w.t_s;
    in.upcoming = std::span<const afc::VirtualLoad>(upcoming.data(), n);
    in.has_measurement = w.has_resultant;
    in.measured_load = w.peak_resultant_N;
    if (n > 0) in.measured_state = upcoming[0];
    in.measured_feed_ratio = w.feed_ratio;
    in.effective_override = 1.0;
    benchmark::DoNotOptimize(controller.step(in));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BlockToOverrideDecision)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
