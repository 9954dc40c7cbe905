#pragma once
// The virtual machining model (docs/virtual-machining.md): an NC program is run through the
// control's interpolator at 100 % override; at every state period the cutter–workpiece
// engagement is queried on the z-map at the new tool position, the step is swept out of the
// z-map, and the mechanistic milling model gives forces, torque, power and process gains per
// spindle revolution. The result is a process file (lib/process, docs/process-format.md) with
// forces ON THE WORKPIECE (−force on the tool).
//
//   const auto program = nc::parse_program(text, "pocket.nc");
//   const auto result = machining::simulate(program, text, tools, 2, material, stock);
//   process::write_process("pocket.h5", result.data);

#include <string>
#include <string_view>

#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"
#include "drivecal/machining/machining_options.hpp"
#include "drivecal/nc/program.hpp"
#include "drivecal/process/process_data.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::machining {

// What a process engineer reads first (printed by `drivecal virtual`).
struct SimulationSummary {
  std::size_t blocks = 0;          // blocks of the program
  std::size_t motion_blocks = 0;   // of which move (G0/G1/G2/G3 with length > 0)
  std::size_t cutting_blocks = 0;  // of which remove material
  std::size_t states = 0;
  double machining_time_s = 0.0;  // nominal, 100 % override, program start to end
  double cutting_time_s = 0.0;    // time with the cutter engaged
  double path_length_m = 0.0;
  double max_resultant_N = 0.0;       // largest per-revolution peak of |F_xy|
  double max_mean_resultant_N = 0.0;  // largest per-revolution mean of |F_xy|
  double max_abs_fz_N = 0.0;          // largest per-revolution peak |F_z|
  double max_torque_Nm = 0.0;         // largest per-revolution peak spindle torque
  double max_power_W = 0.0;           // largest per-revolution mean spindle power
  double max_mrr_m3_per_s = 0.0;      // largest removal rate, 0.1 s moving average
  double removed_volume_m3 = 0.0;     // z-map volume removed (stock − remaining)
  std::string brief_report() const;   // a few lines, mm / cm³ / N / N·m / kW / s
};

struct SimulationResult {
  process::ProcessData data;  // header, blocks and states, validated
  SimulationSummary summary;
  workpiece::HeightField final_workpiece;  // the z-map after the program
};

// Runs `program` (parsed from `program_text`, which is stored in the file) with tool `tool_id`
// of `tools` on `stock` of `material`.
// InputError (what / where / hint) for:
//  - an invalid option (validate()), tool or stock;
//  - a tool not in the table (listing the ids), a program tool call (T word) other than
//    `tool_id` (where = FILE:LINE:COLUMN of the T word);
//  - the spindle stopped (or turning counter-clockwise, M4, which the model does not cover)
//    while the tool removes material, a rapid (G0) that removes material, the tool cutting
//    below the stock bottom (where = FILE:LINE of the block, message naming the block number);
//  - a program whose moves never meet the stock;
//  - more than options.max_states states.
// Malformed programs are rejected by nc::parse_program (FILE:LINE:COLUMN) before this.
SimulationResult simulate(const nc::Program& program, std::string_view program_text,
                          const cutting::ToolTable& tools, int tool_id,
                          const cutting::Material& material, const workpiece::Stock& stock,
                          const MachiningOptions& options = {});

// The tool the program calls: the first T word, or 0 if it has none.
int program_tool(const nc::Program& program);

}  // namespace drivecal::machining
