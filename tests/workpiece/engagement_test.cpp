// Engagement query against closed-form straight cuts (Altintas, Manufacturing Automation, ch. 2):
// full slot φ_st = 0, φ_ex = π; up-milling φ_st = 0, φ_ex = arccos(1 − a_e/R); down-milling
// φ_st = π − arccos(1 − a_e/R), φ_ex = π (φ clockwise from y_f, the feed rotated +90°).
//
// Angle tolerance from the resolution: a material boundary is known to about one cell (res) along
// its normal; where it crosses the edge circle of radius R at angle φ from y_f with the boundary
// parallel to the feed, a shift δ moves the crossing by δ / (R sin φ). Add one angular bin
// (res / R: the histogram's bin width is one cell of arc) and cv::phase's 0.3°:
//   tol(φ) = res / (R sin φ) + res / R + 0.3°.
// Interval ends that are not boundary crossings (φ = 0, π: the tangent points of a slot's walls
// and the end of the feed-facing half) lie on bin edges; a tangent wall fills the first bin only
// partly (depending on how the cells fall on it), so they are good to two bins: 2 res / R.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <numbers>
#include <opencv2/core.hpp>

#include "drivecal/workpiece/height_field.hpp"
#include "test_tools.hpp"

namespace drivecal::workpiece {
namespace {

using test::mm;
using test::stock_mm;

constexpr double kRes = kDefaultResolution_m;
constexpr double kPhaseAccuracy_rad = 0.3 * std::numbers::pi / 180.0;
constexpr double kFeedStep_m = 0.05e-3;  // 600 mm/min at 5 ms

double crossing_tolerance_rad(double radius_m, double phi_rad) {
  return kRes / (radius_m * std::abs(std::sin(phi_rad))) + kRes / radius_m + kPhaseAccuracy_rad;
}
double end_tolerance_rad(double radius_m) { return 2 * kRes / radius_m; }

double total_span(const cutting::SliceEngagement& s) {
  double sum = 0.0;
  for (std::size_t i = 0; i < s.interval_count; ++i) {
    sum += s.intervals[i].end_rad - s.intervals[i].begin_rad;
  }
  return sum;
}

enum class Side { kSlot, kUpMilling, kDownMilling };

// A straight pass of a flat D20 at 5 mm depth in feed direction f through a 200 x 200 mm stock,
// material beside the path reduced to radial depth a_e by a previous pass; the engagement is
// queried one feed step after the end of the swept pass.
struct StraightCut {
  Side side;
  double radial_depth_m;
  Eigen::Vector2d feed;
  cutting::Engagement result{};
  double radius_m = 10e-3;

