// write_run_report and the `drivecal report` command on a run log with known signals: a linear
// cut along X (0 → 60 mm at 10 mm/s, engaged from 10 to 50 mm), the measured load following the
// virtual one until a tooth breaks at t = 4 s (one event), override 100 % then 80 %, blocks
// N10..N30. The PNGs must exist and show the measured (blue), virtual (orange) and event (red)
// colours; index.md lists the provenance, the event and the blocks.
#include "drivecal/runreport/run_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/report/figure.hpp"
#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/run_log_writer.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "drivecal/runreport/report_command.hpp"

namespace drivecal::runreport {
namespace {

using ::testing::HasSubstr;
using namespace drivecal::runlog;

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::path(DRIVECAL_BINARY_DIR) / "tests" / "runreport_tmp" /
            (std::to_string(::getpid()) + "_" + std::to_string(counter.fetch_add(1)));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (std::getenv("DRIVECAL_KEEP_TEST_FILES") == nullptr) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

constexpr double kDuration_s = 6.0;
constexpr double kFeed_mm_per_s = 10.0;
constexpr double kBreak_s = 4.0;

struct Columns {
  bool spindle = true;
  bool positions = true;
};

void write_run(const std::filesystem::path& path, Columns with = {}) {
  RunHeader h;
  h.tool_version = "drivecal-monitor test";
  h.start_time_utc = "2026-12-13T11:00:00Z";
  h.profile_path = "virtual.json";
  h.profile_sha256 = std::string(64, 'c');
  h.process_path = "line.h5";
  WriterOptions o;
  o.sync_to_disk = false;
  std::vector<TableSpec> tables = {signals_table(1000.0), control_table(10.0), events_table(),
                                   blocks_table()};
  tables[0].ring_rows = 8192;  // all 6000 rows are pushed at once, faster than real time
  RunLogWriter w(path, h, tables, o);
  const TableId sig = w.table("signals");
  const TableId ctl = w.table("control");
  const TableId evt = w.table("events");
  const TableId blk = w.table("blocks");
  const TableSpec& ss = w.spec(sig);
  const TableSpec& cs = w.spec(ctl);
  std::vector<double> row(ss.columns.size(), std::nan(""));
  std::vector<double> crow(cs.columns.size(), std::nan(""));
  auto set = [](const TableSpec& s, std::vector<double>& r, const char* name, double v) {
    r[s.column_index(name)] = v;
  };
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.03);
  BlockSummarizer summarizer;
  std::array<double, kBlockRowValues> brow{};
  const auto n = static_cast<std::size_t>(kDuration_s * 1000.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    const double override_fraction = t < 3.0 ? 1.0 : 0.8;
    const double x_mm = kFeed_mm_per_s * t;  // (ignores the override: fine for a plot test)
    const bool engaged = x_mm >= 10.0 && x_mm <= 50.0;
    const double block = x_mm < 10.0 ? 10 : x_mm < 50.0 ? 20 : 30;
    const double virtual_force = engaged ? 300.0 : 0.0;
    const double virtual_torque = engaged ? 2.0 : 0.0;
    const double health = t < kBreak_s ? 1.0 : 0.5;
    set(ss, row, "time", t);
    set(ss, row, "block", block);
    set(ss, row, "tool", 3);
    if (with.positions) {
      set(ss, row, "x", x_mm);
      set(ss, row, "y", 0.0);
      set(ss, row, "z", -2.0);
    }
    set(ss, row, "resultant_xy", virtual_force * health * (1.0 + noise(rng)) + 5.0);
    set(ss, row, "virtual_resultant", virtual_force);
    if (with.spindle) {
      set(ss, row, "spindle_torque", virtual_torque * health * (1.0 + noise(rng)));
      set(ss, row, "virtual_torque", virtual_torque);
    }
    set(ss, row, "override", override_fraction);
    ASSERT_TRUE(w.push(sig, row));
    if (i % 100 == 0) {
      set(cs, crow, "time", t);
      set(cs, crow, "block", block);
      set(cs, crow, "tool", 3);
      set(cs, crow, "quantity", 0);
      set(cs, crow, "override_written", override_fraction);
      set(cs, crow, "override_effective", override_fraction);
      set(cs, crow, "measured_force", virtual_force * health);
      set(cs, crow, "virtual_force", virtual_force);
      set(cs, crow, "reference_force", 320.0);
      ASSERT_TRUE(w.push(ctl, crow));
      if (auto done = summarizer.observe({t, static_cast<long>(block), 3,
                                          LoadQuantity::resultant_force, virtual_force * health,
                                          virtual_force, 320.0, override_fraction, engaged})) {
        block_row(*done, brow);
        ASSERT_TRUE(w.push(blk, brow));
      }
    }
    if (i == static_cast<std::size_t>(kBreak_s * 1000.0)) {
      std::vector<double> e(w.spec(evt).columns.size(), std::nan(""));
      e[0] = t;
      e[1] = block;
      e[2] = x_mm;
      e[3] = 0.0;
      e[4] = -2.0;
      e[5] = 3;
      e[6] = 2;
      e[7] = -0.5;
      const std::string_view texts[] = {"tooth_breakage", "tooth 2 of T3 broken: feed hold"};
      ASSERT_TRUE(w.push(evt, e, texts));
      summarizer.count_event();
    }
  }
  if (auto done = summarizer.finish()) {
    block_row(*done, brow);
    ASSERT_TRUE(w.push(blk, brow));
  }
  w.close({true, "program finished", {}});
}

int pixels_of(const cv::Mat& image, report::Colour colour) {
  const report::Rgb c = report::rgb(colour);
  constexpr int kTolerance = 12;
  int n = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int col = 0; col < image.cols; ++col) {
      const cv::Vec3b p = image.at<cv::Vec3b>(r, col);  // BGR
      if (std::abs(p[2] - c.r) <= kTolerance && std::abs(p[1] - c.g) <= kTolerance &&
          std::abs(p[0] - c.b) <= kTolerance) {
        ++n;
      }
    }
  }
  return n;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RunReport, WritesThePlotsWithMeasuredVirtualAndEventColours) {
  TempDir dir;
  const auto run = dir.path() / "run.h5";
  write_run(run);
  const RunLog log = read_run_log(run);
  const RunReport r = write_run_report(log, dir.path() / "report");
  std::vector<std::string> names;
  for (const ReportImage& image : r.images) names.push_back(image.path.filename().string());
  EXPECT_THAT(names, ::testing::ElementsAre("load_along_path.png", "load_over_time.png",
                                            "spindle_torque.png", "control.png"));
  EXPECT_TRUE(r.skipped.empty()) << r.skipped.front();
  for (const ReportImage& image : r.images) {
    const cv::Mat png = cv::imread(image.path.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << image.path;
    EXPECT_EQ(png.cols, 1400);
    EXPECT_EQ(png.rows, 1000);
    // control.png draws 60 control periods with thin lines, the others 6000 samples; a legend
    // entry alone is below 100 pixels.
    const int line_pixels = image.path.filename() == "control.png" ? 150 : 500;
    EXPECT_GT(pixels_of(png, report::Colour::blue), line_pixels) << image.path << ": measured";
    EXPECT_GT(pixels_of(png, report::Colour::orange), line_pixels) << image.path << ": virtual";
    EXPECT_GT(pixels_of(png, report::Colour::red), 50) << image.path << ": event marker";
  }
  const cv::Mat path_png = cv::imread((dir.path() / "report/load_along_path.png").string());
  EXPECT_GT(pixels_of(path_png, report::Colour::green), 300) << "override";
}

TEST(RunReport, IndexListsProvenancePlotsTheEventAndTheBlocks) {
  TempDir dir;
  const auto run = dir.path() / "run.h5";
  write_run(run);
  const RunReport r = write_run_report(read_run_log(run), dir.path() / "report");
  const std::string md = read_text(r.index);
  EXPECT_THAT(md, HasSubstr("# Run report: run.h5"));
  EXPECT_THAT(md, HasSubstr("| written by | drivecal-monitor test |"));
  EXPECT_THAT(md, HasSubstr("| complete | yes — program finished |"));
  EXPECT_THAT(md, HasSubstr("virtual.json (sha256 `" + std::string(64, 'c') + "`)"));
  EXPECT_THAT(md, HasSubstr("| /signals | 6000 rows at 1000 Hz, t = 0 … 5.999 s |"));
  EXPECT_THAT(md, HasSubstr("![" + r.images[0].title + "](load_along_path.png)"));
  EXPECT_THAT(md, HasSubstr("## Events (1)"));
  EXPECT_THAT(md, HasSubstr("| 4.0000 | 20 | 40.000 | 0.000 | -2.000 | 3 | 2 | tooth_breakage | "
                            "-0.5 | tooth 2 of T3 broken: feed hold |"));
  EXPECT_THAT(md, HasSubstr("## Blocks (3)"));
  // Block 20: engaged from 1.0 to 4.9 s at the control rate, 300 N then 150 N after the break.
  EXPECT_THAT(md, HasSubstr("| 20 | 3 | 1.000 | 4.900 | force (N) | 300 |"));
  EXPECT_THAT(md, HasSubstr("| 320 | 80.0 | 100.0 | 1 |"));
}

TEST(RunReport, SkipsPlotsWithoutTheirSignalsAndSaysWhy) {
  TempDir dir;
  const auto run = dir.path() / "run.h5";
  write_run(run, {.spindle = false, .positions = false});
  const RunReport r = write_run_report(read_run_log(run), dir.path() / "report");
  EXPECT_THAT(r.skipped, ::testing::Contains(HasSubstr("load_along_path: no tool positions")));
  std::vector<std::string> names;
  for (const ReportImage& image : r.images) names.push_back(image.path.filename().string());
  EXPECT_THAT(names, ::testing::Contains("load_over_time.png"));
  EXPECT_THAT(read_text(r.index), HasSubstr("Not drawn:"));
}

TEST(RunReport, CommandWritesReportAndCsvAndPrintsWhatItWrote) {
  TempDir dir;
  const auto run = dir.path() / "run.h5";
  write_run(run);
  ReportCommand c;
  c.run_file = run;
  c.output_directory = dir.path() / "out";
  c.csv_file = dir.path() / "blocks.csv";
  std::ostringstream out, err;
  EXPECT_EQ(run_report_command(c, out, err), 0);
  EXPECT_THAT(out.str(), HasSubstr("load_along_path.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "index.md"));
  const std::string csv = read_text(c.csv_file);
  EXPECT_THAT(csv, HasSubstr("20,3,1.0000,4.9000,resultant_force,N,300,"));
  EXPECT_EQ(err.str(), "");
  c.run_file = dir.path() / "missing.h5";
  EXPECT_THROW(run_report_command(c, out, err), IoError);
}

}  // namespace
}  // namespace drivecal::runreport
