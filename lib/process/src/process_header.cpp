#include "drivecal/process/process_header.hpp"

#include <numbers>

#include "checks.hpp"
#include "drivecal/process/format.hpp"
#include "drivecal/process/process_block.hpp"

namespace drivecal::process {

using detail::number_text;
using detail::require_finite;
using detail::require_nonnegative;
using detail::require_positive;
using detail::require_text;

std::string_view to_string(MotionKind kind) noexcept {
  switch (kind) {
    case MotionKind::kNone:
      return "none";
    case MotionKind::kRapid:
      return "rapid";
    case MotionKind::kLinear:
      return "linear";
    case MotionKind::kArcCw:
      return "arc_cw";
    case MotionKind::kArcCcw:
      return "arc_ccw";
    case MotionKind::kDwell:
      return "dwell";
  }
  return "unknown";
}

void ToolDescription::validate(const std::string& where) const {
  if (id < 1) throw InputError("id is " + std::to_string(id) + ", expected >= 1", where);
  if (shape != "flat" && shape != "bull-nose") {
    throw InputError("shape is '" + shape + "', expected flat or bull-nose", where);
  }
  require_positive(diameter_m, "diameter_m", where);
  require_nonnegative(corner_radius_m, "corner_radius_m", where);
  if (shape == "flat" && corner_radius_m != 0.0) {
    throw InputError("corner_radius_m is " + number_text(corner_radius_m) + ", a flat has 0",
                     where);
  }
  if (shape == "bull-nose" && !(corner_radius_m > 0.0 && corner_radius_m < 0.5 * diameter_m)) {
    throw InputError("corner_radius_m is " + number_text(corner_radius_m) +
                         ", a bull-nose needs 0 < r_c < diameter_m / 2",
                     where);
  }
  if (flutes < 1 || flutes > static_cast<int>(kMaxFlutes)) {
    throw InputError(
        "flutes is " + std::to_string(flutes) + ", expected 1.." + std::to_string(kMaxFlutes),
        where);
  }
  if (!(helix_angle_rad >= 0.0 && helix_angle_rad < 0.5 * std::numbers::pi)) {
    throw InputError("helix_angle_rad is " + number_text(helix_angle_rad) + ", expected [0, pi/2)",
                     where);
  }
  require_positive(flute_length_m, "flute_length_m", where);
  require_nonnegative(runout_m, "runout_m", where);
  require_finite(runout_angle_rad, "runout_angle_rad", where);
}

void MaterialDescription::validate(const std::string& where) const {
  require_text(name, "name", where);
  require_finite(Ktc_N_per_m2, "Ktc_N_per_m2", where);
  require_finite(Krc_N_per_m2, "Krc_N_per_m2", where);
  require_finite(Kac_N_per_m2, "Kac_N_per_m2", where);
  require_finite(Kte_N_per_m, "Kte_N_per_m", where);
  require_finite(Kre_N_per_m, "Kre_N_per_m", where);
  require_finite(Kae_N_per_m, "Kae_N_per_m", where);
}

void StockBox::validate(const std::string& where) const {
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    require_finite(min_m[i], std::string("min_m.") + kAxes[i], where);
    require_finite(max_m[i], std::string("max_m.") + kAxes[i], where);
    if (!(max_m[i] > min_m[i])) {
      throw InputError(std::string("max_m.") + kAxes[i] + " " + number_text(max_m[i]) +
                           " is not above min_m." + kAxes[i] + " " + number_text(min_m[i]),
                       where);
    }
  }
}

namespace {

bool is_sha256_hex(const std::string& text) {
  if (text.size() != 64) return false;
  for (const char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

}  // namespace

void ProcessHeader::validate(const std::string& where) const {
  const std::string root = where + ": /";
  require_text(creator, "creator", root);
  require_text(creator_version, "creator_version", root);
  require_text(created_utc, "created_utc", root);
  const std::string program = where + ": /program";
  require_text(program_name, "name", program);
  require_text(program_text, "text", program);
  if (!is_sha256_hex(program_sha256)) {
    throw InputError("sha256 '" + program_sha256 + "' is not 64 lowercase hex digits", program,
                     "the SHA-256 of the program text");
  }
  tool.validate(where + ": /tool");
  material.validate(where + ": /material");
  stock.validate(where + ": /stock");
  const std::string simulation = where + ": /simulation";
  require_positive(raster_resolution_m, "raster_resolution_m", simulation);
  require_positive(state_period_s, "state_period_s", simulation);
  if (spindle_direction < -1 || spindle_direction > 1) {
    throw InputError(
        "spindle_direction is " + std::to_string(spindle_direction) + ", expected -1, 0 or +1",
        simulation);
  }
  if (samples_per_tooth < 1) {
    throw InputError(
        "samples_per_tooth is " + std::to_string(samples_per_tooth) + ", expected >= 1",
        simulation);
  }
}

}  // namespace drivecal::process
