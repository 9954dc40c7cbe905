#include "drivecal/runlog/standard_tables.hpp"

#include <array>

namespace drivecal::runlog {

namespace {

struct StandardColumn {
  std::string_view table;
  std::string_view name;
  std::string_view unit;
};

// Every standard numeric column (docs/run-log-format.md, "Tables"), in table order.
constexpr std::array kStandardColumns{
    // /signals
    StandardColumn{kSignalsTable, "time", "s"},
    StandardColumn{kSignalsTable, "block", "1"},
    StandardColumn{kSignalsTable, "tool", "1"},
    StandardColumn{kSignalsTable, "x", "mm"},
    StandardColumn{kSignalsTable, "y", "mm"},
    StandardColumn{kSignalsTable, "z", "mm"},
    StandardColumn{kSignalsTable, "spindle_speed", "rad/s"},
    StandardColumn{kSignalsTable, "spindle_angle", "rad"},
    StandardColumn{kSignalsTable, "force_x", "N"},
    StandardColumn{kSignalsTable, "force_y", "N"},
    StandardColumn{kSignalsTable, "force_z", "N"},
    StandardColumn{kSignalsTable, "force_x_uncompensated", "N"},
    StandardColumn{kSignalsTable, "force_y_uncompensated", "N"},
    StandardColumn{kSignalsTable, "resultant_xy", "N"},
    StandardColumn{kSignalsTable, "spindle_torque", "N*m"},
    StandardColumn{kSignalsTable, "dyn_force_x", "N"},
    StandardColumn{kSignalsTable, "dyn_force_y", "N"},
    StandardColumn{kSignalsTable, "true_spindle_torque", "N*m"},
    StandardColumn{kSignalsTable, "virtual_resultant", "N"},
    StandardColumn{kSignalsTable, "virtual_torque", "N*m"},
    StandardColumn{kSignalsTable, "virtual_engaged", "1"},
    StandardColumn{kSignalsTable, "override", "1"},
    // /control
    StandardColumn{kControlTable, "time", "s"},
    StandardColumn{kControlTable, "block", "1"},
    StandardColumn{kControlTable, "tool", "1"},
    StandardColumn{kControlTable, "mode", "1"},
    StandardColumn{kControlTable, "quantity", "1"},
    StandardColumn{kControlTable, "override_written", "1"},
    StandardColumn{kControlTable, "override_effective", "1"},
    StandardColumn{kControlTable, "measured_force", "N"},
    StandardColumn{kControlTable, "virtual_force", "N"},
    StandardColumn{kControlTable, "reference_force", "N"},
    StandardColumn{kControlTable, "measured_torque", "N*m"},
    StandardColumn{kControlTable, "virtual_torque", "N*m"},
    StandardColumn{kControlTable, "reference_torque", "N*m"},
    StandardColumn{kControlTable, "reaction", "1"},
    // /events
    StandardColumn{kEventsTable, "time", "s"},
    StandardColumn{kEventsTable, "block", "1"},
    StandardColumn{kEventsTable, "x", "mm"},
    StandardColumn{kEventsTable, "y", "mm"},
    StandardColumn{kEventsTable, "z", "mm"},
    StandardColumn{kEventsTable, "tool", "1"},
    StandardColumn{kEventsTable, "tooth", "1"},
    StandardColumn{kEventsTable, "value", "1"},
    // /blocks (loads in N or N*m according to `quantity`)
    StandardColumn{kBlocksTable, "block", "1"},
    StandardColumn{kBlocksTable, "tool", "1"},
    StandardColumn{kBlocksTable, "quantity", "1"},
    StandardColumn{kBlocksTable, "t_start", "s"},
    StandardColumn{kBlocksTable, "t_end", "s"},
    StandardColumn{kBlocksTable, "samples", "1"},
    StandardColumn{kBlocksTable, "engaged_samples", "1"},
    StandardColumn{kBlocksTable, "peak_load", "N|N*m"},
    StandardColumn{kBlocksTable, "mean_load", "N|N*m"},
    StandardColumn{kBlocksTable, "peak_virtual_load", "N|N*m"},
    StandardColumn{kBlocksTable, "mean_virtual_load", "N|N*m"},
    StandardColumn{kBlocksTable, "reference", "N|N*m"},
    StandardColumn{kBlocksTable, "override_min", "1"},
    StandardColumn{kBlocksTable, "override_max", "1"},
    StandardColumn{kBlocksTable, "events", "1"},
};

TableSpec make_table(std::string_view table, double rate_hz, std::size_t ring_rows) {
  TableSpec spec;
  spec.name = std::string(table);
  spec.rate_hz = rate_hz;
  spec.ring_rows = ring_rows;
  for (const StandardColumn& c : kStandardColumns) {
    if (c.table == table) spec.columns.push_back({std::string(c.name), std::string(c.unit)});
  }
  return spec;
}

}  // namespace

TableSpec signals_table(double rate_hz) {
  // Four seconds of rows: the writer thread drains every 20 ms, so only a stalled disk fills it.
  constexpr double kRingSeconds = 4.0;
  const auto rows = static_cast<std::size_t>(rate_hz * kRingSeconds);
  return make_table(kSignalsTable, rate_hz, rows < 1024 ? std::size_t{1024} : rows);
}

TableSpec control_table(double rate_hz) {
  TableSpec spec = make_table(kControlTable, rate_hz, 1024);
  spec.attributes = {{"quantity_codes", "0 = resultant_force (N), 1 = spindle_torque (N*m)"}};
  return spec;
}

TableSpec events_table() {
  TableSpec spec = make_table(kEventsTable, 0.0, 1024);
  spec.text_columns = {{"type", 32}, {"message", 200}};
  spec.multi_producer = true;  // detectors (processing thread) and controller (10 Hz stage)
  return spec;
}

TableSpec blocks_table() {
  TableSpec spec = make_table(kBlocksTable, 0.0, 1024);
  spec.attributes = {{"quantity_codes", "0 = resultant_force (N), 1 = spindle_torque (N*m)"}};
  return spec;
}

std::string_view standard_unit(std::string_view table, std::string_view column) noexcept {
  for (const StandardColumn& c : kStandardColumns) {
    if (c.table == table && c.name == column) return c.unit;
  }
  return {};
}

}  // namespace drivecal::runlog
