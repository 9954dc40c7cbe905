#include "table_io.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "drivecal/core/error.hpp"

namespace drivecal::process::detail {
namespace {

std::string shape_text(int rank, const hsize_t* dims) {
  if (rank == 0) return "a scalar";
  std::string text = "(";
  for (int i = 0; i < rank; ++i) {
    text += (i > 0 ? ", " : "") + std::to_string(dims[i]);
  }
  return text + ")";
}

std::string expected_shape(std::size_t rows, std::size_t width) {
  return width == 0 ? "(" + std::to_string(rows) + ")"
                    : "(" + std::to_string(rows) + ", " + std::to_string(width) + ")";
}

void check_shape(const ColumnInfo& column, std::size_t rows, std::size_t width,
                 const std::string& where) {
  const int rank = width == 0 ? 1 : 2;
  const bool ok =
      column.rank == rank && column.dims[0] == rows && (width == 0 || column.dims[1] == width);
  if (!ok) {
    throw InputError("shape " + shape_text(column.rank, column.dims) + ", expected " +
                         expected_shape(rows, width),
                     where,
                     rows == column.dims[0] || column.rank == 0
                         ? "see docs/process-format.md for the layout"
                         : "every column of a table holds one row per entry");
  }
}

template <class T>
std::vector<T> read_all(const ColumnInfo& column, hid_t memory_type, std::size_t rows,
                        std::size_t width, const std::string& where) {
  const std::size_t values = rows * std::max<std::size_t>(width, 1);
  std::vector<T> out(values);
  if (values == 0) return out;
  if (H5Dread(column.dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw InputError("values cannot be read (" + last_hdf5_error() + ")", where);
  }
  return out;
}

}  // namespace

Handle create_group(hid_t parent, const std::string& name, const std::string& where) {
  Handle group =
      group_handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!group) throw IoError("cannot create group " + name + " (" + last_hdf5_error() + ")", where);
  return group;
}

Handle open_group(hid_t parent, const std::string& name, const std::string& where) {
  const htri_t exists = H5Lexists(parent, name.c_str(), H5P_DEFAULT);
  if (exists <= 0) throw InputError("group missing", where);
  H5O_info_t info;
  if (H5Oget_info_by_name2(parent, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    throw InputError("cannot be inspected (" + last_hdf5_error() + ")", where);
  }
  if (info.type != H5O_TYPE_GROUP) throw InputError("expected a group", where);
  Handle group = group_handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT));
  if (!group) throw InputError("cannot open the group (" + last_hdf5_error() + ")", where);
  return group;
}

Handle create_column(hid_t group, const std::string& name, hid_t file_type, std::size_t width,
                     std::size_t chunk_rows, int deflate_level, const std::string& unit,
                     const std::string& description, const std::string& where) {
  const int rank = width == 0 ? 1 : 2;
  const hsize_t dims[2] = {0, width};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, width};
  const hsize_t chunk[2] = {std::max<std::size_t>(chunk_rows, 1), std::max<std::size_t>(width, 1)};
  Handle space = space_handle(H5Screate_simple(rank, dims, max_dims));
  Handle dcpl = plist_handle(H5Pcreate(H5P_DATASET_CREATE));
  // Every row is written, so chunks need no fill values first.
  if (!space || !dcpl || H5Pset_chunk(dcpl.get(), rank, chunk) < 0 ||
      H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER) < 0) {
    throw IoError("cannot set up dataset " + name + " (" + last_hdf5_error() + ")", where);
  }
  if (deflate_level > 0 && (H5Pset_shuffle(dcpl.get()) < 0 ||
                            H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate_level)) < 0)) {
    throw IoError("cannot set up compression of " + name + " (" + last_hdf5_error() + ")", where);
  }
  Handle dataset = dataset_handle(H5Dcreate2(group, name.c_str(), file_type, space.get(),
                                             H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!dataset) {
    throw IoError("cannot create dataset " + name + " (" + last_hdf5_error() + ")", where);
  }
  const std::string dataset_where = where + "/" + name;
  write_string_attribute(dataset.get(), "unit", unit, dataset_where);
  write_string_attribute(dataset.get(), "description", description, dataset_where);
  return dataset;
}

