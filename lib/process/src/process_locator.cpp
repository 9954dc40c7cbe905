#include "drivecal/process/process_locator.hpp"

#include <algorithm>
#include <cmath>

namespace drivecal::process {

ProcessLocator::ProcessLocator(const ProcessData& data) : data_(&data) {
  by_number_.reserve(data.blocks.size());
  for (std::size_t k = 0; k < data.blocks.size(); ++k) {
    by_number_.push_back({data.blocks[k].block_number, k});
  }
  std::sort(by_number_.begin(), by_number_.end(), [](const NumberEntry& a, const NumberEntry& b) {
    return a.block_number != b.block_number ? a.block_number < b.block_number
                                            : a.block_index < b.block_index;
  });
}

void ProcessLocator::reset() noexcept {
  has_cursor_ = false;
  cursor_block_ = 0;
  cursor_state_ = 0;
  cursor_s_m_ = 0.0;
}

std::size_t ProcessLocator::resolve_block(std::int64_t block_number, double s_in_block_m,
                                          bool& known) const noexcept {
  const auto& blocks = data_->blocks;
  const auto fits = [&](std::size_t k) {
    return s_in_block_m >= -kPathTolerance_m &&
           s_in_block_m <= blocks[k].length_m + kPathTolerance_m;
  };
  known = true;
  // The cursor's block, unless the path length fell back (then a later block with the same
  // number is running).
  const bool in_cursor_block = has_cursor_ && blocks[cursor_block_].block_number == block_number;
  const bool moved_on = in_cursor_block && s_in_block_m < cursor_s_m_ - kMaxBacktrack_m;
  if (in_cursor_block && !moved_on && fits(cursor_block_)) return cursor_block_;
  // Monotone progress: one of the next few blocks.
  if (has_cursor_) {
    const std::size_t end = std::min(blocks.size(), cursor_block_ + kMaxForwardScan);
    for (std::size_t k = cursor_block_ + 1; k < end; ++k) {
      if (blocks[k].block_number == block_number && fits(k)) return k;
    }
  }
  // Binary search: the occurrences of the number, sorted by block index.
  const auto first =
      std::lower_bound(by_number_.begin(), by_number_.end(), block_number,
                       [](const NumberEntry& e, std::int64_t n) { return e.block_number < n; });
  if (first == by_number_.end() || first->block_number != block_number) {
    known = false;
    return 0;
  }
  const auto last =
      std::upper_bound(first, by_number_.end(), block_number,
                       [](std::int64_t n, const NumberEntry& e) { return n < e.block_number; });
  // Preference: the next occurrence after the cursor that can hold the path length, the
  // cursor's own block, the first occurrence that can (program restarted); if none can, the
  // first of those candidates (locate() then reports kOutsideBlock).
  auto next = first;
  if (has_cursor_) {
    next = std::upper_bound(
        first, last, cursor_block_,
        [](std::size_t index, const NumberEntry& e) { return index < e.block_index; });
    for (auto it = next; it != last; ++it) {
      if (fits(it->block_index)) return it->block_index;
    }
    if (in_cursor_block && fits(cursor_block_)) return cursor_block_;
  }
  for (auto it = first; it != last; ++it) {
    if (fits(it->block_index)) return it->block_index;
  }
  if (next != last) return next->block_index;
  return in_cursor_block ? cursor_block_ : first->block_index;
}

std::size_t ProcessLocator::nearest_in_block(std::size_t block,
                                             double s_in_block_m) const noexcept {
  const ProcessBlock& b = data_->blocks[block];
  const auto& s = data_->states.s_in_block_m;
  const std::size_t first = b.first_state;
  const std::size_t last = b.first_state + b.state_count - 1;  // state_count > 0 here
  // First state of the block with s >= s_in_block_m: from the cursor by a short forward scan,
  // else by binary search.
  std::size_t above = last + 1;
  bool scanned = false;
  if (has_cursor_ && cursor_state_ >= first && cursor_state_ <= last &&
      s[cursor_state_] <= s_in_block_m) {
    const std::size_t end = std::min(last + 1, cursor_state_ + kMaxForwardScan);
    for (std::size_t i = cursor_state_; i < end; ++i) {
      if (s[i] >= s_in_block_m) {
        above = i;
        scanned = true;
        break;
      }
    }
    if (!scanned && end == last + 1) scanned = true;  // beyond the block's last state
  }
  if (!scanned) {
    above = static_cast<std::size_t>(
        std::lower_bound(s.begin() + static_cast<std::ptrdiff_t>(first),
                         s.begin() + static_cast<std::ptrdiff_t>(last + 1), s_in_block_m) -
        s.begin());
  }
  if (above > last) return last;
  if (above == first) return first;
  // Nearest of the two neighbours; on a tie (a dwell repeats s) the later one.
  return (s_in_block_m - s[above - 1] < s[above] - s_in_block_m) ? above - 1 : above;
}

Location ProcessLocator::locate(std::int64_t block_number, double s_in_block_m) noexcept {
  Location location;
  const auto& states = data_->states;
  if (states.empty()) {
    location.status = LocateStatus::kNoStates;
    return location;
  }
  bool known = false;
  const std::size_t block = resolve_block(block_number, s_in_block_m, known);
  if (!known) {
    location.status = LocateStatus::kUnknownBlock;
    return location;
  }
  location.block_index = block;
  const ProcessBlock& b = data_->blocks[block];
  if (!std::isfinite(s_in_block_m) || s_in_block_m < -kPathTolerance_m ||
      s_in_block_m > b.length_m + kPathTolerance_m) {
    location.status = LocateStatus::kOutsideBlock;
    return location;
  }
  if (b.state_count == 0) {
    // The nearest neighbour by total path length: the last state before the block or the
    // first one after it (first_state); on a tie the one after.
    const double s_total = b.s_total_start_m + s_in_block_m;
    const std::size_t after = std::min(b.first_state, states.size() - 1);
    std::size_t index = after;
    if (b.first_state > 0) {
      const std::size_t before = b.first_state - 1;
      if (b.first_state >= states.size() ||
          s_total - states.s_total_m[before] < states.s_total_m[after] - s_total) {
        index = before;
      }
    }
    location.status = LocateStatus::kBlockWithoutStates;
    location.state_index = index;
  } else {
    location.status = LocateStatus::kFound;
    location.state_index = nearest_in_block(block, s_in_block_m);
  }
  has_cursor_ = true;
  cursor_block_ = block;
  cursor_state_ = location.state_index;
  cursor_s_m_ = s_in_block_m;
  return location;
}

std::size_t ProcessLocator::index_at_time(double t_nominal_s) const noexcept {
  const auto& t = data_->states.t_nominal_s;
  if (t.empty()) return 0;
  if (!(t_nominal_s > t.front())) return 0;  // also NaN
  if (t_nominal_s >= t.back()) return t.size() - 1;
  const auto above = std::lower_bound(t.begin(), t.end(), t_nominal_s);
  const std::size_t i = static_cast<std::size_t>(above - t.begin());
  return (t_nominal_s - t[i - 1] < t[i] - t_nominal_s) ? i - 1 : i;
}

IndexRange ProcessLocator::lookahead(std::size_t index, double horizon_s) const noexcept {
  const auto& t = data_->states.t_nominal_s;
  const std::size_t n = t.size();
  if (index >= n) return {n, n};
  if (!(horizon_s > 0.0)) return {index, index + 1};  // also NaN: the state itself
  const double t_end = t[index] + horizon_s;
  // States lie on the grid t_k = k·T (validated), so the end is known up to rounding.
  const double period = data_->header.state_period_s;
  const double steps = std::floor(horizon_s / period);
  std::size_t end =
      steps >= static_cast<double>(n - index) ? n : index + static_cast<std::size_t>(steps) + 1;
  end = std::min(end, n);
  while (end < n && t[end] <= t_end) ++end;
  while (end > index + 1 && t[end - 1] > t_end) --end;
  return {index, end};
}

}  // namespace drivecal::process
