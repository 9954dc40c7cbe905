#pragma once
// `drivecal report RUN.h5 -o DIR`: reads and validates the run log, writes the report, prints
// what it wrote (and the reader's warnings, e.g. a log left by a killed monitor).

#include <filesystem>
#include <iosfwd>

#include "drivecal/runreport/run_report.hpp"

namespace drivecal::runreport {

struct ReportCommand {
  std::filesystem::path run_file;          // RUN.h5
  std::filesystem::path output_directory;  // DIR
  std::filesystem::path csv_file;          // optional: also the per-block summary CSV
  RunReportOptions options;
  bool quiet = false;  // no summary on `out`
};

// Returns the exit status (0). Errors are thrown (drivecal::Error) for the app to print.
int run_report_command(const ReportCommand& command, std::ostream& out, std::ostream& err);

}  // namespace drivecal::runreport
