#include "drivecal/hdf5/support.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <system_error>
#include <type_traits>

#include "drivecal/core/error.hpp"

namespace drivecal::hdf5 {
namespace {

// Longest fixed-length string attribute the reader accepts (a unit or a stop reason).
constexpr std::size_t kMaxStringAttributeBytes = 1 << 20;

herr_t collect_innermost(unsigned /*n*/, const H5E_error2_t* error, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (error != nullptr && error->desc != nullptr && error->desc[0] != '\0') {
    *out = error->desc;
  }
  return 0;
}

// HDF5's file drivers describe a failed read or write over several lines with buffer
// addresses; keep "file write failed: File too large (errno 27)".
std::string condense(std::string text) {
  const auto message = text.find("error message = '");
  const auto colon = text.find(':');
  if (message != std::string::npos && colon != std::string::npos && colon < message) {
    const auto start = message + std::strlen("error message = '");
    const auto end = text.find('\'', start);
    std::string errno_part;
    if (const auto e = text.find("errno = "); e != std::string::npos) {
      errno_part = " (errno " + text.substr(e + 8, text.find(',', e) - e - 8) + ")";
    }
    return text.substr(0, colon) + ": " + text.substr(start, end - start) + errno_part;
  }
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

[[noreturn]] void attribute_error(std::string_view name, const std::string& where,
                                  const std::string& what) {
  throw InputError("attribute " + std::string(name) + ": " + what, where);
}

}  // namespace

OpenedAttribute open_single(hid_t obj, std::string_view name, const std::string& where) {
  const std::string n(name);
  const htri_t exists = H5Aexists(obj, n.c_str());
  if (exists < 0) attribute_error(name, where, "cannot be looked up (" + last_hdf5_error() + ")");
  if (exists == 0) throw InputError(n + " attribute missing", where);
  OpenedAttribute a;
  a.attribute = attribute_handle(H5Aopen(obj, n.c_str(), H5P_DEFAULT));
  if (!a.attribute) attribute_error(name, where, "cannot be opened (" + last_hdf5_error() + ")");
  a.type = type_handle(H5Aget_type(a.attribute.get()));
  a.space = space_handle(H5Aget_space(a.attribute.get()));
  if (!a.type || !a.space) {
    attribute_error(name, where, "type or shape unreadable (" + last_hdf5_error() + ")");
  }
  const H5S_class_t space_class = H5Sget_simple_extent_type(a.space.get());
  if (space_class == H5S_NULL) attribute_error(name, where, "holds no value");
  a.points = H5Sget_simple_extent_npoints(a.space.get());
  if (space_class == H5S_NO_CLASS || a.points < 0) {
    attribute_error(name, where, "shape unreadable (" + last_hdf5_error() + ")");
  }
  if (a.points != 1) {
    attribute_error(name, where, "expected a single value, found " + std::to_string(a.points));
  }
  return a;
}

std::string read_string_value(const OpenedAttribute& a, std::string_view name,
                              const std::string& where, const GlobalHeapGuard& heap) {
  const htri_t variable = H5Tis_variable_str(a.type.get());
  if (variable < 0) attribute_error(name, where, "string type unreadable");
  if (variable > 0) {
    try {
      heap.require_intact(where);
    } catch (const InputError& e) {
      attribute_error(name, where, e.what_part());
    }
    Handle memory = type_handle(H5Tcopy(H5T_C_S1));
    if (!memory || H5Tset_size(memory.get(), H5T_VARIABLE) < 0 ||
        H5Tset_cset(memory.get(), H5Tget_cset(a.type.get())) < 0) {
      attribute_error(name, where, "string type unusable (" + last_hdf5_error() + ")");
    }
    char* text = nullptr;
    if (H5Aread(a.attribute.get(), memory.get(), &text) < 0) {
      attribute_error(name, where, "cannot be read (" + last_hdf5_error() + ")");
    }
    std::string value = text != nullptr ? std::string(text) : std::string();
    if (text != nullptr) H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(a.type.get());
  if (size == 0 || size > kMaxStringAttributeBytes) {
    attribute_error(name, where, "string size " + std::to_string(size) + " unsupported");
  }
  Handle memory = type_handle(H5Tcopy(a.type.get()));
  if (!memory) attribute_error(name, where, "string type unusable (" + last_hdf5_error() + ")");
  std::vector<char> buffer(size + 1, '\0');
  if (H5Aread(a.attribute.get(), memory.get(), buffer.data()) < 0) {
    attribute_error(name, where, "cannot be read (" + last_hdf5_error() + ")");
  }
  std::string value(buffer.data(), ::strnlen(buffer.data(), size));
  if (H5Tget_strpad(a.type.get()) == H5T_STR_SPACEPAD) {
    while (!value.empty() && value.back() == ' ') value.pop_back();
  }
  return value;
}

namespace {

herr_t collect_link(hid_t /*group*/, const char* name, const H5L_info_t* info, void* data) {
  auto* state = static_cast<std::pair<std::vector<LinkEntry>*, std::size_t>*>(data);
  if (state->first->size() >= state->second) return 1;  // stop: over the limit
  state->first->push_back(
      {name != nullptr ? name : "", info != nullptr ? info->type : H5L_TYPE_ERROR});
  return 0;
}

herr_t collect_attribute(hid_t /*obj*/, const char* name, const H5A_info_t* /*info*/, void* data) {
  auto* state = static_cast<std::pair<std::vector<std::string>*, std::size_t>*>(data);
  if (state->first->size() >= state->second) return 1;
  state->first->emplace_back(name != nullptr ? name : "");
  return 0;
}

Handle create_scalar_attribute(hid_t obj, std::string_view name, hid_t file_type,
                               const std::string& where) {
  const std::string n(name);
  const htri_t exists = H5Aexists(obj, n.c_str());
  if (exists < 0 || (exists > 0 && H5Adelete(obj, n.c_str()) < 0)) {
    throw IoError("cannot replace attribute " + n + " (" + last_hdf5_error() + ")", where);
  }
  Handle space = space_handle(H5Screate(H5S_SCALAR));
  Handle attribute = attribute_handle(
      H5Acreate2(obj, n.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attribute) {
    throw IoError("cannot create attribute " + n + " (" + last_hdf5_error() + ")", where);
  }
  return attribute;
}

}  // namespace

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = -1;
  }
  return *this;
}

bool Handle::close() noexcept {
  bool ok = true;
  if (id_ >= 0 && closer_ != nullptr) ok = closer_(id_) >= 0;
  id_ = -1;
  return ok;
}

ErrorSilencer::ErrorSilencer() noexcept {
  saved_ = H5Eget_auto2(H5E_DEFAULT, &old_function_, &old_data_) >= 0;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

ErrorSilencer::~ErrorSilencer() {
  if (saved_) H5Eset_auto2(H5E_DEFAULT, old_function_, old_data_);
}

std::string last_hdf5_error() {
  std::string innermost;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_innermost, &innermost);
  return innermost.empty() ? std::string("no reason given by HDF5") : condense(innermost);
}

Handle swmr_capable_fapl() {
  Handle fapl = plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0) {
    throw IoError("cannot set up HDF5 file access (" + last_hdf5_error() + ")", "HDF5");
  }
  return fapl;
}

std::string describe_type(hid_t type) {
  const std::size_t size = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
    case H5T_FLOAT:
      return "float" + std::to_string(8 * size);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length sequence";
    case H5T_REFERENCE:
      return "reference";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_BITFIELD:
      return "bitfield";
    case H5T_TIME:
      return "time";
    default:
      return "unknown type";
  }
}

