// ProcessTracker (docs/monitor.md, "Tracking"): live block number and position → state of the
// virtual process, by path length (not time), aligned for the estimate's delay, with lookahead.

#include "drivecal/monitor/process_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "drivecal/core/error.hpp"
#include "synthetic_process.hpp"

namespace drivecal::monitor {
namespace {

using testing::nominal_point;
using testing::synthetic_process;

constexpr double kRate_hz = 10000.0;

ProcessTrackerOptions options(double delay_s = 0.0) {
  ProcessTrackerOptions o;
  o.sample_rate_hz = kRate_hz;
  o.estimate_delay_s = delay_s;
  return o;
}

TEST(ProcessTracker, LocatesALinearBlockByTheProjectionOfThePosition) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options());
  // N30 runs from X−10 to X50 at Z−2; at X12.3 the path length is 22.3 mm.
  const auto& t = tracker.track(30, Eigen::Vector3d(12.3e-3, 0.02e-3, -2e-3));
  ASSERT_EQ(t.status, TrackStatus::kTracking);
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.block_index, 2u);
  EXPECT_NEAR(t.s_in_block_m, 22.3e-3, 1e-9);
  // States are 0.05 mm apart at 10 mm/s and 5 ms: the nearest one is within half of that.
  EXPECT_NEAR(data.states.s_in_block_m[t.state_index], 22.3e-3, 0.025e-3 + 1e-12);
  EXPECT_LT(t.path_deviation_m, 0.03e-3);
  EXPECT_FALSE(t.off_path);
}

TEST(ProcessTracker, FollowsThePathAtAnyOverrideAndNotTheTime) {
  const auto data = synthetic_process();
  // Run the program at 37 % override: every sample's state must be the one of its position,
  // whatever the elapsed time says.
  ProcessTracker tracker(data, options());
  const double override_fraction = 0.37;
  const double end_s = data.blocks.back().t_start_nominal_s;
  std::size_t previous = 0;
  int checked = 0;
  for (double t = 0.0; t < end_s / override_fraction; t += 1.0 / kRate_hz) {
    const auto p = nominal_point(data, t * override_fraction);
    const auto& tracked = tracker.track(p.block_number, p.position_m);
    if (!tracked.found) continue;
    ASSERT_GE(tracked.state_index, previous) << "t " << t;  // monotone along the program
    previous = tracked.state_index;
    const double nominal_index = t * override_fraction / data.header.state_period_s;
    EXPECT_NEAR(static_cast<double>(tracked.state_index), nominal_index, 1.01) << "t " << t;
    ++checked;
  }
  EXPECT_GT(checked, 100000);
}

TEST(ProcessTracker, LocatesAnArcByTheNearestStateScanningForward) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options());
  const auto& arc = data.blocks[3];
  ASSERT_EQ(arc.motion, process::MotionKind::kArcCcw);
  // Walk the quarter arc at 2.5 times the nominal speed and compare s with the truth.
  const double radius_m = 10e-3;
  double worst_m = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double phi = -0.5 * 3.141592653589793 + 0.5 * 3.141592653589793 * i / 200.0;
    const Eigen::Vector3d p(50e-3 + radius_m * std::cos(phi), 10e-3 + radius_m * std::sin(phi),
                            -2e-3);
    const auto& t = tracker.track(40, p);
    ASSERT_TRUE(t.found) << i;
    const double truth_m = radius_m * (phi + 0.5 * 3.141592653589793);
    worst_m = std::max(worst_m, std::abs(t.s_in_block_m - truth_m));
    EXPECT_EQ(data.states.block_number[t.state_index], 40);
  }
  // The refinement on the chord between neighbouring states (0.05 mm apart) is exact to the
  // chord's sagitta.
  EXPECT_LT(worst_m, 1e-6);
}

TEST(ProcessTracker, ResolvesARepeatedBlockNumberToTheNextOccurrence) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options());
  ASSERT_TRUE(tracker.track(30, Eigen::Vector3d(40e-3, 0, -2e-3)).found);
  EXPECT_EQ(tracker.last().block_index, 2u);
  ASSERT_TRUE(tracker.track(50, Eigen::Vector3d(60e-3, 30e-3, -2e-3)).found);
  // N30 again after N50: the second N30 (the return in air along Y40).
  const auto& t = tracker.track(30, Eigen::Vector3d(50e-3, 40e-3, -2e-3));
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.block_index, 5u);
  EXPECT_NEAR(t.s_in_block_m, 10e-3, 1e-9);
  EXPECT_FALSE(data.states.engaged[t.state_index]);
}

