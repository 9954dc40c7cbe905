#pragma once
// The four tables of a drivecal-monitor run log with their standard columns
// (docs/run-log-format.md, "Tables"). The monitor may append columns (before opening the
// writer) and add tables; the reader requires the tables and the required columns listed
// there, and checks the unit of every standard column it finds.

#include <string_view>

#include "drivecal/runlog/table_spec.hpp"

namespace drivecal::runlog {

inline constexpr std::string_view kSignalsTable = "signals";
inline constexpr std::string_view kControlTable = "control";
inline constexpr std::string_view kEventsTable = "events";
inline constexpr std::string_view kBlocksTable = "blocks";

// Default rates, Hz.
inline constexpr double kDefaultSignalsRateHz = 1000.0;
inline constexpr double kDefaultControlRateHz = 10.0;

// /signals: decimated per-sample signals (time, block, position, estimated and measured forces,
// spindle torque, virtual reference, override).
TableSpec signals_table(double rate_hz = kDefaultSignalsRateHz);
// /control: the feed controller's steps (override written and effective, reference, loads).
TableSpec control_table(double rate_hz = kDefaultControlRateHz);
// /events: breakage, wear, chatter, overload, link loss ... with text columns type, message.
TableSpec events_table();
// /blocks: one row per NC block executed (BlockSummary, block_summary.hpp).
TableSpec blocks_table();

// The standard unit of column `column` of standard table `table`, or empty if the column is
// not standard.
std::string_view standard_unit(std::string_view table, std::string_view column) noexcept;

}  // namespace drivecal::runlog
