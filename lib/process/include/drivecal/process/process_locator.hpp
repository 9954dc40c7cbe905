#pragma once
// Maps the live machine onto the virtual process (issue 5, §3): the control reports the NC
// block number and the path length travelled in the block; the locator gives the state whose
// path length in that block is nearest. By block and path length, not by time, so override
// changes do not break the mapping. Real-time: locate() and lookahead() are noexcept and never
// allocate; locate() is O(1) amortised for monotone progress (a cursor, a short forward scan)
// with a binary-search fallback (O(log n)) for jumps.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "drivecal/process/process_data.hpp"

namespace drivecal::process {

enum class LocateStatus : std::uint8_t {
  kFound,               // state_index: the state of the block with the nearest s_in_block_m
  kBlockWithoutStates,  // the block has no states (shorter than one period, or no motion):
                        // state_index is the nearest neighbouring state by s_total_m
  kUnknownBlock,        // the block number is not in the program
  kOutsideBlock,        // the path length is outside [0, length_m] of the block (beyond
                        // kPathTolerance_m) or not finite
  kNoStates,            // the process holds no states at all
};

struct Location {
  LocateStatus status = LocateStatus::kNoStates;
  std::size_t state_index = 0;  // valid when found()
  std::size_t block_index = 0;  // valid unless kUnknownBlock / kNoStates
  bool found() const noexcept {
    return status == LocateStatus::kFound || status == LocateStatus::kBlockWithoutStates;
  }
};

// Half-open range of state indices [begin, end).
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t size() const noexcept { return end - begin; }
  bool empty() const noexcept { return end <= begin; }
};

class ProcessLocator {
 public:
  // Live path lengths may exceed the block's length (or fall below 0) by this much and still
  // belong to the block (interpolator rounding, position quantisation).
  static constexpr double kPathTolerance_m = 1e-5;
  // Forward steps tried from the cursor before falling back to binary search.
  static constexpr std::size_t kMaxForwardScan = 16;
  // A live path length this far below the last one located in the same block means the
  // program moved on to a later block with the same number (path length in a block never
  // decreases beyond measurement noise).
  static constexpr double kMaxBacktrack_m = 1e-4;

  // Keeps a reference to `data` (must outlive the locator). Builds the block-number index
  // (allocates here, once).
  explicit ProcessLocator(const ProcessData& data);

  // The state for live (block_number, s_in_block_m). A block number that occurs several times
  // in the program resolves to the cursor's block if it is that block and the path length
  // did not fall back by more than kMaxBacktrack_m, else to the next occurrence after the
  // cursor whose length holds s_in_block_m, else to the cursor's block, else (program
  // restarted) to the first occurrence that holds it; if none holds it, kOutsideBlock. A found
  // location moves the cursor. noexcept, no allocation. During a dwell s does not advance: the
  // dwell's first state is returned.
  Location locate(std::int64_t block_number, double s_in_block_m) noexcept;

  // The state at nominal time t_nominal_s (nearest; clamped to the states). For tests and
  // replay at 100 % override.
  std::size_t index_at_time(double t_nominal_s) const noexcept;

  // States from `index` up to nominal time t_nominal_s[index] + horizon_s inclusive:
  // [index, end). Empty if index >= size(). O(1) for uniformly spaced states.
  IndexRange lookahead(std::size_t index, double horizon_s) const noexcept;

  // Forgets the cursor (the next locate() searches from the program start).
  void reset() noexcept;

  const ProcessData& data() const noexcept { return *data_; }

 private:
  struct NumberEntry {
    std::int64_t block_number;
    std::size_t block_index;
  };
  std::size_t resolve_block(std::int64_t block_number, double s_in_block_m,
                            bool& known) const noexcept;
  std::size_t nearest_in_block(std::size_t block, double s_in_block_m) const noexcept;

  const ProcessData* data_;
  std::vector<NumberEntry> by_number_;  // sorted by (block_number, block_index)
  bool has_cursor_ = false;
  std::size_t cursor_block_ = 0;
  std::size_t cursor_state_ = 0;
  double cursor_s_m_ = 0.0;  // live path length of the last located input
};

}  // namespace drivecal::process
