#include "drivecal/report/report_index.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

#include "drivecal/core/error.hpp"

namespace drivecal::report {
namespace {

// The image's path as index.md links it: relative to the directory when inside it.
std::string link_target(const std::filesystem::path& directory, const std::filesystem::path& file) {
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::weakly_canonical(directory, ec);
  const std::filesystem::path target = std::filesystem::weakly_canonical(file, ec);
  if (!ec) {
    const std::filesystem::path relative = target.lexically_relative(base);
    if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  }
  return file.generic_string();
}

// Markdown-safe text of a title or reason (brackets would end a link text).
std::string plain(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '[' || c == ']' || c == '*' || c == '_' || c == '`' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out;
}

}  // namespace

std::string report_index_markdown(const std::filesystem::path& directory,
                                  const std::vector<std::pair<std::string, AxisReport>>& axes,
                                  const std::string& title) {
  std::ostringstream md;
  md << "# " << plain(title) << "\n\n";
  if (axes.empty()) md << "No axis was reported.\n";
  for (const auto& [axis, report] : axes) {
    md << "## Axis " << plain(axis) << "\n\n";
    if (report.files.empty()) md << "No plot was written for this axis.\n\n";
    for (const ReportFile& file : report.files) {
      const std::string target = link_target(directory, file.path);
      md << "### " << plain(file.title) << "\n\n";
      md << "![" << plain(file.title) << "](" << target << ")\n\n";
    }
    if (!report.skipped.empty()) {
      md << "Skipped plots:\n\n";
      for (const std::string& reason : report.skipped) md << "- " << plain(reason) << "\n";
      md << "\n";
    }
  }
  return md.str();
}

void write_report_index(const std::filesystem::path& directory,
                        const std::vector<std::pair<std::string, AxisReport>>& axes,
                        const std::string& title) {
  const std::filesystem::path path = directory / "index.md";
  const std::string text = report_index_markdown(directory, axes, title);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw IoError("cannot write the report index", path.string(),
                  "check that " + directory.string() + " exists and is writable");
  }
  out << text;
  out.close();
  if (!out) throw IoError("writing the report index failed", path.string());
}

}  // namespace drivecal::report
