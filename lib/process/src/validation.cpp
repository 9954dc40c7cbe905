#include "validation.hpp"

#include <algorithm>
#include <cmath>

#include "checks.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/process/format.hpp"
#include "drivecal/process/process_data.hpp"

namespace drivecal::process::detail {
namespace {

std::string row_text(std::size_t row) { return "row " + std::to_string(row) + ": "; }

// Checks of one row; builds no string unless a check fails (the reader runs it per state).
class RowChecker {
 public:
  RowChecker(const std::string& source, const char* table, std::size_t row)
      : source_(source), table_(table), row_(row) {}

  std::string where(const char* column) const { return source_ + ": /" + table_ + "/" + column; }

  [[noreturn]] void fail(const char* column, const std::string& what) const {
    throw InputError(row_text(row_) + what, where(column));
  }

  void finite(const char* column, double value) const {
    if (!std::isfinite(value)) fail(column, "value " + number_text(value) + " is not finite");
  }
  void nonnegative(const char* column, double value) const {
    finite(column, value);
    if (value < 0.0) fail(column, "value " + number_text(value) + " is negative");
  }
  void finite(const char* column, const Eigen::Vector3d& v) const {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(v[i])) {
        fail(column, "component " + std::to_string(i) + " is " + number_text(v[i]) +
                         ", expected a finite value");
      }
    }
  }

 private:
  const std::string& source_;
  const char* table_;
  std::size_t row_;
};

double path_tolerance(double value) {
  return kPathTolerance_m + kRelativePathTolerance * std::abs(value);
}

}  // namespace

void check_state(const ProcessState& s, const ProcessState* previous, std::size_t row, int flutes,
                 double state_period_s, const std::string& source) {
  const RowChecker c(source, "states", row);
  c.finite("t_nominal_s", s.t_nominal_s);
  const double grid_t = static_cast<double>(row) * state_period_s;
  if (std::abs(s.t_nominal_s - grid_t) > kTimeGridTolerance * state_period_s) {
    c.fail("t_nominal_s", "time " + number_text(s.t_nominal_s) + " s is off the state grid (" +
                              number_text(grid_t) + " s = row * state_period_s)");
  }
  if (previous != nullptr && !(s.t_nominal_s > previous->t_nominal_s)) {
    c.fail("t_nominal_s", "time " + number_text(s.t_nominal_s) + " s not after " +
                              number_text(previous->t_nominal_s) + " s of the row before");
  }
  if (previous != nullptr && s.block_index < previous->block_index) {
    c.fail("block_index", "block " + std::to_string(s.block_index) + " after block " +
                              std::to_string(previous->block_index) +
                              " of the row before (states run in program order)");
  }
  c.nonnegative("s_in_block_m", s.s_in_block_m);
  c.nonnegative("s_total_m", s.s_total_m);
  if (previous != nullptr && s.s_total_m < previous->s_total_m) {
    c.fail("s_total_m", "path length " + number_text(s.s_total_m) + " m below " +
                            number_text(previous->s_total_m) + " m of the row before");
  }
  if (previous != nullptr && s.block_index == previous->block_index &&
      s.s_in_block_m < previous->s_in_block_m) {
    c.fail("s_in_block_m", "path length " + number_text(s.s_in_block_m) + " m below " +
                               number_text(previous->s_in_block_m) +
                               " m of the row before in the same block");
  }
  c.finite("position_m", s.position_m);
  c.finite("path_direction", s.path_direction);
  const double direction_norm = s.path_direction.norm();
  if (!(direction_norm <= kDirectionTolerance ||
        std::abs(direction_norm - 1.0) <= kDirectionTolerance)) {
    c.fail("path_direction", "length " + number_text(direction_norm) + ", expected 1 (or 0)");
  }
  c.nonnegative("path_velocity_m_per_s", s.path_velocity_m_per_s);
  c.nonnegative("feed_per_tooth_m", s.feed_per_tooth_m);
  c.nonnegative("spindle_speed_rad_per_s", s.spindle_speed_rad_per_s);
  c.nonnegative("axial_depth_m", s.axial_depth_m);
  c.nonnegative("radial_depth_m", s.radial_depth_m);
  c.finite("entry_angle_rad", s.entry_angle_rad);
  c.finite("exit_angle_rad", s.exit_angle_rad);
  c.nonnegative("max_chip_thickness_m", s.max_chip_thickness_m);
  c.finite("mean_force_N", s.mean_force_N);
  c.finite("peak_force_N", s.peak_force_N);
  c.nonnegative("mean_resultant_N", s.mean_resultant_N);
  c.nonnegative("peak_resultant_N", s.peak_resultant_N);
  c.finite("mean_torque_Nm", s.mean_torque_Nm);
  c.finite("peak_torque_Nm", s.peak_torque_Nm);
  c.finite("mean_power_W", s.mean_power_W);
  for (int j = 0; j < flutes; ++j) {
    if (!std::isfinite(s.tooth_mean_torque_Nm[j])) {
      c.fail("tooth_mean_torque_Nm", "tooth " + std::to_string(j) + ": value " +
                                         number_text(s.tooth_mean_torque_Nm[j]) + " is not finite");
    }
    if (!std::isfinite(s.tooth_mean_resultant_N[j]) || s.tooth_mean_resultant_N[j] < 0.0) {
      c.fail("tooth_mean_resultant_N", "tooth " + std::to_string(j) + ": value " +
                                           number_text(s.tooth_mean_resultant_N[j]) +
                                           ", expected a finite value >= 0");
    }
  }
  c.finite("resultant_gain_N_per_m", s.resultant_gain_N_per_m);
  c.finite("torque_gain_Nm_per_m", s.torque_gain_Nm_per_m);
  c.nonnegative("mrr_m3_per_s", s.mrr_m3_per_s);
}

