#include "drivecal/runreport/report_command.hpp"

#include <ostream>

#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/run_log_reader.hpp"

namespace drivecal::runreport {

int run_report_command(const ReportCommand& command, std::ostream& out, std::ostream& err) {
  command.options.validate();
  const runlog::RunLog log = runlog::read_run_log(command.run_file);
  for (const std::string& w : log.warnings) err << "drivecal report: warning: " << w << "\n";
  const RunReport report = write_run_report(log, command.output_directory, command.options);
  if (!command.csv_file.empty()) {
    const auto blocks = runlog::block_summaries(log);
    runlog::write_block_summary_csv(command.csv_file, blocks);
  }
  if (!command.quiet) {
    out << "Report of " << command.run_file.string() << " in " << command.output_directory.string()
        << ":\n";
    for (const ReportImage& image : report.images) {
      out << "  " << image.path.filename().string() << "  " << image.title << "\n";
    }
    for (const std::string& s : report.skipped) out << "  not drawn: " << s << "\n";
    out << "  index.md\n";
    if (!command.csv_file.empty()) out << "Block summary: " << command.csv_file.string() << "\n";
  }
  return 0;
}

}  // namespace drivecal::runreport
