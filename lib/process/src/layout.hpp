#pragma once
// Internal: the object layout of a process file (docs/process-format.md): group and attribute
// names, and the column tables of /states and /blocks with their units and descriptions. The
// writer and the reader both walk these tables, so the two cannot disagree.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <variant>
#include <vector>

#include "drivecal/process/process_block.hpp"
#include "drivecal/process/process_state.hpp"

namespace drivecal::process::detail {

inline constexpr const char* kProgramDataset = "program";
inline constexpr const char* kToolGroup = "tool";
inline constexpr const char* kMaterialGroup = "material";
inline constexpr const char* kStockGroup = "stock";
inline constexpr const char* kSimulationGroup = "simulation";
inline constexpr const char* kBlocksGroup = "blocks";
inline constexpr const char* kStatesGroup = "states";

// How many values a column holds per row.
enum class Width {
  kScalar,   // one-dimensional dataset (n)
  kVector3,  // two-dimensional (n, 3): x, y, z
  kFlutes,   // two-dimensional (n, flutes)
};

// A column of an in-memory table (StateTable or BlockColumns), by member pointer; the element
// type of the member fixes the dataset's type.
template <class Table>
using ColumnMember =
    std::variant<std::vector<double> Table::*, std::vector<Eigen::Vector3d> Table::*,
                 std::vector<std::int64_t> Table::*, std::vector<std::size_t> Table::*,
                 std::vector<std::uint8_t> Table::*, std::vector<std::int8_t> Table::*>;

template <class Table>
struct ColumnSpec {
  const char* name;
  const char* unit;  // attribute `unit` of the dataset; "1" for counts, indices and flags
  Width width;
  ColumnMember<Table> member;
  const char* description;  // attribute `description`
};

// The blocks table as columns (file layout); converted to/from ProcessBlock rows.
struct BlockColumns {
  std::vector<std::size_t> block_index;
  std::vector<std::int64_t> block_number;
  std::vector<std::int64_t> source_line;
  std::vector<std::int8_t> motion;
  std::vector<Eigen::Vector3d> start_m;
  std::vector<Eigen::Vector3d> end_m;
  std::vector<double> length_m;
  std::vector<double> s_total_start_m;
  std::vector<double> feed_m_per_s;
  std::vector<double> spindle_speed_rad_per_s;
  std::vector<double> t_start_nominal_s;
  std::vector<double> duration_nominal_s;
  std::vector<std::size_t> first_state;
  std::vector<std::size_t> state_count;

  static BlockColumns from_rows(const std::vector<ProcessBlock>& blocks);
  std::vector<ProcessBlock> to_rows() const;  // motion codes must have been checked
};

const std::vector<ColumnSpec<StateTable>>& state_columns();
const std::vector<ColumnSpec<BlockColumns>>& block_columns();

// Text of the `codes` attribute of /blocks/motion.
inline constexpr const char* kMotionCodes =
    "0 none, 1 rapid (G0), 2 linear (G1), 3 arc_cw (G2), 4 arc_ccw (G3), 5 dwell (G4)";

}  // namespace drivecal::process::detail
