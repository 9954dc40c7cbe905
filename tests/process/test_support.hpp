#pragma once
// Shared helpers of the process tests: temporary folders, a synthetic process with known values
// (a small program with a no-motion block, a rapid, cuts, a block shorter than one state
// period, a repeated block number and a dwell), field-by-field comparison, and raw HDF5 edits
// for crafting malformed files.

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/process/process_data.hpp"

namespace drivecal::process::testing {

// A fresh folder under the build tree, removed at destruction.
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

// The NC text of the synthetic program and its SHA-256 (computed independently with
// sha256sum; the h5py oracle checks it again with hashlib).
extern const char* const kProgramText;
extern const char* const kProgramSha256;

ProcessHeader synthetic_header(int flutes = 3);

// The synthetic process: blocks (index: number, motion, length, feed)
//   0: N10 none;  1: N20 rapid 10 mm at 0.5 m/s;  2: N30 linear 50 mm at 10 mm/s (1000 states);
//   3: N40 linear 0.02 mm at 10 mm/s (2 ms: no state); 4: N30 linear 20 mm at 8 mm/s;
//   5: N50 dwell 0.1 s;  6: N60 linear 5 mm at 10 mm/s
// states at t_k = k · 5 ms at constant speed per block, with values that are exact functions of
// the row (state_value()).
ProcessData synthetic_process(int flutes = 3);

// The value of column-independent test quantities: a distinct exact number per (row, slot).
double state_value(std::size_t row, int slot);

// EXPECT_EQ of every field (exact).
void expect_same_header(const ProcessHeader& a, const ProcessHeader& b);
void expect_same_blocks(const std::vector<ProcessBlock>& a, const std::vector<ProcessBlock>& b);
void expect_same_states(const StateTable& a, const StateTable& b);

// Opens a file read-write with the raw HDF5 API (printing silenced) for crafting edits;
// closes on destruction.
class RawFile {
 public:
  explicit RawFile(const std::filesystem::path& path);
  ~RawFile();
  RawFile(const RawFile&) = delete;
  RawFile& operator=(const RawFile&) = delete;
  hid_t id() const { return file_; }

  void remove(const std::string& object);  // unlinks a group or dataset
  void delete_attribute(const std::string& object, const std::string& name);
  void set_string_attribute(const std::string& object, const std::string& name,
                            const std::string& value);
  void set_integer_attribute(const std::string& object, const std::string& name,
                             std::int64_t value);
  void set_double_attribute(const std::string& object, const std::string& name, double value);
  void set_double_array_attribute(const std::string& object, const std::string& name,
                                  const std::vector<double>& values);
  // Replaces `dataset` by a contiguous one of `type` and shape `dims` holding `values`
  // (written as doubles, converted by HDF5) with attribute unit = `unit`.
  void replace_dataset(const std::string& dataset, hid_t type, const std::vector<hsize_t>& dims,
                       const std::vector<double>& values, const std::string& unit);
  // Writes one element (row, column) of an existing dataset (converted from double).
  void write_element(const std::string& dataset, hsize_t row, hsize_t column, double value);
  // All values of a dataset as doubles.
  std::vector<double> read_all(const std::string& dataset);

 private:
  hid_t file_ = -1;
  H5E_auto2_t old_function_ = nullptr;
  void* old_data_ = nullptr;
};

std::vector<std::byte> read_bytes(const std::filesystem::path& path);

// Runs /usr/bin/python3 tests/process/check_process.py EXPECT_JSON; returns its exit status and
// its output.
int run_python_check(const std::filesystem::path& expect_json, std::string& output);

}  // namespace drivecal::process::testing
