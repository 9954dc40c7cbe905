// HeightField construction, validation, volumes and the stock-bottom guard.

#include "drivecal/workpiece/height_field.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivecal/core/error.hpp"
#include "test_tools.hpp"

namespace drivecal::workpiece {
namespace {

using test::flat_end_mill;
using test::mm;
using test::stock_mm;

TEST(HeightField, CoversTheStockWithCellsOfTheDefaultResolution) {
  const HeightField field(stock_mm(10, 20, -5, 110, 80, 15));
  EXPECT_DOUBLE_EQ(field.resolution_m(), kDefaultResolution_m);
  EXPECT_EQ(field.cols(), 400);
  EXPECT_EQ(field.rows(), 240);
  EXPECT_EQ(field.heights_m().cols, 400);
  const Eigen::Vector2d c00 = field.cell_centre_m(0, 0);
  EXPECT_NEAR(c00.x(), 10.125e-3, 1e-12);
  EXPECT_NEAR(c00.y(), 20.125e-3, 1e-12);
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(50e-3, 50e-3)), 15e-3, 1e-9);
  EXPECT_NEAR(field.height_at_m(Eigen::Vector2d(5e-3, 50e-3)), -5e-3, 1e-12);     // outside
  EXPECT_NEAR(field.initial_volume_m3(), 100e-3 * 60e-3 * 20e-3, 1e-6 * 1.2e-4);  // float heights
  EXPECT_NEAR(field.material_volume_m3(), field.initial_volume_m3(), 1e-12);
  EXPECT_NEAR(field.removed_volume_m3(), 0.0, 1e-12);
}

TEST(HeightField, RoundsTheStockExtentToWholeCells) {
  const HeightField field(stock_mm(0, 0, 0, 10.1, 10.2, 5), 0.5e-3);
  EXPECT_EQ(field.cols(), 20);  // 20.2 cells
  EXPECT_EQ(field.rows(), 20);  // 20.4 cells
}

TEST(HeightField, RejectsAnInvertedStockAndABadResolution) {
  EXPECT_THROW(HeightField(stock_mm(0, 0, 0, 10, -10, 5)), InputError);
  EXPECT_THROW(HeightField(stock_mm(0, 0, 5, 10, 10, 5)), InputError);
  EXPECT_THROW(HeightField(stock_mm(0, 0, 0, 10, 10, 5), 0.0), InputError);
  EXPECT_THROW(HeightField(stock_mm(0, 0, 0, 10, 10, 5), -1e-3), InputError);
  EXPECT_THROW(HeightField(stock_mm(0, 0, 0, 10, 10, 5), std::nan("")), InputError);
  EXPECT_THROW(HeightField(stock_mm(0, 0, 0, 10000, 10000, 5), 0.1e-3), InputError);
  try {
    HeightField(stock_mm(0, 0, 0, 10, -10, 5));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("along y"), std::string::npos) << e.what();
  }
}

TEST(EngagementOptions, NamesTheViolatedField) {
  EngagementOptions o;
  EXPECT_NO_THROW(o.validate("opts"));
  o.axial_slices = 0;
  try {
    o.validate("opts");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "opts.axial_slices");
  }
  o.axial_slices = static_cast<int>(cutting::Engagement::kMaxSlices) + 1;
  EXPECT_THROW(o.validate("opts"), InputError);
  o.axial_slices = 8;
  o.angular_resolution_rad = -0.1;
  try {
    o.validate("opts");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "opts.angular_resolution_rad");
  }
}

TEST(HeightField, ThrowsNamingThePositionWhenCuttingBelowTheBottom) {
  HeightField field(stock_mm(0, 0, 0, 60, 40, 20));
  const cutting::Tool tool = flat_end_mill(10);
  field.sweep(tool, mm(20, 20, 25), mm(20, 20, 10));
  const double before = field.material_volume_m3();
  try {
    field.sweep(tool, mm(20, 20, 10), mm(40, 20, -1));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("below the stock bottom"), std::string::npos) << what;
    EXPECT_NE(what.find("40.000, 20.000, -1.000"), std::string::npos) << what;
  }
  EXPECT_DOUBLE_EQ(field.material_volume_m3(), before);  // unchanged
  // Cutting through to the bottom exactly is fine and never goes below it.
  EXPECT_NO_THROW(field.sweep(tool, mm(20, 20, 10), mm(40, 20, 0)));
  double lowest = 0.0;
  cv::minMaxLoc(field.heights_m(), &lowest);
  EXPECT_GE(lowest, 0.0);
  EXPECT_LT(lowest, 1e-9);
  // Below the bottom level but beside the stock (no overlap) is not a cut.
  EXPECT_NO_THROW(field.sweep(tool, mm(-10, 20, -3), mm(-10, 50, -3)));
  // A footprint reaching the first cell centres (x = 0.125 mm) is a cut.
  EXPECT_THROW(field.sweep(tool, mm(-4.8, 20, -3), mm(-4.8, 30, -3)), InputError);
  // A bull-nose 1 mm below the bottom reaches R − r_c + √(r_c² − (r_c − 1)²) = 4.732 mm.
  const cutting::Tool bull = test::bull_nose(10, 2);
  EXPECT_NO_THROW(field.sweep(bull, mm(-4.7, 20, -1), mm(-4.7, 30, -1)));
  EXPECT_THROW(field.sweep(bull, mm(-4.5, 20, -1), mm(-4.5, 30, -1)), InputError);
}

TEST(HeightField, AirMovesRemoveNothing) {
  HeightField field(stock_mm(0, 0, 0, 60, 40, 20));
  const cutting::Tool tool = flat_end_mill(10);
  field.sweep(tool, mm(-20, -20, 25), mm(80, 60, 25));  // above
  field.sweep(tool, mm(-20, 20, 10), mm(-6, 20, 10));   // beside, 1 mm clear of the edge
  field.sweep(tool, mm(10, 10, 20), mm(50, 30, 20));    // tip at the top face
  EXPECT_NEAR(field.removed_volume_m3(), 0.0, 1e-15);
}

TEST(HeightField, CopiesOwnTheirRaster) {
  HeightField field(stock_mm(0, 0, 0, 60, 40, 20));
  const cutting::Tool tool = flat_end_mill(10);
  HeightField copy = field;
  field.sweep(tool, mm(10, 20, 15), mm(50, 20, 15));
  EXPECT_GT(field.removed_volume_m3(), 1e-6);
  EXPECT_NEAR(copy.removed_volume_m3(), 0.0, 1e-15);
  copy = field;
  field.sweep(tool, mm(10, 20, 10), mm(50, 20, 10));
  EXPECT_LT(copy.removed_volume_m3(), field.removed_volume_m3() - 1e-6);
  HeightField moved = std::move(copy);
  EXPECT_GT(moved.removed_volume_m3(), 1e-6);
}

TEST(HeightField, RejectsANonPositiveToolDiameter) {
  HeightField field(stock_mm(0, 0, 0, 60, 40, 20));
  cutting::Tool tool = flat_end_mill(10);
  tool.diameter_m = 0.0;
  EXPECT_THROW(field.sweep(tool, mm(0, 0, 10), mm(10, 0, 10)), InputError);
  cutting::Engagement e;
  EXPECT_THROW(field.engagement(tool, mm(0, 0, 10), {1, 0}, {}, e), InputError);
}

}  // namespace
}  // namespace drivecal::workpiece
