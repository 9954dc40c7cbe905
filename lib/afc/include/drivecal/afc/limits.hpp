#pragma once
// Per-tool limits of the adaptive feed control, like Heidenhain's AFC.TAB / a TMAC tool section
// (docs/afc-limits.md, file format "drivecal-limits" version 1). Overrides are fractions here
// (1.0 = 100 %); the file spells them in percent.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drivecal::afc {

// What the controller holds at the reference.
enum class ControlledQuantity {
  kPeakResultantForce,  // peak of |F_xy| per spindle revolution, N (process peak_resultant_N)
  kSpindleTorque,       // mean spindle cutting torque per revolution, N·m (process mean_torque_Nm)
};

// What the machine is asked to do (overload, stop floor, breakage).
enum class Reaction {
  kNone,      // nothing requested
  kMessage,   // log and show a message, keep cutting
  kFeedHold,  // feed override 0 (the monitor writes 0 until the operator acts)
  kNcStop,    // NC stop (documented path in docs/monitor.md)
};

// How the reference is given: an absolute load, or a fraction of the largest load the virtual
// model predicts for the tool over the program at 100 % override (no teach-in cut).
enum class ReferenceKind { kAbsolute, kVirtualFraction };

struct ToolLimits {
  int tool = 0;  // T number (unused in LimitsTable::defaults)
  ControlledQuantity quantity = ControlledQuantity::kPeakResultantForce;
  ReferenceKind reference_kind = ReferenceKind::kVirtualFraction;
  double reference = 1.0;     // N or N·m (kAbsolute, > 0) or fraction in (0, 2] (kVirtualFraction)
  double min_override = 0.5;  // FMIN: lowest override in material; below it: overload
  double max_override = 1.5;  // FMAX: highest override in material (<= 1.5, the PLC word max)
  double air_override = 1.5;  // FIDL: override in air (no engagement within the horizon)
  double entry_override = 1.0;  // FENT: cap while entering the material
  double entry_time_s = 0.2;    // nominal time after the virtual engagement starts = entry
  Reaction overload_reaction = Reaction::kFeedHold;  // the load stays too high at min_override
  double overload_delay_s = 1.0;                     // ... for longer than this (AFC: 1 s)
  double stop_floor_override = 0.3;  // the required override below this: NC stop at once
  Reaction breakage_reaction = Reaction::kNcStop;  // what a breakage/tip-loss event asks for
  double wear_limit_ratio = 1.3;  // measured/virtual load ratio trend that means "worn" (> 1)

  // 0 < stop_floor < min <= max <= 1.5, 0 <= air, entry <= 1.5, reference in range, ...;
  // InputError naming `where` + the field (file spelling).
  void validate(const std::string& where) const;
  // The reference in the quantity's unit: `virtual_max_load` is the tool's largest virtual load
  // (same quantity, 100 % override) over the program; ignored for kAbsolute.
  double resolved_reference(double virtual_max_load) const noexcept;
};

struct LimitsTable {
  ToolLimits defaults;            // for tools not listed (defaults.tool is ignored)
  std::vector<ToolLimits> tools;  // listed tools, distinct T numbers

  // The row of `tool`, else `defaults` with .tool set to `tool`.
  ToolLimits for_tool(int tool) const;
  bool lists(int tool) const noexcept;
  void validate(const std::string& where) const;  // every row + distinct T numbers
};

// File spellings ("peak_resultant_force", "spindle_torque"; "none", "message", "feed_hold",
// "nc_stop") and their inverses (nullopt for an unknown word).
std::string_view to_string(ControlledQuantity quantity) noexcept;
std::string_view to_string(Reaction reaction) noexcept;
std::string_view unit_of(ControlledQuantity quantity) noexcept;  // "N" or "Nm"
std::optional<ControlledQuantity> quantity_from_string(std::string_view text) noexcept;
std::optional<Reaction> reaction_from_string(std::string_view text) noexcept;

}  // namespace drivecal::afc
