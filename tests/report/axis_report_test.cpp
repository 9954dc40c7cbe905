#include "drivecal/report/axis_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>

#include "drivecal/compensator/compensator_design.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/modal/modal_fit.hpp"
#include "report_test_support.hpp"

namespace drivecal::report {
namespace {

// One-sided PSD of 0.012 N·m RMS white noise at 10 kHz (compensator tests' level), for the design.
constexpr double kNoisePsd = 0.012 * 0.012 / 5000.0;
// The FRF's noise: coherence falls visibly at the anti-resonance and towards 500 Hz.
constexpr double kFrfNoisePsd = 1e-5;

// Real results of one synthetic axis, computed once: FRF of the seed-like model with noise, the
// modal fit of it and the compensator designed on the fit.
struct Results {
  modal::ModalModel truth = test::seed_like_model();
  frf::FrfResult frf;
  modal::ModalFitResult modal;
  compensator::CompensatorResult compensator;
  identify::SweepIdentification sweep = test::synthetic_sweep();
};

const Results& results() {
  static const Results r = [] {
    const auto start = std::chrono::steady_clock::now();
    Results x;
    x.frf = test::synthetic_frf(x.truth, kFrfNoisePsd);
    x.modal = modal::fit_modal_model(x.frf.frf);
    x.compensator = compensator::design_compensator(x.modal.model, kNoisePsd);
    std::cout << "synthetic results in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
              << " s: " << x.modal.model.modes.size() << " modes, bandwidth "
              << x.compensator.bandwidth_hz << " Hz\n";
    return x;
  }();
  return r;
}

AxisReportInput full_input() {
  const Results& r = results();
  AxisReportInput in;
  in.axis = "X";
  in.sweep = &r.sweep;
  in.frf = &r.frf;
  in.modal = &r.modal;
  in.compensator = &r.compensator;
  in.reference_frf = [&r](double f) { return r.truth.evaluate(f); };
  return in;
}

AxisReportInput named(const std::string& axis) {
  AxisReportInput in;
  in.axis = axis;
  return in;
}

bool lists(const std::vector<std::string>& skipped, const std::string& start) {
  return std::any_of(skipped.begin(), skipped.end(),
                     [&](const std::string& s) { return s.rfind(start, 0) == 0; });
}

TEST(AxisReport, WritesEveryPlotOfACompleteAxis) {
  ASSERT_EQ(results().modal.model.modes.size(), 3u);  // the fit the plots show is a good one
  test::ScratchDirectory dir("full");
  const AxisReport report = write_axis_report(dir.path() / "report", full_input());
  EXPECT_TRUE(report.skipped.empty()) << report.skipped.front();
  const std::vector<std::string> names = {"X_frf.png",      "X_stabilisation.png",
                                          "X_stribeck.png", "X_presliding.png",
                                          "X_inertia.png",  "X_compensation.png"};
  ASSERT_EQ(report.files.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const ReportFile& f = report.files[i];
    EXPECT_EQ(f.path.filename(), names[i]);
    EXPECT_EQ(f.title.rfind("X: ", 0), 0u) << f.title;
    const cv::Mat image = test::read_png(f.path);
    ASSERT_FALSE(image.empty()) << f.path;
    EXPECT_EQ(image.cols, 1200);
    EXPECT_EQ(image.rows, 900);
    EXPECT_GT(test::ink_fraction(image), 0.02) << f.path;
  }
}

TEST(AxisReport, FrfPlotShowsMeasurementFitAndReference) {
  test::ScratchDirectory dir("frf");
  const AxisReport report = write_axis_report(dir.path(), full_input());
  const cv::Mat image = test::read_png(dir.path() / "X_frf.png");
  ASSERT_FALSE(image.empty());
  // The fit and the reference lie on the measurement, so each shows only in part.
  EXPECT_GT(test::count(test::colour_mask(image, Colour::blue)), 300);   // H1 and γ²
  EXPECT_GT(test::count(test::colour_mask(image, Colour::orange)), 50);  // H2
  EXPECT_GT(test::count(test::colour_mask(image, Colour::red)), 300);    // the modal fit
  EXPECT_GT(test::count(test::colour_mask(image, Colour::grey)), 100);   // mode markers
}

TEST(AxisReport, CompensationPlotShowsBothResponsesAndTheReference) {
  test::ScratchDirectory dir("compensation");
  write_axis_report(dir.path(), full_input());
  const cv::Mat image = test::read_png(dir.path() / "X_compensation.png");
  ASSERT_FALSE(image.empty());
  const cv::Mat blue = test::colour_mask(image, Colour::blue);
  const cv::Mat orange = test::colour_mask(image, Colour::orange);
  EXPECT_GT(test::count(blue), 1500);                                     // compensated, feasible
  EXPECT_GT(test::count(orange), 500);                                    // uncompensated
  EXPECT_GT(test::count(test::colour_mask(image, Colour::green)), 500);   // on the true plant
  EXPECT_GT(test::count(test::colour_mask(image, Colour::purple)), 200);  // C·H1
  // The response panel is the top half: the compensated line lies there, at |C·G| ≈ 1 over a
  // wide band (most blue pixels of the top half in one band of rows).
  const cv::Mat top = blue(cv::Rect(0, 0, image.cols, image.rows / 2));
  EXPECT_GT(test::count(top), 500);
}

TEST(AxisReport, SkipsThePlotsOfAbsentPartsWithTheReason) {
  test::ScratchDirectory dir("frf_only");
  AxisReportInput in;
  in.axis = "Y";
  in.frf = &results().frf;
  const AxisReport report = write_axis_report(dir.path(), in);
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_EQ(report.files[0].path.filename(), "Y_frf.png");
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "Y_frf.png"));
  EXPECT_EQ(report.skipped.size(), 5u);
  EXPECT_TRUE(lists(report.skipped, "stabilisation: no modal fit"));
  EXPECT_TRUE(lists(report.skipped, "stribeck: no sweep identification"));
  EXPECT_TRUE(lists(report.skipped, "presliding: no sweep identification"));
  EXPECT_TRUE(lists(report.skipped, "inertia: no sweep identification"));
  EXPECT_TRUE(lists(report.skipped, "compensation: no compensator"));

