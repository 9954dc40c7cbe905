// libFuzzer target for the process-file reader (docs/process-format.md, "Fuzzing"): every input
// is opened as an in-memory HDF5 file image and validated exactly as read_process() validates a
// file. The reader must answer with a ProcessData or a drivecal::Error, never crash, hang or
// leave an HDF5 identifier open; a ProcessData it returns must pass validate() again and be
// usable by the locator.
//
// By default only images with a checksummed superblock (version 2 or 3, as drivecal writes) are
// fed to the reader: in unchecksummed version 0/1 files libhdf5 1.10.8's own decoders crash on
// damaged input before drivecal sees anything (docs/capture-format.md, "Fuzzing and libhdf5").
// DRIVECAL_FUZZ_ALL_FORMATS=1 feeds every input.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "drivecal/core/error.hpp"
#include "drivecal/process/process_locator.hpp"
#include "drivecal/process/process_reader.hpp"

extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }

// libhdf5 1.10.8 leaks partly decoded object headers when decoding fails; drivecal's own HDF5
// identifiers are checked below by counting open identifiers instead.
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

namespace {

bool checksummed_superblock(const std::uint8_t* data, std::size_t size) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  return size > 8 && std::memcmp(data, kSignature, 8) == 0 && (data[8] == 2 || data[8] == 3);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool all_formats = std::getenv("DRIVECAL_FUZZ_ALL_FORMATS") != nullptr;
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
  if (!all_formats && !checksummed_superblock(data, size)) return 0;
  drivecal::process::ReadOptions options;  // keep within libFuzzer's RSS limit
  options.max_states = 200000;
  options.max_blocks = 200000;
  options.max_program_bytes = std::size_t{1} << 20;
  try {
    const auto process = drivecal::process::read_process_image(std::as_bytes(std::span(data, size)),
                                                               "fuzz-input.h5", options);
    process.validate("fuzz-input.h5");  // what the reader returns is valid
    drivecal::process::ProcessLocator locator(process);
    std::size_t sum = 0;
    for (const auto& b : process.blocks) {
      const auto l = locator.locate(b.block_number, 0.5 * b.length_m);
      if (l.found()) {
        if (l.state_index >= process.states.size()) std::abort();
        sum += locator.lookahead(l.state_index, 0.1).size();
      }
    }
    volatile std::size_t keep = sum;
    (void)keep;
  } catch (const drivecal::Error&) {
    // Rejected cleanly.
  }
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) std::abort();
  H5garbage_collect();
  return 0;
}
