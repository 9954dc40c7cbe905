#pragma once
// A whole process file in memory (docs/process-format.md): header, blocks table and states.
// The reader returns one, validated; write_process() writes one.

#include <string>
#include <vector>

#include "drivecal/process/process_block.hpp"
#include "drivecal/process/process_header.hpp"
#include "drivecal/process/process_state.hpp"

namespace drivecal::process {

struct ProcessData {
  ProcessHeader header;
  std::vector<ProcessBlock> blocks;  // row k has block_index k
  StateTable states;

  // Everything the reader checks on the values (docs/process-format.md, "Validity"): header
  // fields, blocks in order, states with strictly increasing time, non-decreasing s_total,
  // block_index non-decreasing and inside the blocks table, block numbers agreeing, every
  // block's first_state / state_count equal to the states' block_index runs, all values finite.
  // InputError naming `where`, the table, the column and the row.
  void validate(const std::string& where) const;
};

}  // namespace drivecal::process
