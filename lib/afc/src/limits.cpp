#include "drivecal/afc/limits.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "drivecal/core/error.hpp"

namespace drivecal::afc {
namespace {

// Largest override of the PLC words (lsv2client::OverrideWriterOptions::max_fraction).
constexpr double kMaxOverride = 1.5;
// Largest reference as a fraction of the virtual maximum.
constexpr double kMaxVirtualFraction = 2.0;

[[noreturn]] void reject(const std::string& where, const std::string& field,
                         const std::string& what) {
  throw InputError(what, where + ": field '" + field + "'",
                   "see docs/afc-limits.md for the fields and their ranges");
}

std::string percent(double fraction) {
  std::ostringstream out;
  out << fraction * 100.0 << " %";
  return out.str();
}

}  // namespace

void ToolLimits::validate(const std::string& where) const {
  const auto finite = [&](double x, const char* field) {
    if (!std::isfinite(x)) reject(where, field, "value is not finite");
  };
  finite(reference,
         reference_kind == ReferenceKind::kAbsolute
             ? (quantity == ControlledQuantity::kSpindleTorque ? "reference_Nm" : "reference_N")
             : "reference_virtual_percent");
  if (tool < 0 || tool > 32767) reject(where, "tool", "T number outside 0 … 32767");
  if (reference_kind == ReferenceKind::kAbsolute) {
    if (!(reference > 0.0)) {
      reject(where, quantity == ControlledQuantity::kSpindleTorque ? "reference_Nm" : "reference_N",
             "the reference must be > 0");
    }
  } else if (!(reference > 0.0 && reference <= kMaxVirtualFraction)) {
    reject(where, "reference_virtual_percent", "the reference must be in (0, 200] %");
  }
  finite(min_override, "min_override_percent");
  finite(max_override, "max_override_percent");
  finite(air_override, "air_override_percent");
  finite(entry_override, "entry_override_percent");
  finite(stop_floor_override, "stop_floor_percent");
  finite(entry_time_s, "entry_time_s");
  finite(overload_delay_s, "overload_delay_s");
  finite(wear_limit_ratio, "wear_limit_ratio");
  if (!(max_override > 0.0 && max_override <= kMaxOverride)) {
    reject(where, "max_override_percent", "must be in (0, 150] %, found " + percent(max_override));
  }
  if (!(min_override > 0.0 && min_override <= max_override)) {
    reject(where, "min_override_percent",
           "must be in (0, max_override_percent], found " + percent(min_override));
  }
  if (!(stop_floor_override >= 0.0 && stop_floor_override < min_override)) {
    reject(where, "stop_floor_percent",
           "must be in [0, min_override_percent), found " + percent(stop_floor_override));
  }
  if (!(air_override >= 0.0 && air_override <= kMaxOverride)) {
    reject(where, "air_override_percent", "must be in [0, 150] %, found " + percent(air_override));
  }
  if (!(entry_override > 0.0 && entry_override <= kMaxOverride)) {
    reject(where, "entry_override_percent",
           "must be in (0, 150] %, found " + percent(entry_override));
  }
  if (!(entry_time_s >= 0.0 && entry_time_s <= 60.0)) {
    reject(where, "entry_time_s", "must be in [0, 60] s");
  }
  if (!(overload_delay_s >= 0.0 && overload_delay_s <= 60.0)) {
    reject(where, "overload_delay_s", "must be in [0, 60] s");
  }
  if (breakage_reaction == Reaction::kNone) {
    reject(where, "breakage_reaction", "a breakage needs a reaction (message, feed_hold, nc_stop)");
  }
  if (!(wear_limit_ratio > 1.0 && wear_limit_ratio <= 10.0)) {
    reject(where, "wear_limit_ratio", "must be in (1, 10]");
  }
}

double ToolLimits::resolved_reference(double virtual_max_load) const noexcept {
  if (reference_kind == ReferenceKind::kAbsolute) return reference;
  return reference * std::max(virtual_max_load, 0.0);
}

ToolLimits LimitsTable::for_tool(int tool) const {
  for (const ToolLimits& row : tools) {
    if (row.tool == tool) return row;
  }
  ToolLimits row = defaults;
  row.tool = tool;
  return row;
}

bool LimitsTable::lists(int tool) const noexcept {
  return std::any_of(tools.begin(), tools.end(),
                     [tool](const ToolLimits& row) { return row.tool == tool; });
}

void LimitsTable::validate(const std::string& where) const {
  ToolLimits d = defaults;
  d.tool = 0;
  d.validate(where + ": defaults");
  for (std::size_t i = 0; i < tools.size(); ++i) {
    const std::string row = where + ": tools[" + std::to_string(i) + "]";
    tools[i].validate(row);
    for (std::size_t j = 0; j < i; ++j) {
      if (tools[j].tool == tools[i].tool) {
        reject(row, "tool",
               "T" + std::to_string(tools[i].tool) + " is listed twice (also tools[" +
                   std::to_string(j) + "])");
      }
    }
  }
}

std::string_view to_string(ControlledQuantity quantity) noexcept {
  switch (quantity) {
    case ControlledQuantity::kPeakResultantForce:
      return "peak_resultant_force";
    case ControlledQuantity::kSpindleTorque:
      return "spindle_torque";
  }
  return "?";
}

std::string_view unit_of(ControlledQuantity quantity) noexcept {
  return quantity == ControlledQuantity::kSpindleTorque ? "Nm" : "N";
}

std::string_view to_string(Reaction reaction) noexcept {
  switch (reaction) {
    case Reaction::kNone:
      return "none";
    case Reaction::kMessage:
      return "message";
    case Reaction::kFeedHold:
      return "feed_hold";
    case Reaction::kNcStop:
      return "nc_stop";
  }
  return "?";
}

std::optional<ControlledQuantity> quantity_from_string(std::string_view text) noexcept {
  if (text == "peak_resultant_force") return ControlledQuantity::kPeakResultantForce;
  if (text == "spindle_torque") return ControlledQuantity::kSpindleTorque;
  return std::nullopt;
}

std::optional<Reaction> reaction_from_string(std::string_view text) noexcept {
  if (text == "none") return Reaction::kNone;
  if (text == "message") return Reaction::kMessage;
  if (text == "feed_hold") return Reaction::kFeedHold;
  if (text == "nc_stop") return Reaction::kNcStop;
  return std::nullopt;
}

}  // namespace drivecal::afc
