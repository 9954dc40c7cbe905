#include "drivecal/cutting/tool.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/cutting/milling_force.hpp"

namespace drivecal::cutting {
namespace {

constexpr double kMmPerM = 1000.0;
constexpr double kUmPerM = 1.0e6;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Limits of a sensible end mill (docs/tools-format.md).
constexpr long long kMaxToolId = 999999;
constexpr double kMaxDiameter_m = 0.2;                    // 200 mm
constexpr double kMaxFluteLength_m = 0.5;                 // 500 mm
constexpr double kMaxHelix_rad = std::numbers::pi / 3.0;  // 60°, exclusive
constexpr double kMaxRunout_m = 0.5e-3;                   // 500 µm
// Inclusive upper limits admit this relative excess so that a value written in mm (or degrees)
// reads back although the unit conversion may round it up by an ulp.
constexpr double kLimitSlack = 1.0 + 1.0e-12;
// The file's numbers are only checked for sign and sanity on reading; validate() checks the
// ranges in SI and its error names the file's field.
constexpr double kFileMax = 1.0e9;

constexpr const char* kFormat = "drivecal-tools";
constexpr int kVersion = 1;

[[noreturn]] void fail(const std::string& where, const std::string& field, const std::string& what,
                       const std::string& hint = {}) {
  throw InputError(what, where + (where.empty() ? "" : ".") + field, hint);
}

std::string shape_name(ToolShape shape) {
  return shape == ToolShape::kBullNoseEndMill ? "bull-nose" : "flat";
}

}  // namespace

double Tool::radius_at_m(double z_m) const noexcept {
  const double R = radius_m();
  if (shape != ToolShape::kBullNoseEndMill || corner_radius_m <= 0.0) return R;
  const double rc = corner_radius_m;
  if (z_m >= rc) return R;
  const double z = std::max(z_m, 0.0);
  // Torus corner: centre circle of radius R − r_c at height r_c (docs/cutting-model.md eq. 1).
  const double d = rc - z;
  return (R - rc) + std::sqrt(std::max(rc * rc - d * d, 0.0));
}

double Tool::kappa_at_rad(double z_m) const noexcept {
  constexpr double kHalfPi = 0.5 * std::numbers::pi;
  if (shape != ToolShape::kBullNoseEndMill || corner_radius_m <= 0.0) return kHalfPi;
  const double rc = corner_radius_m;
  if (z_m >= rc) return kHalfPi;
  const double z = std::max(z_m, 0.0);
  // cos κ = (r_c − z)/r_c on the corner (eq. 2).
  return std::acos(std::clamp((rc - z) / rc, -1.0, 1.0));
}

void Tool::validate(const std::string& where) const {
  if (id < 1 || id > kMaxToolId) {
    fail(where, "id", "tool number " + std::to_string(id) + " is outside [1, 999999]");
  }
  if (!(diameter_m > 0.0) || !(diameter_m <= kMaxDiameter_m * kLimitSlack)) {
    fail(where, "diameter_m", "diameter must be in (0, 200 mm]");
  }
  if (!(flute_length_m > 0.0) || !(flute_length_m <= kMaxFluteLength_m * kLimitSlack)) {
    fail(where, "flute_length_m", "flute length must be in (0, 500 mm]");
  }
  if (flutes < 1 || flutes > static_cast<int>(kMaxFlutes)) {
    fail(where, "flutes",
         "number of flutes " + std::to_string(flutes) + " is outside [1, " +
             std::to_string(kMaxFlutes) + "]");
  }
  if (!(helix_angle_rad >= 0.0) || !(helix_angle_rad < kMaxHelix_rad)) {
    fail(where, "helix_angle_rad", "helix angle must be in [0°, 60°)");
  }
  switch (shape) {
    case ToolShape::kFlatEndMill:
      if (corner_radius_m != 0.0) {
        fail(where, "corner_radius_m", "a flat end mill has no corner radius",
             "use the bull-nose type for a corner radius");
      }
      break;
    case ToolShape::kBullNoseEndMill:
      if (!(corner_radius_m > 0.0) || !(corner_radius_m < radius_m())) {
        fail(where, "corner_radius_m", "a bull-nose corner radius must be in (0, D/2)",
             "use the flat type for a sharp corner");
      }
      if (!(corner_radius_m <= flute_length_m * kLimitSlack)) {
        fail(where, "flute_length_m", "the flutes must be at least as long as the corner radius");
      }
      break;
    default:
      fail(where, "shape", "unknown tool shape");
  }
  if (!(runout_m >= 0.0) || !(runout_m <= kMaxRunout_m * kLimitSlack)) {
    fail(where, "runout_m", "runout must be in [0, 500 µm]");
  }
  if (!std::isfinite(runout_angle_rad)) fail(where, "runout_angle_rad", "value is not finite");
}

const Tool& ToolTable::find(int id, const std::string& where) const {
  for (const Tool& tool : tools) {
    if (tool.id == id) return tool;
  }
  std::ostringstream known;
  for (std::size_t i = 0; i < tools.size(); ++i) known << (i ? ", " : "") << "T" << tools[i].id;
  throw InputError("unknown tool T" + std::to_string(id), where,
                   tools.empty() ? "the tool table is empty" : "known tools: " + known.str());
}

ToolTable tool_table_from_json(const nlohmann::json& document, const std::string& source) {
  const JsonFields root(document, source);
  root.reject_unknown({"format", "version", "tools", "comment"});
  if (root.string("format") != kFormat) {
    throw InputError("not a drivecal tool table", source + ": field 'format'",
                     std::string("expected \"") + kFormat + "\"");
  }
  root.integer("version", kVersion, kVersion);
  ToolTable table;
  for (const JsonFields& item : root.objects("tools")) {
    item.reject_unknown({"id", "name", "type", "diameter_mm", "corner_radius_mm", "flutes",
                         "helix_deg", "flute_length_mm", "runout_um", "runout_angle_deg",
                         "comment"});
    Tool tool;
    tool.id = static_cast<int>(item.integer("id", 1, kMaxToolId));
    tool.name = item.string_or("name", "");
    const std::string type = item.string("type");
    if (type == "flat") {
      tool.shape = ToolShape::kFlatEndMill;
    } else if (type == "bull-nose") {
      tool.shape = ToolShape::kBullNoseEndMill;
    } else {
      throw InputError("unknown tool type \"" + type + "\"",
                       source + ": field '" + item.field("type") + "'",
                       "expected \"flat\" or \"bull-nose\"");
    }
    tool.diameter_m = item.number("diameter_mm", 0.0, kFileMax) / kMmPerM;
    if (tool.shape == ToolShape::kBullNoseEndMill) {
      tool.corner_radius_m = item.number("corner_radius_mm", 0.0, kFileMax) / kMmPerM;
    } else {
      tool.corner_radius_m = item.number_or("corner_radius_mm", 0.0, 0.0, kFileMax) / kMmPerM;
    }
    tool.flutes = static_cast<int>(item.integer("flutes", 1, static_cast<long long>(kMaxFlutes)));
    tool.helix_angle_rad = item.number("helix_deg", 0.0, 60.0) / kDegPerRad;
    tool.flute_length_m = item.number("flute_length_mm", 0.0, kFileMax) / kMmPerM;
    tool.runout_m = item.number_or("runout_um", 0.0, 0.0, kFileMax) / kUmPerM;
    tool.runout_angle_rad = item.number_or("runout_angle_deg", 0.0, -360.0, 360.0) / kDegPerRad;
    // Relations between fields (corner radius against the diameter, ...), named by file field.
    try {
      tool.validate("");
    } catch (const InputError& e) {
      static const std::pair<const char*, const char*> kFileField[] = {
          {"diameter_m", "diameter_mm"},
          {"corner_radius_m", "corner_radius_mm"},
          {"flute_length_m", "flute_length_mm"},
          {"helix_angle_rad", "helix_deg"},
          {"runout_m", "runout_um"},
          {"runout_angle_rad", "runout_angle_deg"}};
      std::string field = e.where();
      for (const auto& [si, file] : kFileField) {
        if (field == si) field = file;
      }
      throw InputError(e.what_part(), source + ": field '" + item.field(field) + "'", e.hint());
    }
    for (const Tool& other : table.tools) {
      if (other.id == tool.id) {
        throw InputError("duplicate tool number T" + std::to_string(tool.id),
                         source + ": field '" + item.field("id") + "'");
      }
    }
    table.tools.push_back(std::move(tool));
  }
  return table;
}

ToolTable read_tool_table(const std::filesystem::path& path) {
  return tool_table_from_json(read_json_file(path.string()), path.string());
}

nlohmann::json to_json(const ToolTable& table) {
  nlohmann::json tools = nlohmann::json::array();
  for (const Tool& tool : table.tools) {
    nlohmann::json item;
    item["id"] = tool.id;
    item["name"] = tool.name;
    item["type"] = shape_name(tool.shape);
    item["diameter_mm"] = tool.diameter_m * kMmPerM;
    if (tool.shape == ToolShape::kBullNoseEndMill) {
      item["corner_radius_mm"] = tool.corner_radius_m * kMmPerM;
    }
    item["flutes"] = tool.flutes;
    item["helix_deg"] = tool.helix_angle_rad * kDegPerRad;
    item["flute_length_mm"] = tool.flute_length_m * kMmPerM;
    if (tool.runout_m != 0.0 || tool.runout_angle_rad != 0.0) {
      item["runout_um"] = tool.runout_m * kUmPerM;
      item["runout_angle_deg"] =
          std::remainder(tool.runout_angle_rad, 2.0 * std::numbers::pi) * kDegPerRad;
    }
    tools.push_back(std::move(item));
  }
  nlohmann::json document;
  document["format"] = kFormat;
  document["version"] = kVersion;
  document["tools"] = std::move(tools);
  return document;
}

}  // namespace drivecal::cutting
