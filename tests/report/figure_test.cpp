#include "drivecal/report/figure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include "drivecal/core/error.hpp"
#include "report_test_support.hpp"

namespace drivecal::report {
namespace {

using test::bounds;
using test::colour_mask;
using test::count;
using test::read_png;
using test::ScratchDirectory;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Series line(std::vector<double> x, std::vector<double> y, Colour colour,
            SeriesStyle style = SeriesStyle::line) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.colour = colour;
  s.style = style;
  s.line_width = 3.0;
  return s;
}

// One panel on fixed unit ranges, no legend and no titles: the only colours are the series'.
Figure unit_figure(std::vector<Series> series) {
  Panel p;
  p.x_range = Range{0.0, 1.0};
  p.y_range = Range{0.0, 1.0};
  p.legend = false;
  p.series = std::move(series);
  Figure f;
  f.panels.push_back(std::move(p));
  return f;
}

TEST(WritePng, WritesAnImageOfTheRequestedSize) {
  ScratchDirectory dir("size");
  const auto path = dir.path() / "plot.png";
  write_png(unit_figure({line({0, 1}, {0, 1}, Colour::blue)}), path, 800, 600);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 800);
  EXPECT_EQ(image.rows, 600);
  // White page, some ink (frame, ticks, labels, the line), but mostly white.
  const double ink = test::ink_fraction(image);
  EXPECT_GT(ink, 0.005);
  EXPECT_LT(ink, 0.5);
}

TEST(WritePng, DrawsEachSeriesInItsColourWhereItsDataIs) {
  ScratchDirectory dir("colour");
  const auto path = dir.path() / "plot.png";
  // Red high (y = 0.8), blue low (y = 0.2), both across the whole width.
  write_png(
      unit_figure({line({0, 1}, {0.8, 0.8}, Colour::red), line({0, 1}, {0.2, 0.2}, Colour::blue)}),
      path);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  const cv::Mat red = colour_mask(image, Colour::red);
  const cv::Mat blue = colour_mask(image, Colour::blue);
  ASSERT_GT(count(red), 500);
  ASSERT_GT(count(blue), 500);
  const cv::Rect r = bounds(red);
  const cv::Rect b = bounds(blue);
  EXPECT_LE(r.height, 8);  // a horizontal line
  EXPECT_LE(b.height, 8);
  EXPECT_GT(r.width, image.cols / 2);  // spanning the panel
  EXPECT_LT(r.y, image.rows / 2);      // red in the upper half, blue in the lower
  EXPECT_GT(b.y, image.rows / 2);
  // 0.8 and 0.2 sit symmetrically about the panel's middle.
  const cv::Rect panel_x = r;  // the red line spans the viewport from x = 0 to 1
  const double middle = 0.5 * (test::mean_row(red) + test::mean_row(blue));
  EXPECT_NEAR(test::mean_column(red), panel_x.x + 0.5 * panel_x.width, 3.0);
  EXPECT_GT(middle, 0.3 * image.rows);
  EXPECT_LT(middle, 0.7 * image.rows);
}

TEST(WritePng, PlacesDataOnALogAxisByItsLogarithm) {
  ScratchDirectory dir("log");
  const auto path = dir.path() / "plot.png";
  Panel p;
  p.log_x = true;
  p.x_range = Range{1.0, 1000.0};
  p.y_range = Range{0.0, 1.0};
  p.legend = false;
  // Vertical strokes at 2, 10 and 50: on a log axis 10 lies midway between 2 and 50.
  p.series = {line({2, 2}, {0.1, 0.9}, Colour::green), line({10, 10}, {0.1, 0.9}, Colour::red),
              line({50, 50}, {0.1, 0.9}, Colour::blue)};
  Figure f;
  f.panels = {p};
  write_png(f, path);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  const double g = test::mean_column(colour_mask(image, Colour::green));
  const double r = test::mean_column(colour_mask(image, Colour::red));
  const double b = test::mean_column(colour_mask(image, Colour::blue));
  EXPECT_NEAR(r, 0.5 * (g + b), 2.0);
  EXPECT_GT(b - g, 0.2 * image.cols);  // log10(25) of 3 decades ≈ 47 % of the panel width
}

