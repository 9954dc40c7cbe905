#pragma once
// Work materials: mechanistic cutting coefficients of the linear edge-force model
// (Altintas, Manufacturing Automation, 2nd ed., ch. 2; docs/materials-format.md).
// SI inside: K_*c in N/m², K_*e in N/m; the JSON is in N/mm² and N/mm (the edges).

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace drivecal::cutting {

// dF_t = K_tc·h·db + K_te·dS, dF_r = K_rc·h·db + K_re·dS, dF_a = K_ac·h·db + K_ae·dS
// (h chip thickness, db chip width, dS edge length).
struct CuttingCoefficients {
  double Ktc_N_per_m2 = 0.0;                      // tangential cutting
  double Krc_N_per_m2 = 0.0;                      // radial cutting
  double Kac_N_per_m2 = 0.0;                      // axial cutting
  double Kte_N_per_m = 0.0;                       // tangential edge
  double Kre_N_per_m = 0.0;                       // radial edge
  double Kae_N_per_m = 0.0;                       // axial edge
  void validate(const std::string& where) const;  // InputError naming `where`.field
};

struct Material {
  std::string name;         // key used on the command line, e.g. "Al7075-T6"
  std::string description;  // free text
  CuttingCoefficients coefficients;
  std::string source;  // published source of the coefficients (citation)
};

struct MaterialTable {
  std::vector<Material> materials;
  // InputError naming `where` and listing the known names when absent.
  const Material& find(const std::string& name, const std::string& where) const;
};

MaterialTable material_table_from_json(const nlohmann::json& document, const std::string& source);
MaterialTable read_material_table(const std::filesystem::path& path);
nlohmann::json to_json(const MaterialTable& table);

}  // namespace drivecal::cutting
