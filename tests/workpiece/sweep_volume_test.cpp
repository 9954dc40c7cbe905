// Removed volume against the analytic swept volume (issue 4 §4: "material removed equals the
// swept volume within the resolution").
//
// Tolerance from the resolution: a cell is removed when its centre lies inside the swept region,
// so only the cells cut by the region's boundary can be wrong, each by its whole column
// (res² · depth): the error is bounded by perimeter · res · depth. The cells cut by a boundary
// sample it at all phases, so their errors cancel unless the boundary is shifted: a systematic
// shift δ of the boundary gives perimeter · δ · depth. The tests allow δ = res / 16
// (kBandFraction); observed errors are 0.5–2 % of the full bound, i.e. δ ≈ res / 50 … res / 200.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "drivecal/workpiece/height_field.hpp"
#include "test_tools.hpp"

namespace drivecal::workpiece {
namespace {

using test::mm;
using test::stock_mm;

constexpr double kBandFraction = 1.0 / 16.0;
constexpr double kRes = kDefaultResolution_m;

double band_tolerance_m3(double perimeter_m, double depth_m) {
  return kBandFraction * perimeter_m * kRes * depth_m;
}

TEST(SweepVolume, StraightSlotRemovesTheCapsule) {
  HeightField field(stock_mm(0, 0, 0, 100, 60, 20));
  const cutting::Tool tool = test::flat_end_mill(10);
  field.sweep(tool, mm(20, 30, 15), mm(70, 30, 15));
  const double r = 5e-3, len = 50e-3, depth = 5e-3;
  const double expected = (2 * r * len + std::numbers::pi * r * r) * depth;
  const double tol = band_tolerance_m3(2 * len + 2 * std::numbers::pi * r, depth);
  EXPECT_NEAR(field.removed_volume_m3(), expected, tol);
  RecordProperty("relative_error", std::to_string(field.removed_volume_m3() / expected - 1));
  // The slot floor and the untouched stock.
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(45e-3, 30e-3)), 15e-3, 1e-9);
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(45e-3, 35.2e-3)), 20e-3, 1e-9);
}

TEST(SweepVolume, DiagonalSlotSweptInChunksRemovesTheCapsule) {
  HeightField field(stock_mm(0, 0, 0, 150, 150, 20));
  const cutting::Tool tool = test::flat_end_mill(8);
  field.sweep(tool, mm(10, 20, 17), mm(130, 110, 17));  // 150 mm long: several chunks
  const double r = 4e-3, len = 150e-3, depth = 3e-3;
  const double expected = (2 * r * len + std::numbers::pi * r * r) * depth;
  EXPECT_NEAR(field.removed_volume_m3(), expected,
              band_tolerance_m3(2 * len + 2 * std::numbers::pi * r, depth));
}

// Union of capsules along a polyline with turning angle α at each joint (R tan(α/2) below the
// segment length, no overlap beyond neighbours): rectangles + end caps + outer wedges R²α/2 −
// inner overlaps R² tan(α/2).
TEST(SweepVolume, ArcLikePolylineRemovesTheUnionOfCapsules) {
  HeightField field(stock_mm(0, 0, 0, 100, 100, 20));
  const cutting::Tool tool = test::flat_end_mill(6);
  const double arc_radius = 25e-3, depth = 3e-3, r = 3e-3;
  const int segments = 36;  // half circle in 5° steps
  const double alpha = std::numbers::pi / segments;
  const Eigen::Vector2d centre(50e-3, 40e-3);
  double length = 0.0;
  for (int i = 0; i < segments; ++i) {
    const auto point = [&](int k) {
      return Eigen::Vector3d(centre.x() + arc_radius * std::cos(k * alpha),
                             centre.y() + arc_radius * std::sin(k * alpha), 17e-3);
    };
    field.sweep(tool, point(i), point(i + 1));
    length += (point(i + 1) - point(i)).norm();
  }
  const double joints = segments - 1;
  const double area = 2 * r * length + std::numbers::pi * r * r +
                      joints * (r * r * alpha / 2 - r * r * std::tan(alpha / 2));
  const double expected = area * depth;
  EXPECT_NEAR(field.removed_volume_m3(), expected,
              band_tolerance_m3(2 * length + 2 * std::numbers::pi * r, depth));
}

TEST(SweepVolume, PlungeRemovesTheCylinder) {
  HeightField field(stock_mm(0, 0, 0, 60, 60, 20));
  const cutting::Tool tool = test::flat_end_mill(10);
  field.sweep(tool, mm(30.1, 29.7, 25), mm(30.1, 29.7, 12));
  const double r = 5e-3, depth = 8e-3;
  EXPECT_NEAR(field.removed_volume_m3(), std::numbers::pi * r * r * depth,
              band_tolerance_m3(2 * std::numbers::pi * r, depth));
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(30e-3, 30e-3)), 12e-3, 1e-9);
}