TEST(WritePng, NanBreaksALineAndDoesNotCrash) {
  ScratchDirectory dir("nan");
  const auto path = dir.path() / "plot.png";
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(i / 100.0);
    y.push_back(i >= 40 && i <= 60 ? kNaN : 0.5);
  }
  x[10] = kNaN;  // a NaN x is skipped too
  write_png(unit_figure({line(x, y, Colour::red)}), path);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  const cv::Mat red = colour_mask(image, Colour::red);
  const cv::Rect r = bounds(red);  // x from 0 to 1: the panel's width
  ASSERT_GT(r.width, image.cols / 2);
  // No red between x = 0.41 and 0.59 (the line stops at 0.39 and restarts at 0.61).
  const int c0 = r.x + static_cast<int>(0.41 * r.width);
  const int c1 = r.x + static_cast<int>(0.59 * r.width);
  EXPECT_EQ(count(red(cv::Rect(c0, 0, c1 - c0, image.rows))), 0);
  // Red on both sides of the gap.
  EXPECT_GT(count(red(cv::Rect(r.x, 0, c0 - r.x, image.rows))), 100);
  EXPECT_GT(count(red(cv::Rect(c1, 0, r.x + r.width - c1, image.rows))), 100);
}

TEST(WritePng, SkipsNonPositiveValuesOnALogAxis) {
  Panel p;
  p.log_y = true;
  p.series = {line({1, 2, 3}, {0.0, -1.0, kNaN}, Colour::red)};
  EXPECT_FALSE(p.has_data());
  p.series[0].y[2] = 0.5;
  EXPECT_TRUE(p.has_data());
}

TEST(WritePng, PanelsWithoutDataShowNoDataInsteadOfCrashing) {
  ScratchDirectory dir("empty");
  const auto path = dir.path() / "plot.png";
  Figure f;
  f.title = "nothing to show";
  Panel empty;
  empty.title = "no series at all";
  Panel all_nan;
  all_nan.title = "only NaN";
  all_nan.log_x = all_nan.log_y = true;
  all_nan.series = {line({kNaN, 1.0}, {1.0, kNaN}, Colour::red)};
  Panel zero_size;
  zero_size.series = {line({}, {}, Colour::blue, SeriesStyle::points)};
  f.panels = {empty, all_nan, zero_size};
  ASSERT_FALSE(all_nan.has_data());
  write_png(f, path, 600, 600);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(test::ink_fraction(image), 0.002);  // frames and "no data" text
  EXPECT_EQ(count(colour_mask(image, Colour::red)), 0);
}

TEST(WritePng, DrawsPointsErrorBarsMarkersAndALegend) {
  ScratchDirectory dir("all");
  const auto path = dir.path() / "plot.png";
  Panel p;
  p.title = "all features: σ₀, ζ, N·m, #1 and 100 %";
  p.x_label = "|v| (rad/s)";
  p.y_label = "|T| (N·m)";
  p.log_x = true;
  Series pts =
      line({0.01, 0.1, 1.0, 10.0}, {0.5, 0.45, 0.42, 0.44}, Colour::purple, SeriesStyle::points);
  pts.y_error = {0.01, 0.02, kNaN, -1.0};
  pts.label = "plateaus";
  pts.symbol = Symbol::square;
  Series fit = line({0.01, 10.0}, {0.5, 0.44}, Colour::green, SeriesStyle::dashed);
  fit.label = "fit";
  p.series = {pts, fit};
  p.markers = {{0.05, "v_s 0.05 rad/s", Colour::orange, true}, {1e6, "outside", Colour::red}};
  Figure f;
  f.title = "features";
  f.panels = {p};
  write_png(f, path);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(count(colour_mask(image, Colour::purple)), 50);
  EXPECT_GT(count(colour_mask(image, Colour::green)), 50);
  EXPECT_GT(count(colour_mask(image, Colour::orange)), 20);
  EXPECT_EQ(count(colour_mask(image, Colour::red)), 0);  // the marker outside is not drawn
}

