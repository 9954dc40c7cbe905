// The per-sample stage (docs/monitor.md, "Pipeline"): allocation-free processing of scope samples
// through estimation, tracking, detectors and logging; control windows at the control period;
// the live feed ratio; the first-seen time of each block.

#include "drivecal/monitor/sample_processor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "allocation_counter.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "monitor_fixture.hpp"
#include "synthetic_process.hpp"

namespace drivecal::monitor {
namespace {

using testing::synthetic_process;
using testing::synthetic_sample;
using testing::three_axis_profile;

SampleProcessorOptions options() {
  SampleProcessorOptions o;
  estimation::SpindleParameters spindle;
  spindle.torque_constant_Nm_per_A = 0.3;
  o.spindle = spindle;
  return o;
}

TEST(SampleProcessor, PublishesAControlWindowEveryControlPeriodAtTheMachinesFeedRatio) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  SampleProcessor p(profile, data, options());
  EXPECT_GT(p.estimate_delay_s(), 0.0);
  EXPECT_EQ(p.latest_window().sequence, 0u);
  const double override_fraction = 0.6;
  for (int k = 0; k < 30000; ++k) {  // 3 s: inside N30 at 60 %
    p.process(synthetic_sample(data, 2.0 + k * 1e-4, override_fraction, profile));
  }
  const ControlWindow w = p.latest_window();
  EXPECT_EQ(w.sequence, 30u);
  EXPECT_EQ(w.block_number, 30);
  EXPECT_TRUE(w.located);
  EXPECT_TRUE(w.aligned_found);
  EXPECT_EQ(w.tool, 1);
  // Live path speed over the virtual path speed: the override (first-order filter settled).
  EXPECT_NEAR(w.feed_ratio, override_fraction, 0.01);
  EXPECT_TRUE(w.has_torque);
  EXPECT_EQ(p.stats().samples, 30000u);
  EXPECT_EQ(p.stats().located, 30000u);
  EXPECT_EQ(p.stats().invalid_samples, 0u);
  // The reference state lags the live one by the estimate's delay (at 60 %: 0.6·τ_c nominal).
  EXPECT_LE(w.aligned_index, w.state_index);
  EXPECT_LE(w.state_index - w.aligned_index, 2u);
}

TEST(SampleProcessor, RecordsWhenEachBlockWasFirstReached) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  SampleProcessor p(profile, data, options());
  // Nominal: N20 (rapid) starts at 0, N30 at 0.1 s after the rapid's 10.44 mm / 100 mm/s.
  for (int k = 0; k < 5000; ++k) p.process(synthetic_sample(data, k * 1e-4, 1.0, profile));
  const auto& first = p.block_first_seen_t_s();
  ASSERT_EQ(first.size(), data.blocks.size());
  EXPECT_NEAR(first[1], 0.0, 1e-9);
  EXPECT_NEAR(first[2], data.blocks[2].t_start_nominal_s, 2e-4);
  EXPECT_TRUE(std::isnan(first[4]));  // N50 not reached yet
}

TEST(SampleProcessor, ResetsItsFiltersAfterAGap) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  SampleProcessor p(profile, data, options());
  for (int k = 0; k < 2000; ++k) p.process(synthetic_sample(data, 2.0 + k * 1e-4, 1.0, profile));
  RawSample s = synthetic_sample(data, 3.0, 1.0, profile);
  s.after_gap = true;
  p.process(s);
  EXPECT_EQ(p.stats().gaps, 1u);
  // The tracker starts again: no aligned reference until the delay ring refills.
  EXPECT_FALSE(p.tracker().last().aligned_found);
  EXPECT_TRUE(p.tracker().last().found);
}

TEST(SampleProcessor, ProcessesWithoutAllocating) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  SampleProcessor p(profile, data, options());  // chatter on, spindle on
  // Warm-up: the first samples start every filter (and nominal_point's table).
  for (int k = 0; k < 1000; ++k) p.process(synthetic_sample(data, k * 1e-4, 0.9, profile));
  std::vector<RawSample> samples;
  for (int k = 1000; k < 101000; ++k) {
    samples.push_back(synthetic_sample(data, k * 1e-4, 0.9, profile));
  }
  drivecal::test::g_allocations = 0;
  drivecal::test::g_count_allocations = true;
  for (const RawSample& s : samples) p.process(s);
  drivecal::test::g_count_allocations = false;
  EXPECT_EQ(drivecal::test::g_allocations.load(), 0);
  EXPECT_EQ(p.stats().samples, 101000u);
  // Positive control: the counter counts.
  drivecal::test::g_count_allocations = true;
  auto* probe = new std::vector<double>(8);
  drivecal::test::g_count_allocations = false;
  delete probe;
  EXPECT_GT(drivecal::test::g_allocations.load(), 0);
}

// With a run log (its writer thread allocates while it writes HDF5, so the global counter is not
// used here; RunLogWriter::push itself is allocation-free, tests/runlog).
TEST(SampleProcessor, LogsDecimatedSignalsAtOneKilohertz) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  const auto file = std::filesystem::path(DRIVECAL_BINARY_DIR) /
                    ("monitor_processor_" + std::to_string(::getpid()) + ".h5");
  std::filesystem::remove(file);
  std::vector<runlog::TableSpec> tables = {runlog::signals_table(1000.0), runlog::control_table(),
                                           runlog::events_table(), runlog::blocks_table()};
  for (const auto& c : SampleProcessor::extra_signal_columns()) tables[0].columns.push_back(c);
  std::vector<RawSample> samples;
  {
    runlog::RunLogWriter log(file, runlog::RunHeader{}, tables);
    SampleProcessor p(profile, data, options(), &log);
    for (int k = 0; k < 50000; ++k) {
      samples.push_back(synthetic_sample(data, k * 1e-4, 0.9, profile));
      p.process(samples.back());
    }
    EXPECT_EQ(p.stats().log_rows_dropped, 0u);
    log.close();
  }
  const auto run = runlog::read_run_log(file);
  const auto& signals = run.table("signals");
  EXPECT_EQ(signals.rows, 5000u);  // 1 kHz over 5 s
  const auto& x = signals.values("x");
  EXPECT_NEAR(x.back(), samples.back().position_m[0] * 1e3, 1e-9);
  const auto& t = signals.values("time");
  EXPECT_NEAR(t[1] - t[0], 1e-3, 1e-12);
  ASSERT_TRUE(signals.has("state_index"));
  EXPECT_GE(signals.values("state_index").back(), 0.0);
  EXPECT_NEAR(signals.values("feed_ratio").back(), 0.9, 0.02);
  std::filesystem::remove(file);
}

TEST(SampleProcessorOptions, NameTheViolatedField) {
  SampleProcessorOptions o;
  o.control_period_s = 0.0;
  try {
    o.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.where()), "monitor options.control_period_s");
  }
}

}  // namespace
}  // namespace drivecal::monitor
