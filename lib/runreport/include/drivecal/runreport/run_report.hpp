#pragma once
// The plots of one run of drivecal-monitor (docs/run-report.md): from a run log
// (docs/run-log-format.md) PNGs of the measured against the virtual load along the tool path,
// the spindle torque, the feed override, with the events marked, and DIR/index.md with the run's
// provenance, its events and its per-block summary.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/runlog/run_log_reader.hpp"

namespace drivecal::runreport {

struct RunReportOptions {
  int width_px = 1400;  // page size of every PNG
  int height_px = 1000;
  // Most points drawn per series; longer series are reduced to a min/max envelope per bucket, so
  // peaks stay visible. ≥ 100.
  std::size_t max_points = 8000;
  // Most event markers labelled per plot (further events are drawn without label).
  std::size_t max_event_labels = 30;

  void validate() const;  // InputError naming the field
};

struct ReportImage {
  std::filesystem::path path;  // inside the report directory
  std::string title;
};

struct RunReport {
  std::filesystem::path directory;
  std::filesystem::path index;       // directory/index.md
  std::vector<ReportImage> images;   // written
  std::vector<std::string> skipped;  // "<plot>: <reason>" for plots without data
};

// Writes the PNGs and index.md of `log` into `directory` (created if missing). Throws IoError
// naming the path when a file cannot be written, InputError for invalid options.
RunReport write_run_report(const runlog::RunLog& log, const std::filesystem::path& directory,
                           const RunReportOptions& options = {});

// The markdown of index.md.
std::string run_report_markdown(const runlog::RunLog& log, const RunReport& report);

}  // namespace drivecal::runreport