  void run() {
    HeightField field(stock_mm(0, 0, 0, 200, 200, 20));
    const cutting::Tool tool = test::flat_end_mill(20);
    const Eigen::Vector2d f = feed.normalized();
    const Eigen::Vector2d n(-f.y(), f.x());  // y_f
    const Eigen::Vector2d c(100e-3, 100e-3);
    const double z = 15e-3;
    const double e = radius_m - radial_depth_m;  // material boundary at n·p = ±e
    const auto at = [&](const Eigen::Vector2d& xy) { return Eigen::Vector3d(xy.x(), xy.y(), z); };
    if (side == Side::kUpMilling) {  // material on the y_f side: keep n ≥ e
      field.sweep(tool, at(c - 90e-3 * f + (e - radius_m) * n),
                  at(c + 90e-3 * f + (e - radius_m) * n));
    } else if (side == Side::kDownMilling) {  // keep n ≤ −e
      field.sweep(tool, at(c - 90e-3 * f + (radius_m - e) * n),
                  at(c + 90e-3 * f + (radius_m - e) * n));
    }
    field.sweep(tool, at(c - 60e-3 * f), at(c));
    field.engagement(tool, at(c + kFeedStep_m * f), f, EngagementOptions{}, result);
  }
};

void expect_angles(const StraightCut& cut, double entry_rad, double exit_rad, double entry_tol,
                   double exit_tol) {
  const cutting::Engagement& e = cut.result;
  ASSERT_TRUE(e.engaged());
  EXPECT_NEAR(e.axial_depth_m, 5e-3, 1e-6);
  EXPECT_NEAR(e.entry_angle_rad, entry_rad, entry_tol);
  EXPECT_NEAR(e.exit_angle_rad, exit_rad, exit_tol);
  // Every slice of a flat end mill sees the same wall.
  for (std::size_t k = 0; k < e.slice_count; ++k) {
    ASSERT_EQ(e.slices[k].interval_count, 1U) << "slice " << k;
    EXPECT_NEAR(total_span(e.slices[k]), exit_rad - entry_rad, entry_tol + exit_tol);
  }
  // θ of the interval: θ = θ_f + π/2 − φ.
  const double theta_f = std::atan2(cut.feed.y(), cut.feed.x());
  const double theta_end = theta_f + 0.5 * std::numbers::pi - entry_rad;
  const double got_end = e.slices[0].intervals[0].end_rad;
  EXPECT_NEAR(std::remainder(got_end - theta_end, 2 * std::numbers::pi), 0.0, entry_tol);
}

const Eigen::Vector2d kFeeds[] = {{1, 0}, {0, 1}, {1, 1}, {-0.6, 0.8}};

TEST(Engagement, FullSlotEngagesTheFeedFacingHalf) {
  for (const auto& feed : kFeeds) {
    SCOPED_TRACE(testing::Message() << "feed " << feed.transpose());
    StraightCut cut{Side::kSlot, 20e-3, feed};
    cut.run();
    expect_angles(cut, 0.0, std::numbers::pi, end_tolerance_rad(10e-3), end_tolerance_rad(10e-3));
    EXPECT_NEAR(cut.result.radial_depth_m, 20e-3, kRes / 4);
    EXPECT_EQ(cut.result.slice_count, 16U);
  }
}

TEST(Engagement, UpMillingExitsAtArccosOfTheRadialImmersion) {
  for (const auto& feed : kFeeds) {
    for (double ae_mm : {2.0, 5.0, 10.0, 15.0}) {
      SCOPED_TRACE(testing::Message() << "feed " << feed.transpose() << " a_e " << ae_mm);
      StraightCut cut{Side::kUpMilling, ae_mm * 1e-3, feed};
      cut.run();
      const double exit = std::acos(1.0 - ae_mm / 10.0);
      expect_angles(cut, 0.0, exit, end_tolerance_rad(10e-3), crossing_tolerance_rad(10e-3, exit));
      EXPECT_NEAR(cut.result.radial_depth_m, ae_mm * 1e-3, 2 * kRes);
    }
  }
}

TEST(Engagement, DownMillingEntersAtPiMinusArccosOfTheRadialImmersion) {
  for (const auto& feed : kFeeds) {
    for (double ae_mm : {2.0, 5.0, 10.0, 15.0}) {
      SCOPED_TRACE(testing::Message() << "feed " << feed.transpose() << " a_e " << ae_mm);
      StraightCut cut{Side::kDownMilling, ae_mm * 1e-3, feed};
      cut.run();
      const double entry = std::numbers::pi - std::acos(1.0 - ae_mm / 10.0);
      expect_angles(cut, entry, std::numbers::pi, crossing_tolerance_rad(10e-3, entry),
                    end_tolerance_rad(10e-3));
      EXPECT_NEAR(cut.result.radial_depth_m, ae_mm * 1e-3, 2 * kRes);
    }
  }
}

// The raster was swept to the previous position: the result must not depend on how far back that
// was (5 ms steps at 120 … 3600 mm/min), at every step along the pass.
TEST(Engagement, DoesNotDependOnTheStepLength) {
  const double r = 10e-3, ae = 5e-3;
  const double exit = std::acos(1.0 - ae / r);
  const cutting::Tool tool = test::flat_end_mill(20);
  for (double step_mm : {0.01, 0.05, 0.1, 0.3}) {
    SCOPED_TRACE(testing::Message() << "step " << step_mm << " mm");
    HeightField field(stock_mm(0, 0, 0, 200, 100, 20));
    field.sweep(tool, mm(-15, 35, 15), mm(215, 35, 15));  // leaves material at y >= 45 mm
    Eigen::Vector3d p = mm(-15, 40, 15);                  // axis at y = 40 mm: a_e = 5 mm
    field.sweep(tool, p, mm(60, 40, 15));
    p = mm(60, 40, 15);
    cutting::Engagement e;
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d q = p + mm(step_mm, 0, 0);
      field.engagement(tool, q, {1, 0}, {}, e);
      ASSERT_TRUE(e.engaged());
      EXPECT_NEAR(e.entry_angle_rad, 0.0, end_tolerance_rad(r));
      EXPECT_NEAR(e.exit_angle_rad, exit, crossing_tolerance_rad(r, exit));
      field.sweep(tool, p, q);
      p = q;
    }
  }
}

// Step in axial depth: a D40 pass lowers x in (80, 120) mm to z = 17; a D20 slot at z = 14 along
// +X sees a_p = 6 mm before the step, 3 mm beyond it and, straddling it, the upper slices only
// where the circle is still before x = 80: sin φ < 0.5, φ in [0, π/6] ∪ [5π/6, π].
TEST(Engagement, AxialDepthFollowsAStepInTheFloor) {
  HeightField field(stock_mm(0, 0, 0, 160, 80, 20));
  field.sweep(test::flat_end_mill(40), mm(100, -30, 17), mm(100, 110, 17));
  const cutting::Tool tool = test::flat_end_mill(20);
  const Eigen::Vector2d feed(1, 0);
  cutting::Engagement e;
  field.sweep(tool, mm(-15, 40, 14), mm(40, 40, 14));
  field.engagement(tool, mm(40.05, 40, 14), feed, {}, e);
  EXPECT_NEAR(e.axial_depth_m, 6e-3, 1e-6);
  field.sweep(tool, mm(40, 40, 14), mm(75, 40, 14));
  field.engagement(tool, mm(75.05, 40, 14), feed, {}, e);
  EXPECT_NEAR(e.axial_depth_m, 6e-3, 1e-6);
  ASSERT_EQ(e.slice_count, 16U);
  const double dz = 6e-3 / 16;
  for (std::size_t k = 0; k < e.slice_count; ++k) {
    SCOPED_TRACE(testing::Message() << "slice " << k);
    const cutting::SliceEngagement& s = e.slices[k];
    EXPECT_NEAR(s.z_m, (k + 0.5) * dz, 1e-8);  // float heights
    EXPECT_NEAR(s.dz_m, dz, 1e-8);
    if (s.z_m < 3e-3) {
      ASSERT_EQ(s.interval_count, 1U);
      EXPECT_NEAR(total_span(s), std::numbers::pi, 2 * end_tolerance_rad(10e-3));
    } else {
      // Two intervals of π/6 each; the boundary x = 80 crosses the circle at φ = π/6 (5π/6) where
      // its normal is the feed: tol = res / (R cos φ) + bin + phase accuracy.
      const double tol =
          kRes / (10e-3 * std::cos(std::numbers::pi / 6)) + kRes / 10e-3 + kPhaseAccuracy_rad;
      ASSERT_EQ(s.interval_count, 2U);
      EXPECT_NEAR(s.intervals[0].end_rad - s.intervals[0].begin_rad, std::numbers::pi / 6, tol);
      EXPECT_NEAR(s.intervals[1].end_rad - s.intervals[1].begin_rad, std::numbers::pi / 6, tol);
    }
  }
  field.sweep(tool, mm(75, 40, 14), mm(95, 40, 14));
  field.engagement(tool, mm(95.05, 40, 14), feed, {}, e);
  EXPECT_NEAR(e.axial_depth_m, 3e-3, 1e-6);
  EXPECT_NEAR(e.entry_angle_rad, 0.0, end_tolerance_rad(10e-3));
  EXPECT_NEAR(e.exit_angle_rad, std::numbers::pi, end_tolerance_rad(10e-3));
}

// Entering the stock edge x = 0 in slot: the circle meets x ≥ 0 for sin φ ≥ −x_c / R, an engaged
// span π − 2 asin(−x_c / R) that grows from 0 at x_c = −R to π at x_c = 0.
TEST(Engagement, SlotEnteringTheStockEdgeGrowsFromZero) {
  HeightField field(stock_mm(0, 0, 0, 100, 80, 20));
  const cutting::Tool tool = test::flat_end_mill(20);
  const double r = 10e-3;
  cutting::Engagement e;
  double previous_span = 0.0;
  Eigen::Vector3d from = mm(-20, 40, 15);
  for (double x_mm = -20.0; x_mm <= 5.0; x_mm += 0.5) {
    SCOPED_TRACE(testing::Message() << "x " << x_mm << " mm");
    const Eigen::Vector3d to = mm(x_mm, 40, 15);
    field.sweep(tool, from, to);
    from = to;
    const double xc = x_mm * 1e-3 + kFeedStep_m;
    field.engagement(tool, Eigen::Vector3d(xc, 40e-3, 15e-3), {1, 0}, {}, e);
    const double span = e.engaged() ? total_span(e.slices[0]) : 0.0;
    if (xc < -r - 2 * kRes) {
      EXPECT_FALSE(e.engaged());
    }
    EXPECT_GE(span, previous_span - end_tolerance_rad(r));
    previous_span = span;
    if (xc > -0.9 * r) {
      const double phi_b = std::asin(std::min(1.0, std::max(0.0, -xc / r)));
      const double tol = 2 * (kRes / (r * std::cos(phi_b)) + kRes / r + kPhaseAccuracy_rad);
      ASSERT_TRUE(e.engaged());
      EXPECT_NEAR(span, std::numbers::pi - 2 * phi_b, tol);
    }
  }
  EXPECT_NEAR(previous_span, std::numbers::pi, end_tolerance_rad(r));
}

TEST(Engagement, AirMovesGiveNoEngagement) {
  HeightField field(stock_mm(0, 0, 0, 100, 80, 20));
  const cutting::Tool tool = test::flat_end_mill(20);
  cutting::Engagement e;
  field.engagement(tool, mm(50, 40, 25), {1, 0}, {}, e);  // above the stock
  EXPECT_FALSE(e.engaged());
  EXPECT_EQ(e.slice_count, 0U);
  field.engagement(tool, mm(-11, 40, 10), {0, 1}, {}, e);  // beside it
  EXPECT_FALSE(e.engaged());
  field.engagement(tool, mm(150, 40, 10), {1, 0}, {}, e);  // off the raster
  EXPECT_FALSE(e.engaged());
  // Back and forth through a slot already cut: the walls are tangent to the edge circle.
  field.sweep(tool, mm(-15, 40, 15), mm(90, 40, 15));
  for (double x_mm : {20.0, 50.0, 80.0}) {
    field.engagement(tool, mm(x_mm, 40, 15), {1, 0}, {}, e);
    EXPECT_FALSE(e.engaged()) << "x " << x_mm;
    field.engagement(tool, mm(x_mm, 40, 15), {-1, 0}, {}, e);
    EXPECT_FALSE(e.engaged()) << "x " << x_mm << " backwards";
  }
  // ... while the end of the slot is still ahead.
  field.engagement(tool, mm(90.05, 40, 15), {1, 0}, {}, e);
  EXPECT_TRUE(e.engaged());
}

TEST(Engagement, BullNoseSlotUsesTheCornerRadiusOfEachSlice) {
  HeightField field(stock_mm(0, 0, 0, 100, 80, 20));
  const cutting::Tool tool = test::bull_nose(20, 4);
  field.sweep(tool, mm(-15, 40, 14), mm(50, 40, 14));
  cutting::Engagement e;
  field.engagement(tool, mm(50.05, 40, 14), {1, 0}, {}, e);
  ASSERT_TRUE(e.engaged());
  EXPECT_NEAR(e.axial_depth_m, 6e-3, 1e-6);
  EXPECT_NEAR(e.radial_depth_m, 20e-3, kRes / 4);
  for (std::size_t k = 0; k < e.slice_count; ++k) {
    SCOPED_TRACE(testing::Message() << "slice " << k << " z " << e.slices[k].z_m);
    ASSERT_EQ(e.slices[k].interval_count, 1U);
    EXPECT_NEAR(total_span(e.slices[k]), std::numbers::pi, 2 * end_tolerance_rad(6e-3));
  }
}

TEST(Engagement, PlungeEngagesTheWholeCircleOverTheFeedStep) {
  HeightField field(stock_mm(0, 0, 0, 100, 80, 20));
  const cutting::Tool tool = test::flat_end_mill(10);
  field.sweep(tool, mm(50, 40, 25), mm(50, 40, 15));
  cutting::Engagement e;
  field.engagement(tool, mm(50, 40, 15 - 0.05), {0, 0}, {}, e);
  ASSERT_TRUE(e.engaged());
  EXPECT_NEAR(e.axial_depth_m, 0.05e-3, 1e-7);
  EXPECT_NEAR(total_span(e.slices[0]), 2 * std::numbers::pi, 2 * kRes / 5e-3);
  EXPECT_NEAR(e.radial_depth_m, 10e-3, kRes);
}

}  // namespace
}  // namespace drivecal::workpiece

