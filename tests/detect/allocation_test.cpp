// The detectors' per-sample path allocates nothing (issue 5 §1): every push() of a run with a
// breakage, a tip loss, engagement changes, a tool change and the wear tracker is counted by the
// replaced operator new (tests/support allocation_counter). The module uses no Eigen dynamic
// types, so operator new is every allocation it could make.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "allocation_counter.hpp"
#include "detect/synthetic_cut.hpp"
#include "drivecal/detect/baseline_detector.hpp"
#include "drivecal/detect/breakage_detector.hpp"
#include "drivecal/detect/wear_tracker.hpp"

namespace drivecal::detect {
namespace {

TEST(AllocationCounter, CountsOperatorNew) {
  test::g_allocations = 0;
  test::g_count_allocations = true;
  auto* p = new std::vector<int>(10);
  test::g_count_allocations = false;
  delete p;
  EXPECT_GE(test::g_allocations.load(), 2);
}

TEST(DetectorAllocation, PushAllocatesNothingOverAWholeRunWithEvents) {
  testing::CutOptions o;
  o.rpm = 2000;
  o.flutes = 3;
  o.override = testing::engagement_steps_override(o);
  o.breakage_t_s = 2.0;
  o.tip_loss_t_s = 3.0;
  testing::SyntheticCut cut(testing::engagement_steps_program(), o);
  std::vector<DetectorSample> samples;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) { samples.push_back(s); });
  for (std::size_t k = samples.size() / 2; k < samples.size(); ++k) samples[k].tool = 5;
  ASSERT_GT(samples.size(), 50000u);

  BreakageDetector breakage;
  BaselineDetector baseline;
  WearTrackerOptions wo;
  wo.limits = {{3, 1.01}};  // tool 3 reaches its limit: the event path runs too
  wo.min_cut_time_s = 0.1;
  WearTracker wear(wo);
  long events = 0, windows = 0;
  test::g_allocations = 0;
  test::g_count_allocations = true;
  for (const DetectorSample& s : samples) {
    const DetectorOutput& a = breakage.push(s);
    const DetectorOutput& b = baseline.push(s);
    const WearOutput& w = wear.push(s);
    events += a.has_event + b.has_event + w.has_event;
    windows += a.window_complete;
    if (a.has_event) breakage.rearm();
    if (b.has_event) baseline.rearm();
  }
  test::g_count_allocations = false;
  EXPECT_EQ(test::g_allocations.load(), 0);
  EXPECT_GE(events, 3) << "the event paths ran";
  EXPECT_GT(windows, 100);

  // Cost per sample of the three together (wall clock on a shared machine: reported, with a
  // generous bound only).
  breakage.reset();
  baseline.reset();
  wear.reset();
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (const DetectorSample& s : samples) {
    sink += breakage.push(s).period_residual + baseline.push(s).period_residual;
    sink += wear.push(s).updated;
  }
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
      static_cast<double>(samples.size());
  std::printf("[ cost ] breakage + baseline + wear: %.0f ns per sample (%zu samples, %g)\n", ns,
              samples.size(), sink > 0 ? 1.0 : 0.0);
  EXPECT_LT(ns, 5000.0);
}

}  // namespace
}  // namespace drivecal::detect
