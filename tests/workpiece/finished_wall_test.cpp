// Walls that an earlier pass finished at the tool radius (docs/workpiece.md, "Cut test"): a later
// pass along the same path cuts no chip there, so they must not count as engaged, neither beside
// the tool (radial depth) nor above the current floor (axial depth). Where the path stops at such
// a wall (a path end, an inside corner), the cut test looks one cell ahead and sees it over the
// last cell of travel only.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "drivecal/workpiece/height_field.hpp"
#include "test_tools.hpp"

namespace drivecal::workpiece {
namespace {

using test::mm;
using test::stock_mm;

constexpr double kRes = kDefaultResolution_m;
constexpr double kStep_m = 0.07e-3;  // 840 mm/min at 5 ms (datasets/parts/pocket.nc)
// The cut test's look-ahead (one cell) plus one step: closer than this to the end of a segment
// the tool may see a wall beyond the segment's end that it does not reach.
constexpr double kLookahead_m = kRes + kStep_m;

struct StepResult {
  double to_end_m;  // distance left to the end of the path segment
  double axial_m;
  double radial_m;
};

// Runs the tool along the polyline in steps of kStep_m (engagement at the new position, then the
// sweep there, as lib/machining does) and returns the engagement at every step.
std::vector<StepResult> run_path(HeightField& field, const cutting::Tool& tool,
                                 const std::vector<Eigen::Vector3d>& path) {
  std::vector<StepResult> steps;
  cutting::Engagement e;
  Eigen::Vector3d p = path.front();
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector3d d = path[k] - path[k - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / kStep_m)));
    for (int i = 1; i <= n; ++i) {
      const Eigen::Vector3d q = path[k - 1] + d * (static_cast<double>(i) / n);
      field.engagement(tool, q, d.head<2>(), {}, e);
      steps.push_back({(path[k] - q).norm(), e.axial_depth_m, e.radial_depth_m});
      field.sweep(tool, p, q);
      p = q;
    }
  }
  return steps;
}

struct Summary {
  int steps = 0;
  int engaged = 0;
  double max_axial_m = 0.0;
  double max_radial_m = 0.0;
};

// Over the steps at least `min_to_end_m` from their segment's end (all steps with 0).
Summary summarise(const std::vector<StepResult>& steps, double min_to_end_m = 0.0) {
  Summary s;
  for (const StepResult& r : steps) {
    if (r.to_end_m < min_to_end_m) continue;
    ++s.steps;
    if (r.axial_m > 0.0) ++s.engaged;
    s.max_axial_m = std::max(s.max_axial_m, r.axial_m);
    s.max_radial_m = std::max(s.max_radial_m, r.radial_m);
  }
  return s;
}

std::vector<Eigen::Vector3d> line(const Eigen::Vector2d& a_mm, const Eigen::Vector2d& b_mm,
                                  double z_mm) {
  return {mm(a_mm.x(), a_mm.y(), z_mm), mm(b_mm.x(), b_mm.y(), z_mm)};
}

// Offsets of the path from the cell grid: on a cell edge (the wall's cells half a cell beyond R)
// and off it, so that the remaining wall cells lie just beyond R.
const double kOffsets_mm[] = {0.0, 0.03, 0.11, 0.2};
const Eigen::Vector2d kDirections[] = {{1, 0}, {0, 1}, {0.6, 0.8}, {-0.8, 0.6}};

// A second pass along a slot at the same depth cuts nothing: no radial (and no axial) depth.
TEST(FinishedWall, RepeatedPassAlongASlotIsNotEngaged) {
  const cutting::Tool tool = test::flat_end_mill(10);
  for (double off : kOffsets_mm) {
    for (const Eigen::Vector2d& dir : kDirections) {
      SCOPED_TRACE(testing::Message() << "offset " << off << " mm, feed " << dir.transpose());
      HeightField field(stock_mm(0, 0, -30, 120, 120, 0));
      const Eigen::Vector2d a = Eigen::Vector2d(60 + off, 60 + off) - 40.0 * dir;
      const Eigen::Vector2d b = a + 80.0 * dir;
      const Summary first = summarise(run_path(field, tool, line(a, b + 10.0 * dir, -3)));
      EXPECT_NEAR(first.max_radial_m, 10e-3, 2 * kRes);
      const Summary again = summarise(run_path(field, tool, line(a + 5.0 * dir, b, -3)));
      EXPECT_EQ(again.engaged, 0);
      EXPECT_LT(again.max_radial_m, kRes);
    }
  }
}

