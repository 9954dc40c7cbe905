#pragma once
// Internal: HDF5 datasets of the process file's tables (column datasets of n rows, 1-D or
// (n, width), chunked and compressed), string datasets and 3-vector attributes.

#include <hdf5.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hdf5_support.hpp"

namespace drivecal::process::detail {

// Storage of a column dataset: HDF5 file and memory types of one value, values per element of
// the in-memory vector (3 for Eigen::Vector3d).
template <class E>
struct Element;
template <>
struct Element<double> {
  static hid_t file_type() { return H5T_IEEE_F64LE; }
  static hid_t memory_type() { return H5T_NATIVE_DOUBLE; }
  static constexpr std::size_t kValues = 1;
  static constexpr bool kFloat = true;
};
template <>
struct Element<Eigen::Vector3d> {
  static hid_t file_type() { return H5T_IEEE_F64LE; }
  static hid_t memory_type() { return H5T_NATIVE_DOUBLE; }
  static constexpr std::size_t kValues = 3;
  static constexpr bool kFloat = true;
};
template <>
struct Element<std::int64_t> {
  static hid_t file_type() { return H5T_STD_I64LE; }
  static hid_t memory_type() { return H5T_NATIVE_INT64; }
  static constexpr std::size_t kValues = 1;
  static constexpr bool kFloat = false;
};
template <>
struct Element<std::size_t> {
  static_assert(sizeof(std::size_t) == 8, "size_t is written as a 64-bit integer");
  static hid_t file_type() { return H5T_STD_I64LE; }
  static hid_t memory_type() { return H5T_NATIVE_UINT64; }
  static constexpr std::size_t kValues = 1;
  static constexpr bool kFloat = false;
};
template <>
struct Element<std::uint8_t> {
  static hid_t file_type() { return H5T_STD_U8LE; }
  static hid_t memory_type() { return H5T_NATIVE_UINT8; }
  static constexpr std::size_t kValues = 1;
  static constexpr bool kFloat = false;
};
template <>
struct Element<std::int8_t> {
  static hid_t file_type() { return H5T_STD_I8LE; }
  static hid_t memory_type() { return H5T_NATIVE_INT8; }
  static constexpr std::size_t kValues = 1;
  static constexpr bool kFloat = false;
};

// Creates an empty extendible column dataset: one-dimensional if width == 0, else (0, width);
// chunked by chunk_rows rows, shuffled and deflated at `deflate_level` (0: no filters), with
// string attributes unit and description. IoError naming `where`.
Handle create_column(hid_t group, const std::string& name, hid_t file_type, std::size_t width,
                     std::size_t chunk_rows, int deflate_level, const std::string& unit,
                     const std::string& description, const std::string& where);

// Extends `dataset` from rows_before to rows_before + rows rows and writes `data` (row-major,
// rows · max(width, 1) values of memory_type) there. IoError naming `where`.
void append_column(hid_t dataset, hid_t memory_type, const void* data, std::size_t rows_before,
                   std::size_t rows, std::size_t width, const std::string& where);

// An opened column dataset of the reader with its shape.
struct ColumnInfo {
  Handle dataset;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::string type_name;  // "float64", "int32", ...
  int rank = 0;
  hsize_t dims[2] = {0, 0};
};

// Opens dataset `name` of `group` (InputError "dataset missing", "is a group", ...) and checks
// its string attribute unit == `unit`.
ColumnInfo open_column(hid_t group, const std::string& name, const std::string& unit,
                       const std::string& where, const GlobalHeapGuard& heap);

// Reads all of a column of `rows` rows, of `width` values per row (0: one-dimensional), as
// float64 (float_values) or integers (as int64). Checks type class and shape first; InputError
// naming `where`.
std::vector<double> read_float_column(const ColumnInfo& column, std::size_t rows, std::size_t width,
                                      const std::string& where);
std::vector<std::int64_t> read_integer_column(const ColumnInfo& column, std::size_t rows,
                                              std::size_t width, const std::string& where);

// Text of a scalar string dataset (fixed- or variable-length), at most max_bytes.
void write_string_dataset(hid_t group, const std::string& name, const std::string& text,
                          const std::string& where);
std::string read_string_dataset(hid_t group, const std::string& name, std::size_t max_bytes,
                                const std::string& where, const GlobalHeapGuard& heap);

// A float64 attribute of three values (x, y, z).
void write_vector3_attribute(hid_t obj, const std::string& name, const Eigen::Vector3d& value,
                             const std::string& where);
Eigen::Vector3d read_vector3_attribute(hid_t obj, const std::string& name,
                                       const std::string& where);

// Opens the group `name` of `parent`: InputError "group missing" / "expected a group".
Handle open_group(hid_t parent, const std::string& name, const std::string& where);
Handle create_group(hid_t parent, const std::string& name, const std::string& where);

}  // namespace drivecal::process::detail