// A flat end mill ramping down by Δz over L from the top face: depth −k·min(s + w, L) with
// k = Δz/L, integrated over the swept region: |Δz| (L R + π R²) (wedge plus the end disk).
TEST(SweepVolume, RampRemovesTheWedgeAndTheEndDisk) {
  HeightField field(stock_mm(0, 0, 0, 100, 60, 20));
  const cutting::Tool tool = test::flat_end_mill(10);
  field.sweep(tool, mm(20, 30, 20), mm(60, 30, 16));
  const double r = 5e-3, len = 40e-3, dz = 4e-3;
  const double expected = dz * (len * r + std::numbers::pi * r * r);
  EXPECT_NEAR(field.removed_volume_m3(), expected,
              band_tolerance_m3(2 * len + 2 * std::numbers::pi * r, dz));
  // Mid-ramp the floor is at the tip height where the leading edge passed: z(s + w).
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(40.125e-3, 30.125e-3)),
              20e-3 - 0.1 * (40.125e-3 + 5e-3 - 20e-3), 0.1 * kRes);
  // Ramping back up leaves the floor as it is.
  const double before = field.removed_volume_m3();
  field.sweep(tool, mm(60, 30, 16), mm(20, 30, 20));
  EXPECT_NEAR(field.removed_volume_m3(), before, 1e-12);
}

// Bull-nose D10 r_c 2 slot at depth a_p > r_c: cross-section 2R a_p − 2 r_c² (1 − π/4), and the
// two half solids of revolution at the ends, π R² a_p − 2π [(R − r_c) r_c² (1 − π/4) + r_c³/6].
TEST(SweepVolume, BullNosePassRemovesTheRoundedGroove) {
  HeightField field(stock_mm(0, 0, 0, 100, 60, 20));
  const cutting::Tool tool = test::bull_nose(10, 2);
  field.sweep(tool, mm(20, 30, 15), mm(70, 30, 15));
  const double r = 5e-3, rc = 2e-3, ap = 5e-3, len = 50e-3;
  const double section = 2 * r * ap - 2 * rc * rc * (1 - std::numbers::pi / 4);
  const double revolved =
      std::numbers::pi * r * r * ap -
      2 * std::numbers::pi * ((r - rc) * rc * rc * (1 - std::numbers::pi / 4) + rc * rc * rc / 6);
  const double expected = section * len + revolved;
  EXPECT_NEAR(field.removed_volume_m3(), expected,
              band_tolerance_m3(2 * len + 2 * std::numbers::pi * r, ap));
  // On the corner at 1 mm from the outer radius: H = r_c − √(r_c² − 1 mm²).
  const double h = rc - std::sqrt(rc * rc - 1e-6);
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(45.125e-3, 34.125e-3)), 15e-3 + h - 0.0,
              0.35 * kRes);
}

// Bull-nose ramp (staircase of flat cylinders) against the envelope sampled densely along the
// move, cell by cell: min over t of z(t) + H(d(t)).
TEST(SweepVolume, BullNoseRampMatchesTheDenselySampledEnvelope) {
  HeightField field(stock_mm(0, 0, 0, 40, 30, 20), 0.5e-3);
  const cutting::Tool tool = test::bull_nose(12, 3);
  const Eigen::Vector3d a = mm(8, 12, 21), b = mm(30, 17, 14);
  field.sweep(tool, a, b);
  const double r = 6e-3, rc = 3e-3;
  const auto lower_surface = [&](double d) {
    if (d <= r - rc) return 0.0;
    if (d > r) return 1e9;
    const double t = d - (r - rc);
    return rc - std::sqrt(std::max(0.0, rc * rc - t * t));
  };
  double worst = 0.0, sum_diff = 0.0;
  int count = 0;
  const int samples = 4000;
  for (int row = 0; row < field.rows(); ++row) {
    for (int col = 0; col < field.cols(); ++col) {
      const Eigen::Vector2d c = field.cell_centre_m(row, col);
      double env = 20e-3;
      for (int i = 0; i <= samples; ++i) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / samples);
        env = std::min(env, p.z() + lower_surface((c - p.head<2>()).norm()));
      }
      const double diff = field.heights_m()(row, col) - std::max(env, 0.0);
      worst = std::max(worst, std::abs(diff));
      sum_diff += diff;
      ++count;
    }
  }
  // Staircase steps of ≤ half a cell along the corner arc leave at most that much material.
  EXPECT_LT(worst, 0.5 * 0.5e-3);
  EXPECT_GE(sum_diff / count, -1e-9);  // the staircase is inscribed: it never overcuts
}

}  // namespace
}  // namespace drivecal::workpiece
