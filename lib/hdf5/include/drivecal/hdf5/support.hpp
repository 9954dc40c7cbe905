#pragma once
// RAII over HDF5 identifiers, error-stack handling and typed attribute access, shared by the
// HDF5 file modules (capture, process, the runtime's run log). Every public entry point of those
// modules creates an ErrorSilencer first, so HDF5 never prints its error stack; failures become
// drivecal errors carrying HDF5's reason. Not part of drivecal's public file interfaces: the
// modules' own public headers hold no HDF5 types.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivecal/hdf5/global_heap_check.hpp"

namespace drivecal::hdf5 {

// Owns one HDF5 identifier and closes it with the matching H5*close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);

  Handle() noexcept = default;
  Handle(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept;
  ~Handle() { reset(); }

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  explicit operator bool() const noexcept { return valid(); }
  // Closes the identifier now; returns false if HDF5 reported a failure.
  bool close() noexcept;
  void reset() noexcept { (void)close(); }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

inline Handle file_handle(hid_t id) { return {id, H5Fclose}; }
inline Handle group_handle(hid_t id) { return {id, H5Gclose}; }
inline Handle dataset_handle(hid_t id) { return {id, H5Dclose}; }
inline Handle attribute_handle(hid_t id) { return {id, H5Aclose}; }
inline Handle type_handle(hid_t id) { return {id, H5Tclose}; }
inline Handle space_handle(hid_t id) { return {id, H5Sclose}; }
inline Handle plist_handle(hid_t id) { return {id, H5Pclose}; }

// Switches HDF5's automatic error printing off for the calling thread for its lifetime,
// restoring the previous handler afterwards.
class ErrorSilencer {
 public:
  ErrorSilencer() noexcept;
  ~ErrorSilencer();
  ErrorSilencer(const ErrorSilencer&) = delete;
  ErrorSilencer& operator=(const ErrorSilencer&) = delete;

 private:
  H5E_auto2_t old_function_ = nullptr;
  void* old_data_ = nullptr;
  bool saved_ = false;
};

// The most specific description on the calling thread's HDF5 error stack (the innermost
// entry), or "no reason given by HDF5". Call right after the failing HDF5 call.
std::string last_hdf5_error();

// A file access property list with libver bounds v110..latest (needed for SWMR).
Handle swmr_capable_fapl();

// Human-readable description of an HDF5 type ("float32", "int64", "string", "compound", ...).
std::string describe_type(hid_t type);

// Whether `obj` has an attribute `name`. Throws InputError naming `where` if HDF5 fails.
bool has_attribute(hid_t obj, std::string_view name, const std::string& where);

// Readers of single-valued attributes (scalar or one-element). They throw InputError
// "<where>: attribute <name>: ..." for a missing attribute, a wrong type or several values.
// A variable-length string is read only after `heap` found the file's global heap intact.
std::string read_string_attribute(hid_t obj, std::string_view name, const std::string& where,
                                  const GlobalHeapGuard& heap);
double read_number_attribute(hid_t obj, std::string_view name, const std::string& where);
std::int64_t read_integer_attribute(hid_t obj, std::string_view name, const std::string& where);

// Names of the attributes of `obj` (at most `limit`; throws InputError beyond).
std::vector<std::string> attribute_names(hid_t obj, const std::string& where,
                                         std::size_t limit = 4096);

// Writers of scalar attributes; replace an existing attribute of the same name. Throw IoError
// naming `where` on failure. Strings are written fixed-length (UTF-8, NUL-terminated), so they
// sit in the checksummed object header and never in the unchecked global heap.
void write_string_attribute(hid_t obj, std::string_view name, std::string_view value,
                            const std::string& where);
void write_double_attribute(hid_t obj, std::string_view name, double value,
                            const std::string& where);
void write_integer_attribute(hid_t obj, std::string_view name, std::int64_t value,
                             const std::string& where);

// One link of a group, as found by iteration.
struct LinkEntry {
  std::string name;
  H5L_type_t type = H5L_TYPE_HARD;
};

// The links of `group`, in creation order where the group tracks it, else by name (at most
// `limit`; throws InputError beyond or on failure).
std::vector<LinkEntry> list_links(hid_t group, const std::string& where,
                                  std::size_t limit = 100000);

// The type of the object at link `name` of `group` (H5O_TYPE_UNKNOWN on failure).
H5O_type_t object_type(hid_t group, const std::string& name);

// Whether `group` has a link `name` (false on failure).
bool has_link(hid_t group, const std::string& name);

// A single-valued attribute, opened.
struct OpenedAttribute {
  Handle attribute;
  Handle type;
  Handle space;
  hssize_t points = 0;
};

// Opens a single-valued attribute; throws InputError if missing or not one value.
OpenedAttribute open_single(hid_t obj, std::string_view name, const std::string& where);
// Its value as a string (fixed or variable length; variable-length strings only after `heap`
// found the file's global heap intact).
std::string read_string_value(const OpenedAttribute& a, std::string_view name,
                              const std::string& where, const GlobalHeapGuard& heap);

// Checks that `path` is an existing, readable HDF5 file before libhdf5 opens it: IoError
// ("does not exist", "is a directory", "cannot be read: ...") or InputError ("is not an HDF5
// file", with `hint` saying what the file should be), each naming the path.
void require_hdf5_file(const std::filesystem::path& path, const std::string& hint);

}  // namespace drivecal::hdf5
