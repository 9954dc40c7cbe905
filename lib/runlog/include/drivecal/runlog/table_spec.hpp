#pragma once
// The layout of one table of a run log (docs/run-log-format.md): a group of one-dimensional
// datasets of one length, one dataset per column. Registered when the writer opens; the
// real-time side then pushes fixed-size rows.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace drivecal::runlog {

// A numeric column: a float64 dataset with a string attribute `unit` ("1" for dimensionless
// values and codes).
struct Column {
  std::string name;  // dataset name: letters, digits, '_' (e.g. "force_x")
  std::string unit;  // e.g. "s", "mm", "N", "N*m", "rad/s", "1"
};

// A text column: a dataset of fixed-length strings (UTF-8, NUL-terminated). Longer texts pushed
// are cut at max_bytes (at a UTF-8 character boundary).
struct TextColumn {
  std::string name;
  std::size_t max_bytes = 64;  // 1 ≤ max_bytes ≤ kMaxTextBytes
};

inline constexpr std::size_t kMaxTextBytes = 1024;
inline constexpr std::size_t kMaxColumns = 256;
inline constexpr std::size_t kMinRingRows = 2;
inline constexpr std::size_t kMaxRingRows = std::size_t{1} << 24;

// Index of a table in the writer (the order of the specs given to it).
using TableId = std::size_t;

struct TableSpec {
  std::string name;                      // group name below the root, e.g. "signals"
  std::vector<Column> columns;           // numeric columns, in row order
  std::vector<TextColumn> text_columns;  // text columns, in push order
  // Nominal rate of the rows, Hz (attribute `rate_hz`); 0 for irregular tables (events,
  // blocks). Documentation only: the writer stores whatever rows are pushed.
  double rate_hz = 0.0;
  // Capacity of the ring between the pushing thread and the writer thread, rows. The writer
  // thread drains it every WriterOptions::poll_interval_s; a push into a full ring drops the row.
  // Size it for several poll intervals of rows (the default holds 4 s at 1 kHz).
  std::size_t ring_rows = 4096;
  // false: exactly one thread pushes to this table (wait-free push). true: several threads may
  // push; a spin lock around the ring slot serialises them. The spin is bounded (4096 tries):
  // a push that finds the lock held that long (its holder preempted) drops the row (counted).
  bool multi_producer = false;
  // Free string attributes of the group (e.g. the meaning of code columns).
  std::vector<std::pair<std::string, std::string>> attributes;

  // Index of the numeric column `name`, or columns.size() if absent.
  std::size_t column_index(std::string_view column) const noexcept;
  // Index of the text column `name`, or text_columns.size() if absent.
  std::size_t text_column_index(std::string_view column) const noexcept;

  // Throws InputError naming the table and the violated field: a name that is empty or not of
  // letters, digits and '_', a duplicate column name, an empty unit, max_bytes or ring_rows out
  // of range, no column at all, more than kMaxColumns columns, rate_hz negative or not finite.
  void validate() const;
};

// Whether `name` is a valid table, column or attribute name (1..64 of [A-Za-z0-9_]).
bool is_valid_name(std::string_view name) noexcept;

}  // namespace drivecal::runlog