bool has_attribute(hid_t obj, std::string_view name, const std::string& where) {
  const std::string n(name);
  const htri_t exists = H5Aexists(obj, n.c_str());
  if (exists < 0) attribute_error(name, where, "cannot be looked up (" + last_hdf5_error() + ")");
  return exists > 0;
}

std::string read_string_attribute(hid_t obj, std::string_view name, const std::string& where,
                                  const GlobalHeapGuard& heap) {
  const OpenedAttribute a = open_single(obj, name, where);
  if (H5Tget_class(a.type.get()) != H5T_STRING) {
    attribute_error(name, where, "expected a string, found " + describe_type(a.type.get()));
  }
  return read_string_value(a, name, where, heap);
}

double read_number_attribute(hid_t obj, std::string_view name, const std::string& where) {
  const OpenedAttribute a = open_single(obj, name, where);
  const H5T_class_t type_class = H5Tget_class(a.type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) {
    attribute_error(name, where, "expected a float64, found " + describe_type(a.type.get()));
  }
  double value = 0.0;
  if (H5Aread(a.attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0) {
    attribute_error(name, where, "cannot be read (" + last_hdf5_error() + ")");
  }
  return value;
}

std::int64_t read_integer_attribute(hid_t obj, std::string_view name, const std::string& where) {
  const OpenedAttribute a = open_single(obj, name, where);
  if (H5Tget_class(a.type.get()) != H5T_INTEGER) {
    attribute_error(name, where, "expected an integer, found " + describe_type(a.type.get()));
  }
  std::int64_t value = 0;
  if (H5Aread(a.attribute.get(), H5T_NATIVE_INT64, &value) < 0) {
    attribute_error(name, where, "cannot be read (" + last_hdf5_error() + ")");
  }
  return value;
}

std::vector<std::string> attribute_names(hid_t obj, const std::string& where, std::size_t limit) {
  std::vector<std::string> names;
  std::pair<std::vector<std::string>*, std::size_t> state{&names, limit};
  hsize_t index = 0;
  const herr_t status =
      H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &index, collect_attribute, &state);
  if (status < 0) {
    throw InputError("attributes cannot be listed (" + last_hdf5_error() + ")", where);
  }
  if (status > 0) throw InputError("more than " + std::to_string(limit) + " attributes", where);
  return names;
}

