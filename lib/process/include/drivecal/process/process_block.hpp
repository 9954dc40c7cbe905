#pragma once
// One row of the blocks table (docs/process-format.md, "/blocks"): an NC block of the program
// as simulated at 100 % override, and the range of states sampled while it ran.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace drivecal::process {

// The motion of a block; the stored codes (int8 in the file) are the enumerator values and
// mirror nc::Motion.
enum class MotionKind : std::int8_t {
  kNone = 0,    // no motion (S, M, T words only)
  kRapid = 1,   // G0
  kLinear = 2,  // G1
  kArcCw = 3,   // G2
  kArcCcw = 4,  // G3
  kDwell = 5,   // G4
};
inline constexpr int kMotionKindCount = 6;
std::string_view to_string(MotionKind kind) noexcept;  // "none", "rapid", ...

struct ProcessBlock {
  std::size_t block_index = 0;    // index in the program's block list; row k holds k
  std::int64_t block_number = 0;  // N number (or line - 1 without N, as the control)
  int source_line = 0;            // 1-based line in program_text
  MotionKind motion = MotionKind::kNone;
  Eigen::Vector3d start_m{0.0, 0.0, 0.0};  // tool tip at the block's start, machine frame
  Eigen::Vector3d end_m{0.0, 0.0, 0.0};    // tool tip at its end
  double length_m = 0.0;                   // path length of the motion (>= 0; 0 no motion)
  double s_total_start_m = 0.0;            // program path length at the block's start
  double feed_m_per_s = 0.0;               // programmed (modal) F, >= 0
  double spindle_speed_rad_per_s = 0.0;    // programmed (modal) S, >= 0 (0 stopped)
  double t_start_nominal_s = 0.0;          // nominal time (100 % override) the block starts
  double duration_nominal_s = 0.0;         // nominal duration, >= 0
  std::size_t first_state = 0;             // first state sampled in the block; for a block
                                           // without states the index of the next state
  std::size_t state_count = 0;             // states sampled in the block (0: shorter than
                                           // one period, or no motion)
};

}  // namespace drivecal::process