// A deeper pass along the same line (the next layer's slot) sees the new layer's depth only: the
// walls of the layer above were finished at the tool radius.
TEST(FinishedWall, NextLayerAlongTheSameLineSeesItsOwnDepthOnly) {
  const cutting::Tool tool = test::flat_end_mill(10);
  for (double off : kOffsets_mm) {
    for (const Eigen::Vector2d& dir : kDirections) {
      SCOPED_TRACE(testing::Message() << "offset " << off << " mm, feed " << dir.transpose());
      HeightField field(stock_mm(0, 0, -30, 120, 120, 0));
      const Eigen::Vector2d a = Eigen::Vector2d(60 + off, 60 + off) - 40.0 * dir;
      const Eigen::Vector2d b = a + 80.0 * dir;
      run_path(field, tool, line(a, b + 10.0 * dir, -3));
      const Summary deeper = summarise(run_path(field, tool, line(a + 5.0 * dir, b, -6)));
      EXPECT_EQ(deeper.engaged, deeper.steps);
      EXPECT_NEAR(deeper.max_axial_m, 3e-3, 1e-6);
      EXPECT_NEAR(deeper.max_radial_m, 10e-3, 2 * kRes);
    }
  }
}

// A pass that ends where the earlier one ended (its end wall finished at the tool radius) sees
// that wall only over the cut test's look-ahead before the end.
TEST(FinishedWall, PathEndingAtAFinishedWallSeesItOnlyWithinTheLookahead) {
  const cutting::Tool tool = test::flat_end_mill(10);
  for (double off : kOffsets_mm) {
    SCOPED_TRACE(testing::Message() << "offset " << off << " mm");
    HeightField field(stock_mm(0, 0, -30, 120, 120, 0));
    const Eigen::Vector2d a(20 + off, 60 + off);
    const Eigen::Vector2d b(100 + off, 60 + off);
    run_path(field, tool, line(a, b, -3));
    const std::vector<StepResult> again = run_path(field, tool, line(a, b, -3));
    EXPECT_EQ(summarise(again, kLookahead_m).engaged, 0);
    EXPECT_LE(summarise(again).max_axial_m, 3e-3 + 1e-6);
  }
}

// Pocket-like: a rectangular contour at the tool radius from the walls of a pocket (corner radius
// = tool radius), first layer to z = −3 mm, then the second layer's contour along the first
// layer's walls to z = −6 mm: the second contour cuts its own 3 mm only (in the inside corners
// too, except over the cut test's look-ahead before each corner), and a third contour at the same
// depth cuts nothing.
TEST(FinishedWall, SecondLayerContourFollowingTheFirstLayersWallSeesItsOwnDepthOnly) {
  const cutting::Tool tool = test::flat_end_mill(10);
  for (double off : {0.0, 0.11}) {
    SCOPED_TRACE(testing::Message() << "offset " << off << " mm");
    HeightField field(stock_mm(0, 0, -30, 120, 80, 0));
    const double x0 = 15 + off, x1 = 105 + off, y0 = 15 + off, y1 = 65 + off;
    // Counter-clockwise from the middle of the bottom wall (entered from inside the pocket)
    // round to the bottom left corner.
    const auto contour = [&](double z) {
      return std::vector<Eigen::Vector3d>{mm(60, 40, z), mm(60, y0, z), mm(x1, y0, z),
                                          mm(x1, y1, z), mm(x0, y1, z), mm(x0, y0, z)};
    };
    const Summary first = summarise(run_path(field, tool, contour(-3)));
    EXPECT_EQ(first.engaged, first.steps);
    EXPECT_NEAR(first.max_axial_m, 3e-3, 1e-6);
    const std::vector<StepResult> second = run_path(field, tool, contour(-6));
    const Summary away = summarise(second, kLookahead_m);
    EXPECT_EQ(away.engaged, away.steps);
    EXPECT_NEAR(away.max_axial_m, 3e-3, 1e-6);
    EXPECT_NEAR(away.max_radial_m, 10e-3, 2 * kRes);
    const Summary all = summarise(second);
    EXPECT_EQ(all.engaged, all.steps);
    const Summary third = summarise(run_path(field, tool, contour(-6)), kLookahead_m);
    EXPECT_EQ(third.engaged, 0);
    EXPECT_LT(third.max_radial_m, kRes);
  }
}

}  // namespace
}  // namespace drivecal::workpiece