TEST(ProcessTracker, AlignsTheReferenceWithTheEstimatesDelay) {
  const auto data = synthetic_process();
  const double delay_s = 6.2e-3;
  ProcessTracker tracker(data, options(delay_s));
  EXPECT_EQ(tracker.delay_samples(), 62u);
  std::vector<std::size_t> located;
  for (int k = 0; k < 2000; ++k) {
    const double t = 3.0 + k / kRate_hz;  // inside N30
    const auto p = nominal_point(data, t);
    const auto& tracked = tracker.track(p.block_number, p.position_m);
    ASSERT_TRUE(tracked.found);
    located.push_back(tracked.state_index);
    if (k < 62) {
      EXPECT_FALSE(tracked.aligned_found) << k;
    } else {
      ASSERT_TRUE(tracked.aligned_found) << k;
      EXPECT_EQ(tracked.aligned_index, located[static_cast<std::size_t>(k - 62)]) << k;
    }
  }
  // Reset forgets the past: no aligned reference until the ring refills.
  tracker.reset();
  const auto p = nominal_point(data, 3.5);
  EXPECT_FALSE(tracker.track(p.block_number, p.position_m).aligned_found);
}

TEST(ProcessTracker, LooksAheadOverTheHorizonAtTheOverrideInEffect) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options());
  const std::size_t i = 1000;
  // 0.3 s at 100 %: 60 states of 5 ms after this one.
  auto r = tracker.lookahead(i, 0.3, 1.0);
  EXPECT_EQ(r.begin, i);
  EXPECT_EQ(r.end, i + 61);
  // At 50 % override the machine covers half the nominal time in 0.3 s.
  r = tracker.lookahead(i, 0.3, 0.5);
  EXPECT_EQ(r.end, i + 31);
  // Feed hold: only the state itself.
  r = tracker.lookahead(i, 0.3, 0.0);
  EXPECT_EQ(r.size(), 1u);
}

TEST(ProcessTracker, ReportsUnknownBlocksAndPositionsOffThePath) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options());
  EXPECT_EQ(tracker.track(777, Eigen::Vector3d::Zero()).status, TrackStatus::kUnknownBlock);
  EXPECT_FALSE(tracker.last().found);
  // 5 mm beside N30's path: located by projection, but flagged.
  const auto& t = tracker.track(30, Eigen::Vector3d(20e-3, 5e-3, -2e-3));
  ASSERT_TRUE(t.found);
  EXPECT_TRUE(t.off_path);
  EXPECT_NEAR(t.path_deviation_m, 5e-3, 0.05e-3);
  // A block without motion has no states: the nearest neighbour.
  ProcessTracker fresh(data, options());
  const auto& none = fresh.track(10, Eigen::Vector3d(0, 0, 5e-3));
  EXPECT_EQ(none.status, TrackStatus::kBlockWithoutStates);
  EXPECT_TRUE(none.found);
}

TEST(ProcessTracker, RejectsADelayLongerThanItsRing) {
  const auto data = synthetic_process();
  auto o = options(0.2);
  try {
    ProcessTracker tracker(data, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.where()).find("estimate_delay_s"), std::string::npos) << e.what();
  }
}

TEST(ProcessTracker, TracksWithoutAllocating) {
  const auto data = synthetic_process();
  ProcessTracker tracker(data, options(6e-3));
  (void)nominal_point(data, 0.0);  // its static table
  drivecal::test::g_allocations = 0;
  drivecal::test::g_count_allocations = true;
  std::size_t sum = 0;
  for (int k = 0; k < 100000; ++k) {
    const auto p = nominal_point(data, 0.8 * k / kRate_hz);  // nominal_point allocates nothing
    sum += tracker.track(p.block_number, p.position_m).aligned_index;
    sum += tracker.lookahead(tracker.last().state_index, 0.3, 0.8).size();
  }
  drivecal::test::g_count_allocations = false;
  EXPECT_EQ(drivecal::test::g_allocations.load(), 0);
  EXPECT_GT(sum, 0u);
  // Positive control: the counter counts.
  drivecal::test::g_count_allocations = true;
  auto* leak = new std::vector<int>(10);
  drivecal::test::g_count_allocations = false;
  delete leak;
  EXPECT_GT(drivecal::test::g_allocations.load(), 0);
}

}  // namespace
}  // namespace drivecal::monitor