void append_column(hid_t dataset, hid_t memory_type, const void* data, std::size_t rows_before,
                   std::size_t rows, std::size_t width, const std::string& where) {
  if (rows == 0) return;
  const int rank = width == 0 ? 1 : 2;
  const hsize_t new_dims[2] = {rows_before + rows, width};
  const hsize_t start[2] = {rows_before, 0};
  const hsize_t count[2] = {rows, width};
  if (H5Dset_extent(dataset, new_dims) < 0) {
    throw IoError("cannot extend the dataset (" + last_hdf5_error() + ")", where);
  }
  Handle file_space = space_handle(H5Dget_space(dataset));
  Handle memory_space = space_handle(H5Screate_simple(rank, count, nullptr));
  if (!file_space || !memory_space ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
      H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data) < 0) {
    throw IoError("cannot write rows (" + last_hdf5_error() + ")", where);
  }
}

ColumnInfo open_column(hid_t group, const std::string& name, const std::string& unit,
                       const std::string& where, const GlobalHeapGuard& heap) {
  const htri_t exists = H5Lexists(group, name.c_str(), H5P_DEFAULT);
  if (exists <= 0) throw InputError("dataset missing", where);
  H5O_info_t info;
  if (H5Oget_info_by_name2(group, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    throw InputError("cannot be inspected (" + last_hdf5_error() + ")", where);
  }
  if (info.type != H5O_TYPE_DATASET) throw InputError("expected a dataset", where);
  ColumnInfo column;
  column.dataset = dataset_handle(H5Dopen2(group, name.c_str(), H5P_DEFAULT));
  if (!column.dataset) {
    throw InputError("cannot open the dataset (" + last_hdf5_error() + ")", where);
  }
  Handle type = type_handle(H5Dget_type(column.dataset.get()));
  Handle space = space_handle(H5Dget_space(column.dataset.get()));
  if (!type || !space) {
    throw InputError("type or shape unreadable (" + last_hdf5_error() + ")", where);
  }
  column.type_class = H5Tget_class(type.get());
  column.type_name = describe_type(type.get());
  if (column.type_class == H5T_FLOAT && H5Tget_size(type.get()) != 8) {
    column.type_class = H5T_NO_CLASS;  // only float64 is a float column
  }
  const H5S_class_t space_class = H5Sget_simple_extent_type(space.get());
  if (space_class == H5S_NULL) throw InputError("holds no dataspace (null)", where);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw InputError("shape unreadable (" + last_hdf5_error() + ")", where);
  if (rank > 2) {
    throw InputError("has " + std::to_string(rank) + " dimensions, expected 1 or 2", where);
  }
  column.rank = rank;
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), column.dims, nullptr) != rank) {
    throw InputError("shape unreadable (" + last_hdf5_error() + ")", where);
  }
  const std::string found = read_string_attribute(column.dataset.get(), "unit", where, heap);
  if (found != unit) {
    throw InputError("unit is '" + found + "', the format fixes '" + unit + "'", where);
  }
  return column;
}

std::vector<double> read_float_column(const ColumnInfo& column, std::size_t rows, std::size_t width,
                                      const std::string& where) {
  if (column.type_class != H5T_FLOAT) {
    throw InputError("expected float64 values, found " + column.type_name, where);
  }
  check_shape(column, rows, width, where);
  return read_all<double>(column, H5T_NATIVE_DOUBLE, rows, width, where);
}

std::vector<std::int64_t> read_integer_column(const ColumnInfo& column, std::size_t rows,
                                              std::size_t width, const std::string& where) {
  if (column.type_class != H5T_INTEGER) {
    throw InputError("expected integer values, found " + column.type_name, where);
  }
  check_shape(column, rows, width, where);
  return read_all<std::int64_t>(column, H5T_NATIVE_INT64, rows, width, where);
}

void write_string_dataset(hid_t group, const std::string& name, const std::string& text,
                          const std::string& where) {
  Handle type = type_handle(H5Tcopy(H5T_C_S1));
  if (!type || H5Tset_size(type.get(), text.size() + 1) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    throw IoError("cannot make a string type (" + last_hdf5_error() + ")", where);
  }
  Handle space = space_handle(H5Screate(H5S_SCALAR));
  Handle dataset = dataset_handle(H5Dcreate2(group, name.c_str(), type.get(), space.get(),
                                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!dataset ||
      H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.c_str()) < 0) {
    throw IoError("cannot write dataset " + name + " (" + last_hdf5_error() + ")", where);
  }
}

