#pragma once
// Where the live machine is on the virtual process (issue 5 §3; docs/monitor.md, "Tracking").
//
// Per scope sample the control reports the NC block number (PLC D1000) and the tool-tip position.
// The tracker turns the position into the path length travelled in the block,
//
//   linear and rapid blocks:  s = clamp( (p − p_start)·u, 0, L ),  u = (p_end − p_start)/|…|   (P1)
//   arcs (and anything else): s of the nearest state of the block by position, scanning
//                             forward from the cursor, refined by projecting p on the segment
//                             to the neighbouring state                                      (P2)
//   no motion (S/M/T, dwell): s = 0
//
// and hands (block number, s) to process::ProcessLocator, so the mapping follows the path, not the
// elapsed time: override changes do not break it. The force estimate lags the drive signals by
// the compensator's equivalent delay τ_c (estimation::AxisForceEstimator::compensated_delay_s);
// the tracker keeps the located state indices of the last samples in a ring and returns, beside
// the state of this sample, the state located round(τ_c·f_s) samples earlier: the virtual
// reference that belongs to this sample's estimate. lookahead() gives the states of the next
// horizon at the override in effect.
//
// Built once (allocates); track(), lookahead() and reset() are noexcept and allocate nothing.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivecal/process/process_data.hpp"
#include "drivecal/process/process_locator.hpp"

namespace drivecal::monitor {

struct ProcessTrackerOptions {
  // Rate of track() calls (the scope rate), Hz; > 0.
  double sample_rate_hz = 10000.0;
  // τ_c, s: how much the estimate lags the drive signals; the aligned reference is the state
  // located this long before. 0 ≤ estimate_delay_s ≤ max_delay_s.
  double estimate_delay_s = 0.0;
  // Capacity of the ring of past indices, s (0 < max_delay_s ≤ 1).
  double max_delay_s = 0.1;
  // A live position farther than this from the located state's position is flagged
  // (TrackedState::off_path): the machine is not where the virtual process says (wrong program,
  // wrong work offset). > 0.
  double max_path_deviation_m = 2e-3;

  // InputError naming `where`.<field>.
  void validate(const std::string& where = "tracker options") const;
};

enum class TrackStatus : std::uint8_t {
  kTracking,            // located in a block with states
  kBlockWithoutStates,  // the block has no states: the nearest neighbouring state is used
  kUnknownBlock,        // the block number is not in the program
  kOutsideBlock,        // the path length does not fit the block
  kNoStates,            // the process has no states
  kNotStarted,          // nothing tracked since construction / reset()
};

struct TrackedState {
  TrackStatus status = TrackStatus::kNotStarted;
  bool found = false;             // state_index valid (kTracking or kBlockWithoutStates)
  std::size_t state_index = 0;    // the state of this sample's position
  std::size_t block_index = 0;    // valid unless kUnknownBlock / kNoStates / kNotStarted
  double s_in_block_m = 0.0;      // the live path length in the block (P1), (P2)
  double path_deviation_m = 0.0;  // |p − position of state_index| (found only)
  bool off_path = false;          // path_deviation_m > max_path_deviation_m
  // The state located delay_samples() samples ago (the reference for this sample's estimate);
  // aligned_found false until that many samples were tracked or when it was not found.
  bool aligned_found = false;
  std::size_t aligned_index = 0;
};

class ProcessTracker {
 public:
  // Keeps a reference to `data` (it must outlive the tracker). InputError from options.validate().
  ProcessTracker(const process::ProcessData& data, const ProcessTrackerOptions& options);

  // One scope sample: NC block number and tool-tip position (machine frame, m).
  const TrackedState& track(std::int64_t block_number, const Eigen::Vector3d& position_m) noexcept;

  // States from `index` over the next `horizon_s` of real time at feed override
  // `override_fraction` (the nominal horizon is horizon_s · override; at least the state itself).
  process::IndexRange lookahead(std::size_t index, double horizon_s,
                                double override_fraction) const noexcept;

  // Forgets the cursor and the ring (after a gap in the samples).
  void reset() noexcept;

  const TrackedState& last() const noexcept { return last_; }
  std::size_t delay_samples() const noexcept { return delay_samples_; }
  const process::ProcessData& data() const noexcept { return *data_; }

  // (P1)/(P2) for a given block (exposed for tests): the path length of `position_m` in block
  // `block_index`, starting an arc's scan at state `hint_state` (clamped into the block).
  double path_length_in_block(std::size_t block_index, const Eigen::Vector3d& position_m,
                              std::size_t hint_state) const noexcept;

 private:
  struct Entry {
    bool found = false;
    std::size_t index = 0;
  };
  std::size_t candidate_block(std::int64_t block_number, bool& known) const noexcept;

  const process::ProcessData* data_;
  ProcessTrackerOptions options_;
  process::ProcessLocator locator_;
  std::vector<std::pair<std::int64_t, std::size_t>> by_number_;  // sorted (number, block)
  std::vector<Entry> ring_;                                      // size a power of two
  std::size_t ring_mask_ = 0;
  std::size_t delay_samples_ = 0;
  std::uint64_t tracked_ = 0;  // samples since reset
  bool has_cursor_ = false;
  std::size_t cursor_block_ = 0;
  std::size_t cursor_state_ = 0;
  TrackedState last_;
};

}  // namespace drivecal::monitor
