// libFuzzer target for the run log reader (docs/run-log-format.md, "Fuzzing"): every input is
// opened as an in-memory HDF5 file image and validated exactly as read_run_log() validates a
// file. The reader must answer with a RunLog or a drivecal::Error, never crash, hang or leave an
// HDF5 identifier open; a RunLog it returns must be consistent (every column of a table holds
// `rows` values) and its block summaries readable.
//
// As for the other HDF5 readers, only images with a checksummed superblock (version 2 or 3, as
// drivecal writes) are fed by default (docs/capture-format.md, "Fuzzing and libhdf5");
// DRIVECAL_FUZZ_ALL_FORMATS=1 feeds every input.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/run_log_reader.hpp"

extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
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
  drivecal::runlog::ReadOptions options;  // keep within libFuzzer's RSS limit
  options.max_rows = 1000000;
  options.max_value_bytes = std::size_t{256} << 20;
  options.max_image_bytes = std::size_t{64} << 20;
  try {
    const auto log = drivecal::runlog::read_run_log_image(std::as_bytes(std::span(data, size)),
                                                          "fuzz-input.h5", options);
    for (const auto& t : log.tables) {
      for (const auto& c : t.columns) {
        if (c.values.size() != t.rows) std::abort();
      }
      for (const auto& c : t.text_columns) {
        if (c.values.size() != t.rows) std::abort();
      }
    }
    try {
      const auto blocks = drivecal::runlog::block_summaries(log);
      const std::string csv = drivecal::runlog::block_summary_csv(blocks);
      volatile std::size_t keep = csv.size();
      (void)keep;
    } catch (const drivecal::InputError&) {
      // A bad code in /blocks: rejected cleanly.
    }
  } catch (const drivecal::Error&) {
    // Rejected cleanly.
  }
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) std::abort();
  H5garbage_collect();
  return 0;
}
