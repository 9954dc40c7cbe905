#pragma once
// index.md of a report directory (docs/report.md): per axis its images with their titles and the
// plots that were skipped, with the reasons.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "drivecal/report/axis_report.hpp"

namespace drivecal::report {

// Writes `directory`/index.md (plain markdown). Images inside the directory are linked by their
// path relative to it. Throws IoError naming the file when it cannot be written.
void write_report_index(const std::filesystem::path& directory,
                        const std::vector<std::pair<std::string, AxisReport>>& axes,
                        const std::string& title);

// The markdown write_report_index writes.
std::string report_index_markdown(const std::filesystem::path& directory,
                                  const std::vector<std::pair<std::string, AxisReport>>& axes,
                                  const std::string& title);

}  // namespace drivecal::report