  const AxisReport nothing = write_axis_report(dir.path(), named("Z"));
  EXPECT_TRUE(nothing.files.empty());
  EXPECT_EQ(nothing.skipped.size(), 6u);
  EXPECT_TRUE(lists(nothing.skipped, "frf: no FRF result"));
}

TEST(AxisReport, CompensationNeedsTheFittedModel) {
  test::ScratchDirectory dir("no_model");
  AxisReportInput in;
  in.axis = "X";
  in.compensator = &results().compensator;
  const AxisReport report = write_axis_report(dir.path(), in);
  EXPECT_TRUE(report.files.empty());
  EXPECT_TRUE(lists(report.skipped, "compensation: the fitted model"));
}

TEST(AxisReport, MalformedResultsAreSkippedNotPlotted) {
  test::ScratchDirectory dir("malformed");
  frf::FrfResult frf = results().frf;
  frf.frf.h1.pop_back();
  const compensator::CompensatorResult empty;  // no compensator in it
  AxisReportInput in;
  in.axis = "X";
  in.frf = &frf;
  in.modal = &results().modal;
  in.compensator = &empty;
  const AxisReport report = write_axis_report(dir.path(), in);
  EXPECT_TRUE(lists(report.skipped, "frf: the FRF's h1 and frequency_hz differ"));
  EXPECT_TRUE(lists(report.skipped, "compensation: the compensator result holds no compensator"));
  ASSERT_EQ(report.files.size(), 1u);  // the stabilisation diagram
  EXPECT_EQ(report.files[0].path.filename(), "X_stabilisation.png");
}

TEST(AxisReport, UnidentifiedSweepPartsAreSkippedWithTheirReasons) {
  test::ScratchDirectory dir("unidentified");
  identify::SweepIdentification sweep = test::synthetic_sweep();
  sweep.inertia = {};
  sweep.inertia.reason = "only 3 usable samples";
  sweep.presliding = {};
  sweep.presliding.reason = "no pre-sliding segment";
  sweep.friction.negative = {};
  sweep.friction.negative.direction = -1;
  sweep.friction.negative.reason = "2 plateaus < 5";
  AxisReportInput in;
  in.axis = "X";
  in.sweep = &sweep;
  const AxisReport report = write_axis_report(dir.path(), in);
  EXPECT_TRUE(lists(report.skipped, "inertia: not identified: only 3 usable samples"));
  EXPECT_TRUE(lists(report.skipped, "presliding: not identified: no pre-sliding segment"));
  // The positive direction alone still makes a Stribeck plot.
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_EQ(report.files[0].path.filename(), "X_stribeck.png");
  const cv::Mat image = test::read_png(report.files[0].path);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(test::count(test::colour_mask(image, Colour::blue)), 300);
  EXPECT_EQ(test::count(test::colour_mask(image, Colour::red)), 0);

  sweep.friction.positive = {};
  sweep.friction.positive.reason = "no plateaus";
  const AxisReport none = write_axis_report(dir.path(), in);
  EXPECT_TRUE(none.files.empty());
  EXPECT_TRUE(lists(none.skipped, "stribeck: no plateaus in either direction"));
}

TEST(AxisReport, UsesTheRequestedPageSize) {
  test::ScratchDirectory dir("page");
  AxisReportInput in = full_input();
  in.compensator = nullptr;
  in.modal = nullptr;
  in.sweep = nullptr;
  in.width_px = 640;
  in.height_px = 480;
  const AxisReport report = write_axis_report(dir.path(), in);
  ASSERT_EQ(report.files.size(), 1u);
  const cv::Mat image = test::read_png(report.files[0].path);
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
}

TEST(AxisReport, RejectsAnAxisNameThatIsNoFileName) {
  test::ScratchDirectory dir("bad_axis");
  for (const char* name : {"", "X/Y", "../X", "X Y"}) {
    try {
      write_axis_report(dir.path(), named(name));
      ADD_FAILURE() << "accepted \"" << name << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "AxisReportInput.axis");
    }
  }
}

TEST(AxisReport, UnwritableDirectoryGivesIoErrorNamingIt) {
  test::ScratchDirectory dir("bad_dir");
  const auto file = dir.path() / "file";
  std::ofstream(file) << "x";
  AxisReportInput in;
  in.axis = "X";
  in.frf = &results().frf;
  try {
    write_axis_report(file / "report", in);
    FAIL() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find((file / "report").string()), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace drivecal::report