std::string read_string_dataset(hid_t group, const std::string& name, std::size_t max_bytes,
                                const std::string& where, const GlobalHeapGuard& heap) {
  const htri_t exists = H5Lexists(group, name.c_str(), H5P_DEFAULT);
  if (exists <= 0) throw InputError("dataset missing", where);
  H5O_info_t info;
  if (H5Oget_info_by_name2(group, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0 ||
      info.type != H5O_TYPE_DATASET) {
    throw InputError("expected a dataset", where);
  }
  Handle dataset = dataset_handle(H5Dopen2(group, name.c_str(), H5P_DEFAULT));
  if (!dataset) throw InputError("cannot open the dataset (" + last_hdf5_error() + ")", where);
  Handle type = type_handle(H5Dget_type(dataset.get()));
  Handle space = space_handle(H5Dget_space(dataset.get()));
  if (!type || !space) {
    throw InputError("type or shape unreadable (" + last_hdf5_error() + ")", where);
  }
  if (H5Tget_class(type.get()) != H5T_STRING) {
    throw InputError("expected a string, found " + describe_type(type.get()), where);
  }
  if (H5Sget_simple_extent_type(space.get()) == H5S_NULL ||
      H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw InputError("expected a single string", where);
  }
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) throw InputError("string type unreadable", where);
  if (variable > 0) {
    heap.require_intact(where);
    Handle memory = type_handle(H5Tcopy(H5T_C_S1));
    if (!memory || H5Tset_size(memory.get(), H5T_VARIABLE) < 0 ||
        H5Tset_cset(memory.get(), H5Tget_cset(type.get())) < 0) {
      throw InputError("string type unusable (" + last_hdf5_error() + ")", where);
    }
    char* text = nullptr;
    if (H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) < 0) {
      throw InputError("cannot be read (" + last_hdf5_error() + ")", where);
    }
    std::string value = text != nullptr ? std::string(text) : std::string();
    if (text != nullptr) H5free_memory(text);
    if (value.size() > max_bytes) {
      throw InputError("holds " + std::to_string(value.size()) + " bytes, more than " +
                           std::to_string(max_bytes),
                       where);
    }
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0 || size > max_bytes + 1) {
    throw InputError("string size " + std::to_string(size) + " bytes unsupported (at most " +
                         std::to_string(max_bytes) + ")",
                     where);
  }
  Handle memory = type_handle(H5Tcopy(type.get()));
  if (!memory) throw InputError("string type unusable (" + last_hdf5_error() + ")", where);
  std::vector<char> buffer(size + 1, '\0');
  if (H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0) {
    throw InputError("cannot be read (" + last_hdf5_error() + ")", where);
  }
  std::string value(buffer.data(), ::strnlen(buffer.data(), size));
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
    while (!value.empty() && value.back() == ' ') value.pop_back();
  }
  return value;
}

void write_vector3_attribute(hid_t obj, const std::string& name, const Eigen::Vector3d& value,
                             const std::string& where) {
  const hsize_t three = 3;
  Handle space = space_handle(H5Screate_simple(1, &three, nullptr));
  Handle attribute = attribute_handle(
      H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attribute || H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, value.data()) < 0) {
    throw IoError("cannot write attribute " + name + " (" + last_hdf5_error() + ")", where);
  }
}

Eigen::Vector3d read_vector3_attribute(hid_t obj, const std::string& name,
                                       const std::string& where) {
  const htri_t exists = H5Aexists(obj, name.c_str());
  if (exists < 0) {
    throw InputError("attribute " + name + ": cannot be looked up (" + last_hdf5_error() + ")",
                     where);
  }
  if (exists == 0) throw InputError(name + " attribute missing", where);
  Handle attribute = attribute_handle(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  Handle type = type_handle(attribute ? H5Aget_type(attribute.get()) : -1);
  Handle space = space_handle(attribute ? H5Aget_space(attribute.get()) : -1);
  if (!attribute || !type || !space) {
    throw InputError("attribute " + name + ": cannot be opened (" + last_hdf5_error() + ")", where);
  }
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) {
    throw InputError(
        "attribute " + name + ": expected float64 values, found " + describe_type(type.get()),
        where);
  }
  if (H5Sget_simple_extent_type(space.get()) != H5S_SIMPLE ||
      H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Sget_simple_extent_npoints(space.get()) != 3) {
    throw InputError("attribute " + name + ": expected three values (x, y, z)", where);
  }
  Eigen::Vector3d value;
  if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, value.data()) < 0) {
    throw InputError("attribute " + name + ": cannot be read (" + last_hdf5_error() + ")", where);
  }
  return value;
}

}  // namespace drivecal::process::detail