void check_blocks(std::span<const ProcessBlock> blocks, const std::string& source) {
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const ProcessBlock& b = blocks[k];
    const RowChecker c(source, "blocks", k);
    if (b.block_index != k) {
      c.fail("block_index", "holds " + std::to_string(b.block_index) + ", expected " +
                                std::to_string(k) + " (row k is block k of the program)");
    }
    if (b.source_line < 1) {
      c.fail("source_line", "line " + std::to_string(b.source_line) + ", expected >= 1");
    }
    const int motion = static_cast<int>(b.motion);
    if (motion < 0 || motion >= kMotionKindCount) {
      c.fail("motion", "code " + std::to_string(motion) + " unknown (0..5)");
    }
    c.finite("start_m", b.start_m);
    c.finite("end_m", b.end_m);
    c.nonnegative("length_m", b.length_m);
    c.nonnegative("s_total_start_m", b.s_total_start_m);
    c.nonnegative("feed_m_per_s", b.feed_m_per_s);
    c.nonnegative("spindle_speed_rad_per_s", b.spindle_speed_rad_per_s);
    c.nonnegative("t_start_nominal_s", b.t_start_nominal_s);
    c.nonnegative("duration_nominal_s", b.duration_nominal_s);
    if (k > 0) {
      const ProcessBlock& p = blocks[k - 1];
      const double expected = p.s_total_start_m + p.length_m;
      if (std::abs(b.s_total_start_m - expected) > path_tolerance(expected)) {
        c.fail("s_total_start_m", "path length " + number_text(b.s_total_start_m) +
                                      " m, expected " + number_text(expected) +
                                      " m (start plus length of the block before)");
      }
      if (b.t_start_nominal_s < p.t_start_nominal_s) {
        c.fail("t_start_nominal_s", "time " + number_text(b.t_start_nominal_s) +
                                        " s before the start of the block before (" +
                                        number_text(p.t_start_nominal_s) + " s)");
      }
    }
  }
}

std::vector<StateRange> check_states_against_blocks(std::span<const ProcessBlock> blocks,
                                                    std::span<const std::size_t> block_index,
                                                    std::span<const std::int64_t> block_number,
                                                    std::span<const double> s_in_block_m,
                                                    std::span<const double> s_total_m,
                                                    const std::string& source) {
  std::vector<StateRange> ranges(blocks.size());
  const std::size_t rows = block_index.size();
  std::size_t next_block = 0;  // blocks below it have their range set
  for (std::size_t i = 0; i < rows; ++i) {
    const RowChecker c(source, "states", i);
    const std::size_t k = block_index[i];
    if (k >= blocks.size()) {
      c.fail("block_index", "block " + std::to_string(k) + " outside the blocks table (" +
                                std::to_string(blocks.size()) + " blocks)");
    }
    if (i > 0 && k < block_index[i - 1]) {
      c.fail("block_index", "block " + std::to_string(k) + " after block " +
                                std::to_string(block_index[i - 1]) + " of the row before");
    }
    const ProcessBlock& b = blocks[k];
    if (block_number[i] != b.block_number) {
      c.fail("block_number", "number " + std::to_string(block_number[i]) + ", but block " +
                                 std::to_string(k) + " has number " +
                                 std::to_string(b.block_number));
    }
    if (s_in_block_m[i] > b.length_m + path_tolerance(b.length_m)) {
      c.fail("s_in_block_m", "path length " + number_text(s_in_block_m[i]) +
                                 " m beyond the block's length " + number_text(b.length_m) + " m");
    }
    const double expected_total = b.s_total_start_m + s_in_block_m[i];
    if (std::abs(s_total_m[i] - expected_total) > path_tolerance(expected_total)) {
      c.fail("s_total_m", "path length " + number_text(s_total_m[i]) + " m, expected " +
                              number_text(expected_total) +
                              " m (s_total_start_m of the block plus s_in_block_m)");
    }
    while (next_block <= k) {
      ranges[next_block].first = i;
      ++next_block;
    }
    ++ranges[k].count;
  }
  for (; next_block < blocks.size(); ++next_block) ranges[next_block].first = rows;
  return ranges;
}

void check_block_ranges(std::span<const ProcessBlock> blocks, const std::vector<StateRange>& ranges,
                        const std::string& source) {
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const RowChecker c(source, "blocks", k);
    if (blocks[k].first_state != ranges[k].first) {
      c.fail("first_state", "holds " + std::to_string(blocks[k].first_state) +
                                ", but the block's states begin at row " +
                                std::to_string(ranges[k].first) + " of /states");
    }
    if (blocks[k].state_count != ranges[k].count) {
      c.fail("state_count", "holds " + std::to_string(blocks[k].state_count) + ", but " +
                                std::to_string(ranges[k].count) +
                                " rows of /states belong to the block");
    }
  }
}

}  // namespace drivecal::process::detail

namespace drivecal::process {

void ProcessData::validate(const std::string& where) const {
  header.validate(where);
  states.check_lengths(where + ": /states");
  if (states.flutes != header.tool.flutes) {
    throw InputError("tooth columns are " + std::to_string(states.flutes) + " wide, the tool has " +
                         std::to_string(header.tool.flutes) + " flutes",
                     where + ": /states");
  }
  detail::check_blocks(blocks, where);
  ProcessState previous;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const ProcessState current = states.row(i);
    detail::check_state(current, i > 0 ? &previous : nullptr, i, states.flutes,
                        header.state_period_s, where);
    previous = current;
  }
  const auto ranges =
      detail::check_states_against_blocks(blocks, states.block_index, states.block_number,
                                          states.s_in_block_m, states.s_total_m, where);
  detail::check_block_ranges(blocks, ranges, where);
}

}  // namespace drivecal::process