TEST(WritePng, StacksPanelsByTheirRelativeHeights) {
  ScratchDirectory dir("stack");
  const auto path = dir.path() / "plot.png";
  Figure f = unit_figure({line({0.25, 0.25}, {0, 1}, Colour::red)});  // full height stroke
  Panel lower = f.panels[0];
  lower.series = {line({0.5, 0.5}, {0, 1}, Colour::blue)};
  f.panels[0].relative_height = 3.0;
  f.panels.push_back(lower);
  write_png(f, path, 800, 800);
  const cv::Mat image = read_png(path);
  const cv::Rect r = bounds(colour_mask(image, Colour::red));
  const cv::Rect b = bounds(colour_mask(image, Colour::blue));
  ASSERT_GT(r.height, 0);
  ASSERT_GT(b.height, 0);
  EXPECT_LT(r.y + r.height, b.y);       // top panel above
  EXPECT_GT(r.height, 2.5 * b.height);  // about three times as tall (margins aside)
  EXPECT_LT(r.height, 4.5 * b.height);
}

TEST(WritePng, OverwritesAnExistingFileAndLeavesNoTemporaryFiles) {
  ScratchDirectory dir("overwrite");
  const auto path = dir.path() / "plot.png";
  {
    std::ofstream old(path);
    old << "old";
  }
  write_png(unit_figure({line({0, 1}, {0, 1}, Colour::blue)}), path, 300, 200);
  const cv::Mat image = read_png(path);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 300);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(WritePng, PrintsNothing) {
  ScratchDirectory dir("quiet");
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  write_png(unit_figure({line({0, 1}, {0, 1}, Colour::blue)}), dir.path() / "plot.png");
  EXPECT_THROW(write_png(unit_figure({}), dir.path() / "missing" / "plot.png"), IoError);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST(WritePng, MissingOrUnwritableDirectoryGivesIoErrorNamingThePath) {
  ScratchDirectory dir("unwritable");
  const Figure f = unit_figure({line({0, 1}, {0, 1}, Colour::blue)});
  const auto missing = dir.path() / "no" / "such" / "plot.png";
  try {
    write_png(f, missing);
    FAIL() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  // A regular file where the directory should be: fails for root too.
  const auto file = dir.path() / "file";
  std::ofstream(file) << "x";
  const auto below_file = file / "plot.png";
  try {
    write_png(f, below_file);
    FAIL() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(below_file.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_png(f, dir.path()), IoError);  // a directory, not a file
}

TEST(WritePng, RejectsInvalidFiguresNamingTheField) {
  ScratchDirectory dir("invalid");
  const auto path = dir.path() / "plot.png";
  const auto field_of = [&](const Figure& f, int w = 1200, int h = 900) -> std::string {
    try {
      write_png(f, path, w, h);
    } catch (const InputError& e) {
      return e.where();
    }
    return "no error";
  };
  EXPECT_EQ(field_of(Figure{}), "Figure.panels");
  Figure sizes = unit_figure({line({0, 1}, {0, 1, 2}, Colour::blue)});
  EXPECT_EQ(field_of(sizes), "Figure.panels[0].series[0].y");
  Figure errors = unit_figure({line({0, 1}, {0, 1}, Colour::blue)});
  errors.panels[0].series[0].y_error = {0.1};
  EXPECT_EQ(field_of(errors), "Figure.panels[0].series[0].y_error");
  Figure log_range = unit_figure({});
  log_range.panels[0].log_y = true;  // y_range starts at 0
  EXPECT_EQ(field_of(log_range), "Figure.panels[0].y_range");
  Figure height = unit_figure({});
  height.panels[0].relative_height = 0.0;
  EXPECT_EQ(field_of(height), "Figure.panels[0].relative_height");
  EXPECT_NE(field_of(unit_figure({}), 50, 900), "no error");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(WritePng, IsSafeToCallFromSeveralThreads) {
  ScratchDirectory dir("threads");
  const Figure f = unit_figure({line({0, 1}, {0.8, 0.8}, Colour::red)});
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 2; ++k) {
        write_png(f, dir.path() / ("plot" + std::to_string(t) + std::to_string(k) + ".png"), 400,
                  300);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < 3; ++t) {
    for (int k = 0; k < 2; ++k) {
      const cv::Mat image =
          read_png(dir.path() / ("plot" + std::to_string(t) + std::to_string(k) + ".png"));
      ASSERT_FALSE(image.empty());
      EXPECT_GT(count(colour_mask(image, Colour::red)), 100);
    }
  }
}

}  // namespace
}  // namespace drivecal::report
