#include "drivecal/hdf5/global_heap_check.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <functional>
#include <vector>

#include "drivecal/core/error.hpp"

namespace drivecal::hdf5 {
namespace {

// Layout of a global heap collection (HDF5 file format specification, "Global Heap"):
//   "GCOL", version 1, 3 reserved bytes, collection size (size of lengths L bytes), then
//   objects: index (2), reference count (2), reserved (4), object size (L), data padded to 8.
// Object index 0 is the free space; its size counts the whole remaining space, header included.
constexpr std::array<char, 4> kSignature{'G', 'C', 'O', 'L'};
constexpr std::uint8_t kVersion = 1;
constexpr std::size_t kScanBlockBytes = std::size_t{1} << 20;

// Reads `n` bytes at `offset`; false if they are not all there.
using ReadAt = std::function<bool(std::uint64_t offset, void* out, std::size_t n)>;

std::uint64_t decode_length(const unsigned char* p, std::size_t bytes) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    if (i >= 8) {
      if (p[i] != 0) return UINT64_MAX;  // beyond 64 bits: certainly out of range
      continue;
    }
    value |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  }
  return value;
}

// Size of lengths from the superblock (at 0, 512, 1024, ...), 8 if it cannot be found.
std::size_t size_of_lengths(const ReadAt& read_at, std::uint64_t file_size) {
  static constexpr unsigned char kHdf5Signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  for (std::uint64_t at = 0; at + 16 <= file_size; at = at == 0 ? 512 : at * 2) {
    unsigned char head[16];
    if (!read_at(at, head, sizeof head)) break;
    if (std::memcmp(head, kHdf5Signature, 8) != 0) continue;
    const unsigned version = head[8];
    const std::size_t lengths = version >= 2 ? head[10] : head[14];
    if (lengths == 2 || lengths == 4 || lengths == 8 || lengths == 16 || lengths == 32) {
      return lengths;
    }
    return 8;
  }
  return 8;
}

// Checks the collection at `at`; nothing if it is intact or not a version 1 collection.
std::optional<std::string> check_collection(const ReadAt& read_at, std::uint64_t file_size,
                                            std::uint64_t at, std::size_t lengths) {
  const std::size_t header_bytes = 8 + lengths;         // H5HG_SIZEOF_HDR
  const std::size_t object_header_bytes = 8 + lengths;  // H5HG_SIZEOF_OBJHDR
  std::array<unsigned char, 8 + 32> header{};
  if (!read_at(at, header.data(), header_bytes)) {
    return "global heap collection at byte " + std::to_string(at) + " is cut off";
  }
  if (header[4] != kVersion) return std::nullopt;  // libhdf5 rejects other versions cleanly
  const std::uint64_t size = decode_length(header.data() + 8, lengths);
  const std::string name = "global heap collection at byte " + std::to_string(at);
  if (size < header_bytes || size > file_size - at) {
    return name + " claims " + std::to_string(size) + " bytes";
  }
  const std::uint64_t end = at + size;
  std::uint64_t p = at + header_bytes;
  std::array<unsigned char, 8 + 32> object{};
  while (p < end) {
    if (end - p < object_header_bytes) break;  // a tail too small for an object: free space
    if (!read_at(p, object.data(), object_header_bytes)) return name + " is cut off";
    const unsigned index = object[0] | (object[1] << 8);
    const std::uint64_t object_size = decode_length(object.data() + 8, lengths);
    const std::uint64_t room = end - p;
    std::uint64_t need = 0;
    if (index > 0) {
      if (object_size > room - object_header_bytes) {
        return name + ": object " + std::to_string(index) + " claims " +
               std::to_string(object_size) + " bytes, beyond the collection";
      }
      need = object_header_bytes + (object_size + 7) / 8 * 8;
    } else {
      need = object_size;  // free space: its size includes its header
      if (need < object_header_bytes) {
        return name + ": free space of " + std::to_string(need) + " bytes";
      }
    }
    if (need > room) {
      return name + ": object " + std::to_string(index) + " runs past the collection's end";
    }
    p += need;
  }
  return std::nullopt;
}

std::optional<std::string> scan(const ReadAt& read_at, std::uint64_t file_size) {
  const std::size_t lengths = size_of_lengths(read_at, file_size);
  std::vector<char> block(kScanBlockBytes + kSignature.size());
  for (std::uint64_t start = 0; start < file_size; start += kScanBlockBytes) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), file_size - start));
    if (!read_at(start, block.data(), n)) return "the file could not be read for checking";
    const char* const first = block.data();
    const char* const last = block.data() + n;
    for (const char* hit = std::search(first, last, kSignature.begin(), kSignature.end());
         hit != last; hit = std::search(hit + 1, last, kSignature.begin(), kSignature.end())) {
      const auto offset = static_cast<std::size_t>(hit - first);
      if (offset >= kScanBlockBytes) break;  // found again, whole, in the next block
      if (auto problem = check_collection(read_at, file_size, start + offset, lengths)) {
        return problem;
      }
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> find_damaged_global_heap(std::span<const std::byte> bytes) {
  const ReadAt read_at = [bytes](std::uint64_t offset, void* out, std::size_t n) {
    if (offset > bytes.size() || n > bytes.size() - offset) return false;
    std::memcpy(out, bytes.data() + offset, n);
    return true;
  };
  return scan(read_at, bytes.size());
}

GlobalHeapGuard GlobalHeapGuard::for_image(std::span<const std::byte> image) {
  GlobalHeapGuard guard;
  guard.image_ = image;
  guard.from_image_ = true;
  return guard;
}

GlobalHeapGuard GlobalHeapGuard::for_file(const std::filesystem::path& path) {
  GlobalHeapGuard guard;
  guard.path_ = path;
  return guard;
}

void GlobalHeapGuard::require_intact(const std::string& where) const {
  if (!scanned_) {
    scanned_ = true;
    if (from_image_) {
      problem_ = find_damaged_global_heap(image_);
    } else {
      std::ifstream in(path_, std::ios::binary);
      std::error_code ec;
      const auto size = std::filesystem::file_size(path_, ec);
      if (!in || ec) {
        problem_ = "the file could not be read for checking";
      } else {
        const ReadAt read_at = [&in, size](std::uint64_t offset, void* out, std::size_t n) {
          if (offset > size || n > size - offset) return false;
          in.clear();
          in.seekg(static_cast<std::streamoff>(offset));
          return static_cast<bool>(
              in.read(static_cast<char*>(out), static_cast<std::streamsize>(n)));
        };
        problem_ = scan(read_at, size);
      }
    }
  }
  if (problem_) {
    throw InputError("variable-length strings cannot be read safely: " + *problem_, where,
                     "the file is damaged");
  }
}

}  // namespace drivecal::hdf5
