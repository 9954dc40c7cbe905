#include "drivecal/monitor/process_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "drivecal/core/error.hpp"

namespace drivecal::monitor {
namespace {

using process::MotionKind;

// Blocks tried after the cursor's block before the binary search (monotone progress).
constexpr std::size_t kForwardBlocks = 16;
// Arc scan (P2): states tried past the best one before the scan stops (noise, helices).
constexpr std::size_t kArcScanSlack = 8;
// Projection on a segment: rounding beyond its ends that still counts as on it.
constexpr double kSegmentSlack = 1e-6;
// Arc scan: at most this many states per sample (bounded cost after a jump).
constexpr std::size_t kArcScanLimit = 4096;

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace

void ProcessTrackerOptions::validate(const std::string& where) const {
  if (!(sample_rate_hz > 0.0 && sample_rate_hz <= 1e6)) {
    throw InputError("must be in (0, 1e6] Hz", where + ".sample_rate_hz");
  }
  if (!(max_delay_s > 0.0 && max_delay_s <= 1.0)) {
    throw InputError("must be in (0, 1] s", where + ".max_delay_s");
  }
  if (!(estimate_delay_s >= 0.0 && estimate_delay_s <= max_delay_s)) {
    throw InputError("must be in [0, max_delay_s]", where + ".estimate_delay_s",
                     "the estimate's delay (compensated_delay_s) is a few ms");
  }
  if (!(max_path_deviation_m > 0.0 && std::isfinite(max_path_deviation_m))) {
    throw InputError("must be > 0", where + ".max_path_deviation_m");
  }
}

ProcessTracker::ProcessTracker(const process::ProcessData& data,
                               const ProcessTrackerOptions& options)
    : data_(&data), options_(options), locator_(data) {
  options_.validate();
  by_number_.reserve(data.blocks.size());
  for (std::size_t k = 0; k < data.blocks.size(); ++k) {
    by_number_.emplace_back(data.blocks[k].block_number, k);
  }
  std::sort(by_number_.begin(), by_number_.end());
  delay_samples_ =
      static_cast<std::size_t>(std::lround(options_.estimate_delay_s * options_.sample_rate_hz));
  const auto capacity =
      static_cast<std::size_t>(std::ceil(options_.max_delay_s * options_.sample_rate_hz) + 2.0);
  ring_.assign(next_power_of_two(std::max(capacity, delay_samples_ + 2)), Entry{});
  ring_mask_ = ring_.size() - 1;
}

void ProcessTracker::reset() noexcept {
  locator_.reset();
  has_cursor_ = false;
  cursor_block_ = 0;
  cursor_state_ = 0;
  tracked_ = 0;
  last_ = TrackedState{};
}

std::size_t ProcessTracker::candidate_block(std::int64_t block_number, bool& known) const noexcept {
  const auto& blocks = data_->blocks;
  known = true;
  if (has_cursor_) {
    if (blocks[cursor_block_].block_number == block_number) return cursor_block_;
    const std::size_t end = std::min(blocks.size(), cursor_block_ + kForwardBlocks);
    for (std::size_t k = cursor_block_ + 1; k < end; ++k) {
      if (blocks[k].block_number == block_number) return k;
    }
  }
  const auto first = std::lower_bound(by_number_.begin(), by_number_.end(),
                                      std::pair<std::int64_t, std::size_t>{block_number, 0});
  if (first == by_number_.end() || first->first != block_number) {
    known = false;
    return 0;
  }
  if (has_cursor_) {
    // The next occurrence after the cursor, else the first (program restarted).
    const auto next = std::upper_bound(
        first, by_number_.end(), std::pair<std::int64_t, std::size_t>{block_number, cursor_block_});
    if (next != by_number_.end() && next->first == block_number) return next->second;
  }
  return first->second;
}

double ProcessTracker::path_length_in_block(std::size_t block_index,
                                            const Eigen::Vector3d& position_m,
                                            std::size_t hint_state) const noexcept {
  const process::ProcessBlock& b = data_->blocks[block_index];
  if (!(b.length_m > 0.0)) return 0.0;
  const Eigen::Vector3d chord = b.end_m - b.start_m;
  const double chord_m = chord.norm();
  const bool straight = b.motion == MotionKind::kLinear || b.motion == MotionKind::kRapid;
  if (straight || b.state_count < 2) {
    // (P1); for an arc without states the chord's share of the length (an approximation).
    if (!(chord_m > 0.0)) return 0.0;
    const double along = std::clamp((position_m - b.start_m).dot(chord) / chord_m, 0.0, chord_m);
    return straight ? along : along / chord_m * b.length_m;
  }
  // (P2): nearest state by position, scanning forward from the hint.
  const auto& pos = data_->states.position_m;
  const auto& s = data_->states.s_in_block_m;
  const std::size_t first = b.first_state;
  const std::size_t last = b.first_state + b.state_count;  // one past
  std::size_t i = std::clamp(hint_state, first, last - 1);
  std::size_t best = i;
  double best_d = (pos[i] - position_m).squaredNorm();
  std::size_t since_best = 0;
  for (std::size_t k = i + 1, steps = 0; k < last && steps < kArcScanLimit; ++k, ++steps) {
    const double d = (pos[k] - position_m).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
      since_best = 0;
    } else if (++since_best > kArcScanSlack) {
      break;
    }
  }
  // Refine on the segment to the neighbour on the side the position lies.
  const auto project = [&](std::size_t a, std::size_t c, double& out) {
    const Eigen::Vector3d seg = pos[c] - pos[a];
    const double len2 = seg.squaredNorm();
    if (!(len2 > 0.0)) return false;
    const double u = (position_m - pos[a]).dot(seg) / len2;
    if (u < -kSegmentSlack || u > 1.0 + kSegmentSlack) return false;
    out = s[a] + std::clamp(u, 0.0, 1.0) * (s[c] - s[a]);
    return true;
  };
  double refined = s[best];
  if (best + 1 < last && project(best, best + 1, refined)) return refined;
  if (best > first && project(best - 1, best, refined)) return refined;
  // Beyond the last state (states stop up to one period before the block's end) or before the
  // first: the segment to the block's end point / from its start point.
  const auto project_to = [&](const Eigen::Vector3d& a, double s_a, const Eigen::Vector3d& c,
                              double s_c, double& out) {
    const Eigen::Vector3d seg = c - a;
    const double len2 = seg.squaredNorm();
    if (!(len2 > 0.0)) return false;
    const double u = (position_m - a).dot(seg) / len2;
    if (u < -kSegmentSlack || u > 1.0 + kSegmentSlack) return false;
    out = s_a + std::clamp(u, 0.0, 1.0) * (s_c - s_a);
    return true;
  };
  if (best + 1 == last && project_to(pos[best], s[best], b.end_m, b.length_m, refined)) {
    return refined;
  }
  if (best == first && project_to(b.start_m, 0.0, pos[best], s[best], refined)) return refined;
  return s[best];
}

const TrackedState& ProcessTracker::track(std::int64_t block_number,
                                          const Eigen::Vector3d& position_m) noexcept {
  TrackedState out;
  const auto& states = data_->states;
  if (states.empty()) {
    out.status = TrackStatus::kNoStates;
  } else {
    bool known = false;
    const std::size_t block = candidate_block(block_number, known);
    if (!known) {
      out.status = TrackStatus::kUnknownBlock;
    } else {
      const std::size_t hint = (has_cursor_ && cursor_block_ == block)
                                   ? cursor_state_
                                   : data_->blocks[block].first_state;
      out.s_in_block_m = path_length_in_block(block, position_m, hint);
      const process::Location loc = locator_.locate(block_number, out.s_in_block_m);
      out.block_index = loc.block_index;
      switch (loc.status) {
        case process::LocateStatus::kFound:
          out.status = TrackStatus::kTracking;
          break;
        case process::LocateStatus::kBlockWithoutStates:
          out.status = TrackStatus::kBlockWithoutStates;
          break;
        case process::LocateStatus::kUnknownBlock:
          out.status = TrackStatus::kUnknownBlock;
          break;
        case process::LocateStatus::kOutsideBlock:
          out.status = TrackStatus::kOutsideBlock;
          break;
        case process::LocateStatus::kNoStates:
          out.status = TrackStatus::kNoStates;
          break;
      }
      if (loc.found()) {
        out.found = true;
        out.state_index = loc.state_index;
        out.path_deviation_m = (states.position_m[loc.state_index] - position_m).norm();
        out.off_path = out.path_deviation_m > options_.max_path_deviation_m;
        has_cursor_ = true;
        cursor_block_ = loc.block_index;
        cursor_state_ = loc.state_index;
      }
    }
  }
  ring_[tracked_ & ring_mask_] = Entry{out.found, out.state_index};
  if (tracked_ >= delay_samples_) {
    const Entry& e = ring_[(tracked_ - delay_samples_) & ring_mask_];
    out.aligned_found = e.found;
    out.aligned_index = e.index;
  }
  ++tracked_;
  last_ = out;
  return last_;
}

process::IndexRange ProcessTracker::lookahead(std::size_t index, double horizon_s,
                                              double override_fraction) const noexcept {
  const double o = std::isfinite(override_fraction) ? std::max(override_fraction, 0.0) : 1.0;
  return locator_.lookahead(index, horizon_s * o);
}

}  // namespace drivecal::monitor