namespace {
bool g_count_new = false;
long g_new_calls = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_new) ++g_new_calls;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace drivecal::workpiece {
namespace {

// Counts cv::Mat buffer allocations (OpenCV's allocator hook).
class CountingAllocator : public cv::MatAllocator {
 public:
  explicit CountingAllocator(cv::MatAllocator* inner) : inner_(inner) {}
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    ++count;
    return inner_->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* data, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return inner_->allocate(data, flags, usage);
  }
  void deallocate(cv::UMatData* data) const override { inner_->deallocate(data); }
  mutable int count = 0;

 private:
  cv::MatAllocator* inner_;
};

TEST(Engagement, StepsAllocateNoRasterBufferOnceWarm) {
  HeightField field(stock_mm(0, 0, 0, 100, 80, 20));
  const cutting::Tool tool = test::flat_end_mill(20);
  cutting::Engagement e;
  Eigen::Vector3d p = mm(-5, 40, 15);
  const Eigen::Vector3d step = mm(0.05, 0.0, 0.0);
  for (int i = 0; i < 20; ++i, p += step) {  // warm-up: engaged steps at the stock edge
    field.engagement(tool, p + step, {1, 0}, {}, e);
    field.sweep(tool, p, p + step);
  }
  cv::MatAllocator* standard = cv::Mat::getDefaultAllocator();
  CountingAllocator counting(standard);
  cv::Mat::setDefaultAllocator(&counting);
  int engaged = 0;
  g_new_calls = 0;
  g_count_new = true;
  for (int i = 0; i < 400; ++i, p += step) {
    field.engagement(tool, p + step, {1, 0}, {}, e);
    field.sweep(tool, p, p + step);
    engaged += e.engaged() ? 1 : 0;
  }
  g_count_new = false;
  cv::Mat::setDefaultAllocator(standard);
  EXPECT_EQ(counting.count, 0);
  // OpenCV's calcHist keeps its own small std::vectors: reported, not a raster buffer.
  std::printf("operator new calls per step (OpenCV internals): %.2f\n", g_new_calls / 400.0);
  EXPECT_GT(engaged, 100);
}

}  // namespace
}  // namespace drivecal::workpiece