void write_string_attribute(hid_t obj, std::string_view name, std::string_view value,
                            const std::string& where) {
  const std::string text(value);
  Handle type = type_handle(H5Tcopy(H5T_C_S1));
  if (!type || H5Tset_size(type.get(), text.size() + 1) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    throw IoError("cannot make a string type (" + last_hdf5_error() + ")", where);
  }
  Handle attribute = create_scalar_attribute(obj, name, type.get(), where);
  if (H5Awrite(attribute.get(), type.get(), text.c_str()) < 0) {
    throw IoError("cannot write attribute " + std::string(name) + " (" + last_hdf5_error() + ")",
                  where);
  }
}

void write_double_attribute(hid_t obj, std::string_view name, double value,
                            const std::string& where) {
  Handle attribute = create_scalar_attribute(obj, name, H5T_IEEE_F64LE, where);
  if (H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0) {
    throw IoError("cannot write attribute " + std::string(name) + " (" + last_hdf5_error() + ")",
                  where);
  }
}

void write_integer_attribute(hid_t obj, std::string_view name, std::int64_t value,
                             const std::string& where) {
  Handle attribute = create_scalar_attribute(obj, name, H5T_STD_I64LE, where);
  if (H5Awrite(attribute.get(), H5T_NATIVE_INT64, &value) < 0) {
    throw IoError("cannot write attribute " + std::string(name) + " (" + last_hdf5_error() + ")",
                  where);
  }
}

std::vector<LinkEntry> list_links(hid_t group, const std::string& where, std::size_t limit) {
  // Creation order if the group tracks (and indexes) it, so runs list in recording order.
  H5_index_t index_type = H5_INDEX_NAME;
  {
    Handle gcpl = plist_handle(H5Gget_create_plist(group));
    unsigned flags = 0;
    if (gcpl && H5Pget_link_creation_order(gcpl.get(), &flags) >= 0 &&
        (flags & H5P_CRT_ORDER_INDEXED) != 0) {
      index_type = H5_INDEX_CRT_ORDER;
    }
  }
  std::vector<LinkEntry> links;
  std::pair<std::vector<LinkEntry>*, std::size_t> state{&links, limit};
  hsize_t index = 0;
  herr_t status = H5Literate(group, index_type, H5_ITER_INC, &index, collect_link, &state);
  if (status < 0 && index_type == H5_INDEX_CRT_ORDER) {
    links.clear();
    index = 0;
    status = H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, collect_link, &state);
  }
  if (status < 0) throw InputError("members cannot be listed (" + last_hdf5_error() + ")", where);
  if (status > 0) throw InputError("more than " + std::to_string(limit) + " members", where);
  return links;
}

H5O_type_t object_type(hid_t group, const std::string& name) {
  H5O_info_t info;
  if (H5Oget_info_by_name2(group, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    return H5O_TYPE_UNKNOWN;
  }
  return info.type;
}

bool has_link(hid_t group, const std::string& name) {
  return H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0;
}

void require_hdf5_file(const std::filesystem::path& path, const std::string& hint) {
  const std::string source = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw IoError("does not exist", source);
  if (std::filesystem::is_directory(status)) throw IoError("is a directory", source);
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw IoError(std::string("cannot be read: ") + std::strerror(errno), source);
  probe.close();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError("is not an HDF5 file", source, hint);
}

}  // namespace drivecal::hdf5
