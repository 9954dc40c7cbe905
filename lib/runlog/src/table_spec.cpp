#include "drivecal/runlog/table_spec.hpp"

#include <cmath>
#include <set>

#include "drivecal/core/error.hpp"

namespace drivecal::runlog {

namespace {
constexpr std::size_t kMaxNameBytes = 64;
}

bool is_valid_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > kMaxNameBytes) return false;
  for (const char c : name) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::size_t TableSpec::column_index(std::string_view column) const noexcept {
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (columns[j].name == column) return j;
  }
  return columns.size();
}

std::size_t TableSpec::text_column_index(std::string_view column) const noexcept {
  for (std::size_t j = 0; j < text_columns.size(); ++j) {
    if (text_columns[j].name == column) return j;
  }
  return text_columns.size();
}

void TableSpec::validate() const {
  const std::string where = "TableSpec '" + name + "'";
  if (!is_valid_name(name)) {
    throw InputError("name '" + name + "' is not 1 to 64 letters, digits or '_'", where);
  }
  if (columns.empty() && text_columns.empty()) {
    throw InputError("no column", where, "a table needs at least one column");
  }
  if (columns.size() + text_columns.size() > kMaxColumns) {
    throw InputError("more than " + std::to_string(kMaxColumns) + " columns", where);
  }
  std::set<std::string, std::less<>> names;
  for (std::size_t j = 0; j < columns.size(); ++j) {
    const Column& c = columns[j];
    const std::string field = where + ": columns[" + std::to_string(j) + "]";
    if (!is_valid_name(c.name)) {
      throw InputError("name '" + c.name + "' is not 1 to 64 letters, digits or '_'", field);
    }
    if (c.unit.empty()) throw InputError("unit is empty", field, "write \"1\" for no unit");
    if (!names.insert(c.name).second) {
      throw InputError("duplicate column name '" + c.name + "'", field);
    }
  }
  for (std::size_t j = 0; j < text_columns.size(); ++j) {
    const TextColumn& c = text_columns[j];
    const std::string field = where + ": text_columns[" + std::to_string(j) + "]";
    if (!is_valid_name(c.name)) {
      throw InputError("name '" + c.name + "' is not 1 to 64 letters, digits or '_'", field);
    }
    if (c.max_bytes < 1 || c.max_bytes > kMaxTextBytes) {
      throw InputError("max_bytes = " + std::to_string(c.max_bytes) + " is outside 1.." +
                           std::to_string(kMaxTextBytes),
                       field);
    }
    if (!names.insert(c.name).second) {
      throw InputError("duplicate column name '" + c.name + "'", field);
    }
  }
  if (!std::isfinite(rate_hz) || rate_hz < 0.0) {
    throw InputError("rate_hz = " + std::to_string(rate_hz) + " is negative or not finite",
                     where + ": rate_hz");
  }
  if (ring_rows < kMinRingRows || ring_rows > kMaxRingRows) {
    throw InputError("ring_rows = " + std::to_string(ring_rows) + " is outside " +
                         std::to_string(kMinRingRows) + ".." + std::to_string(kMaxRingRows),
                     where + ": ring_rows");
  }
  std::set<std::string, std::less<>> attribute_names;
  for (const auto& [key, value] : attributes) {
    if (!is_valid_name(key)) {
      throw InputError("attribute name '" + key + "' is not 1 to 64 letters, digits or '_'",
                       where + ": attributes");
    }
    if (key == "rate_hz" || key == "rows" || key == "dropped_rows") {
      throw InputError("attribute name '" + key + "' is reserved", where + ": attributes");
    }
    if (!attribute_names.insert(key).second) {
      throw InputError("duplicate attribute '" + key + "'", where + ": attributes");
    }
  }
}

}  // namespace drivecal::runlog
