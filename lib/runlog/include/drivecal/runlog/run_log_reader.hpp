#pragma once
// Reads and validates a run log (docs/run-log-format.md, "Reading"). Every violation is an
// InputError naming the file and the object, e.g.
//   "RUN.h5: /signals/time: row 812: time decreases (4.06 after 4.07)"
//   "RUN.h5: /events/message: 12 rows, the table's other datasets 13"
// a missing or unreadable file an IoError. HDF5 prints nothing. Files left by a killed writer
// (SWMR or open-for-writing marks) are read up to their last flush, with a warning.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "drivecal/runlog/run_header.hpp"

namespace drivecal::runlog {

struct ColumnData {
  std::string name;
  std::string unit;
  std::vector<double> values;
};

struct TextColumnData {
  std::string name;
  std::vector<std::string> values;
};

struct TableData {
  std::string name;
  double rate_hz = 0.0;
  std::size_t rows = 0;
  std::uint64_t dropped_rows = 0;  // rows the writer had to drop (ring overflow); 0 if unknown
  std::vector<std::pair<std::string, std::string>> attributes;  // further string attributes
  std::vector<ColumnData> columns;                              // in the file's order
  std::vector<TextColumnData> text_columns;

  bool has(std::string_view column) const noexcept;       // numeric column present
  bool has_text(std::string_view column) const noexcept;  // text column present
  // The values of a column; InputError naming the table if absent.
  const std::vector<double>& values(std::string_view column) const;
  const std::vector<std::string>& texts(std::string_view column) const;
  const std::string& unit(std::string_view column) const;
};

struct RunLog {
  std::string source;  // the file as named in messages
  std::int64_t format_version = 0;
  RunHeader header;
  std::string end_time_utc;  // empty if the writer never finished
  bool complete = false;     // attribute complete = 1
  bool finished = false;     // the writer closed the file (end_time_utc and rows present)
  std::string stop_reason;
  std::vector<std::pair<std::string, std::string>> end_attributes;  // further root strings
  std::vector<TableData> tables;                                    // in the file's order
  std::vector<std::string> warnings;

  bool has_table(std::string_view name) const noexcept;
  const TableData& table(std::string_view name) const;  // InputError naming the file if absent
};

struct ReadOptions {
  std::size_t max_rows = std::size_t{200'000'000};  // per table
  std::size_t max_tables = 64;
  std::size_t max_value_bytes = std::size_t{16} << 30;  // all values of the file
  std::size_t max_image_bytes = std::size_t{4} << 30;   // in-memory copy of a marked file
};

RunLog read_run_log(const std::filesystem::path& path, const ReadOptions& options = {});
// Validates a run log held in memory (an HDF5 file image); never touches the file system.
RunLog read_run_log_image(std::span<const std::byte> image, const std::string& source_name,
                          const ReadOptions& options = {});

}  // namespace drivecal::runlog
