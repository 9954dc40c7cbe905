#pragma once
// A guard against a hazard of libhdf5 1.10 found by fuzzing
// (docs/capture-format.md, "Fuzzing and libhdf5"). Variable-length strings live in "global heap
// collections", which carry no checksum; libhdf5 1.10.8 trusts the object sizes inside a
// collection, so a damaged one makes it loop forever (a free-space object of size 0) or copy far
// out of bounds (a huge object size) as soon as any variable-length string is read. drivecal itself
// writes only fixed-length strings (inside checksummed object headers); for files of other tools
// the reader checks every collection's layout, exactly as libhdf5's decoder walks it, before it
// lets libhdf5 read a variable-length string.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

namespace drivecal::hdf5 {

class GlobalHeapGuard {
 public:
  // Checks the bytes of an in-memory file image (which must outlive the guard).
  static GlobalHeapGuard for_image(std::span<const std::byte> image);
  // Checks the file at `path`.
  static GlobalHeapGuard for_file(const std::filesystem::path& path);

  // Throws InputError naming `where` if the file holds a damaged global heap collection (or
  // could not be scanned). Scans on the first call only.
  void require_intact(const std::string& where) const;

 private:
  std::span<const std::byte> image_;
  std::filesystem::path path_;
  bool from_image_ = false;
  mutable bool scanned_ = false;
  mutable std::optional<std::string> problem_;
};

// The first problem found in the global heap collections of `bytes` (a whole HDF5 file), or
// nothing. Exposed for tests.
std::optional<std::string> find_damaged_global_heap(std::span<const std::byte> bytes);

}  // namespace drivecal::hdf5
