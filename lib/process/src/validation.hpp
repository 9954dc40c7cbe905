#pragma once
// Internal: the value checks of a process file (docs/process-format.md, "Validity"), shared by
// ProcessData::validate(), the writer (per appended state and at finish()) and the reader.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "drivecal/process/process_block.hpp"
#include "drivecal/process/process_state.hpp"

namespace drivecal::process::detail {

// States lie on the nominal time grid t_k = k · state_period_s within this fraction of a period.
inline constexpr double kTimeGridTolerance = 1e-3;
// Path lengths (s_in_block_m against the block's length, s_total_m against
// s_total_start_m + s_in_block_m, block starts against the previous block's end) agree within
// this many metres plus kRelativePathTolerance of the value.
inline constexpr double kPathTolerance_m = 1e-6;
inline constexpr double kRelativePathTolerance = 1e-9;
// |path_direction| is 0 or 1 within this.
inline constexpr double kDirectionTolerance = 1e-6;

// Row `row` of the states (its own values and against `previous`, the row before, if any).
// `source` is the file name; errors name source: /states/<column> and the row.
void check_state(const ProcessState& state, const ProcessState* previous, std::size_t row,
                 int flutes, double state_period_s, const std::string& source);

// Rows of the blocks table on their own (index, codes, ranges, order, chained path lengths).
void check_blocks(std::span<const ProcessBlock> blocks, const std::string& source);

// The states' block columns against the blocks table: block_index inside it, block numbers
// agreeing, s_in_block_m within the block's length, s_total_m consistent. Returns the
// (first_state, state_count) of every block computed from the states.
struct StateRange {
  std::size_t first = 0;
  std::size_t count = 0;
};
std::vector<StateRange> check_states_against_blocks(std::span<const ProcessBlock> blocks,
                                                    std::span<const std::size_t> block_index,
                                                    std::span<const std::int64_t> block_number,
                                                    std::span<const double> s_in_block_m,
                                                    std::span<const double> s_total_m,
                                                    const std::string& source);

// check_states_against_blocks() and the blocks' first_state / state_count equal to the result.
void check_block_ranges(std::span<const ProcessBlock> blocks, const std::vector<StateRange>& ranges,
                        const std::string& source);

}  // namespace drivecal::process::detail
