#pragma once
// End mills of the virtual machining model and of virtual-tnc's cutting process
// (docs/tools-format.md). SI inside: lengths in metres, angles in radians; the tool-table JSON
// is in mm and degrees (the edges).

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace drivecal::cutting {

enum class ToolShape {
  kFlatEndMill,      // cylindrical, sharp corner (corner_radius_m == 0)
  kBullNoseEndMill,  // cylindrical with a toroidal corner of corner_radius_m (< diameter / 2)
};

// One end mill. The tool tip is the lowest point of the tool on its axis (tool axis = +Z).
struct Tool {
  int id = 0;        // tool number (T word / TOOL CALL), >= 1
  std::string name;  // free text, e.g. "D20 Z4 carbide"
  ToolShape shape = ToolShape::kFlatEndMill;
  double diameter_m = 0.0;        // D > 0
  double corner_radius_m = 0.0;   // r_c: 0 for flat, 0 < r_c < D/2 for bull-nose
  int flutes = 0;                 // N >= 1
  double helix_angle_rad = 0.0;   // β, 0 <= β < 60°
  double flute_length_m = 0.0;    // cutting length along the axis, > 0
  double runout_m = 0.0;          // radial offset of the tool axis (ρ), >= 0, optional
  double runout_angle_rad = 0.0;  // angular location of the offset relative to tooth 0, optional

  double radius_m() const noexcept { return 0.5 * diameter_m; }
  // Local cutting radius of the edge at height z_m above the tip (bull-nose corner included),
  // 0 <= z_m <= flute_length_m.
  double radius_at_m(double z_m) const noexcept;
  // Axial immersion angle κ at height z_m: angle between the tool axis and the edge normal
  // (π/2 on the cylinder, smaller on the corner radius).
  double kappa_at_rad(double z_m) const noexcept;
  // Throws InputError naming `where`.field for any value out of range.
  void validate(const std::string& where) const;
};

// The tool table (JSON, docs/tools-format.md).
struct ToolTable {
  std::vector<Tool> tools;
  // The tool with this id; InputError naming `where` and listing the known ids if absent.
  const Tool& find(int id, const std::string& where) const;
};

// Parses a tool table; errors (InputError) name the source and the field path.
ToolTable tool_table_from_json(const nlohmann::json& document, const std::string& source);
ToolTable read_tool_table(const std::filesystem::path& path);
nlohmann::json to_json(const ToolTable& table);

}  // namespace drivecal::cutting
