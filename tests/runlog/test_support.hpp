#pragma once
// Shared helpers of the run log tests: temporary folders, a run log with known contents (every
// value an exact function of table, column and row), raw HDF5 edits for malformed files, and
// running the h5py oracle.

#include <hdf5.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/runlog/run_log_writer.hpp"

namespace drivecal::runlog::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path file(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Rows of the known log.
inline constexpr std::size_t kSignalRows = 3000;  // 3 s at 1 kHz
inline constexpr std::size_t kControlRows = 30;   // 3 s at 10 Hz
inline constexpr std::size_t kEventRows = 5;
inline constexpr std::size_t kBlockRows = 3;

// The value of numeric column `column` (index in the table's spec) at `row`; "time" columns are
// row / rate (rate 1000 for signals, 10 for control, 1 for events), "block" is 10 + row /
// (rows / 3); everything else column · 1000 + row · 0.25 (exact in binary).
double known_value(const TableSpec& spec, std::size_t column, std::size_t row);
std::string known_event_type(std::size_t row);
std::string known_event_message(std::size_t row);  // UTF-8 with non-ASCII characters

RunHeader known_header();
std::vector<TableSpec> known_tables();

// Writes the known log to `path` and closes it (complete, "program finished").
void write_known_log(const std::filesystem::path& path, const WriterOptions& options = {});
// Pushes the known rows of every table into `writer` (all accepted, else ADD_FAILURE).
void push_known_rows(RunLogWriter& writer);

// Options for fast tests: no fsync.
WriterOptions fast_options();

// Opens a file read-write with the raw HDF5 API (printing silenced) for crafting edits.
class RawFile {
 public:
  explicit RawFile(const std::filesystem::path& path);
  ~RawFile();
  RawFile(const RawFile&) = delete;
  RawFile& operator=(const RawFile&) = delete;
  hid_t id() const { return file_; }
  void delete_attribute(const std::string& object, const std::string& name);
  void set_string_attribute(const std::string& object, const std::string& name,
                            const std::string& value);
  void set_integer_attribute(const std::string& object, const std::string& name, long value);
  void write_value(const std::string& dataset, std::size_t row, double value);
  void unlink(const std::string& path);

 private:
  hid_t file_ = -1;
  H5E_auto2_t old_function_ = nullptr;
  void* old_data_ = nullptr;
};

// Runs /usr/bin/python3 with a script of tests/runlog and arguments; returns the exit status.
int run_python(const std::string& script, const std::vector<std::string>& arguments,
               std::string& output);

}  // namespace drivecal::runlog::testing
