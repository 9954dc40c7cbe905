#include "drivecal/cutting/material.hpp"

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::cutting {
namespace {

constexpr double kN_per_m2_per_N_per_mm2 = 1.0e6;  // 1 N/mm² = 1e6 N/m²
constexpr double kN_per_m_per_N_per_mm = 1.0e3;    // 1 N/mm = 1e3 N/m

// Plausible ranges (docs/materials-format.md), in the file's units.
constexpr double kMaxCutting_N_per_mm2 = 20000.0;  // K_tc up to 20 kN/mm² (hardened steels ~ 5)
constexpr double kMaxEdge_N_per_mm = 1000.0;
// The limits admit this relative excess so that a value written in N/mm² reads back although the
// unit conversion may round it up by an ulp.
constexpr double kLimitSlack = 1.0 + 1.0e-12;

constexpr const char* kFormat = "drivecal-materials";
constexpr int kVersion = 1;

struct CoefficientField {
  const char* file_key;  // JSON key
  const char* si_name;   // CuttingCoefficients member
  double CuttingCoefficients::*member;
  bool cutting;  // N/mm² (true) or N/mm (false)
};

constexpr CoefficientField kFields[] = {
    {"Ktc_N_per_mm2", "Ktc_N_per_m2", &CuttingCoefficients::Ktc_N_per_m2, true},
    {"Krc_N_per_mm2", "Krc_N_per_m2", &CuttingCoefficients::Krc_N_per_m2, true},
    {"Kac_N_per_mm2", "Kac_N_per_m2", &CuttingCoefficients::Kac_N_per_m2, true},
    {"Kte_N_per_mm", "Kte_N_per_m", &CuttingCoefficients::Kte_N_per_m, false},
    {"Kre_N_per_mm", "Kre_N_per_m", &CuttingCoefficients::Kre_N_per_m, false},
    {"Kae_N_per_mm", "Kae_N_per_m", &CuttingCoefficients::Kae_N_per_m, false},
};

std::string lower(const std::string& text) {
  std::string out = text;
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

[[noreturn]] void fail(const std::string& where, const std::string& field,
                       const std::string& what) {
  throw InputError(what, where + (where.empty() ? "" : ".") + field);
}

}  // namespace

void CuttingCoefficients::validate(const std::string& where) const {
  for (const CoefficientField& f : kFields) {
    const double value = this->*f.member;
    if (!std::isfinite(value)) fail(where, f.si_name, "value is not finite");
    const double limit = f.cutting ? kMaxCutting_N_per_mm2 * kN_per_m2_per_N_per_mm2
                                   : kMaxEdge_N_per_mm * kN_per_m_per_N_per_mm;
    if (std::abs(value) > limit * kLimitSlack) {
      fail(where, f.si_name,
           f.cutting ? "a cutting coefficient must be within ±20000 N/mm²"
                     : "an edge coefficient must be within ±1000 N/mm");
    }
  }
  // The tangential force is what removes the chip and drives the spindle torque: it must be
  // positive; edge (rubbing) forces cannot pull the edge forward.
  if (!(Ktc_N_per_m2 > 0.0))
    fail(where, "Ktc_N_per_m2", "the tangential cutting coefficient must be > 0");
  if (!(Kte_N_per_m >= 0.0))
    fail(where, "Kte_N_per_m", "the tangential edge coefficient must be >= 0");
}

const Material& MaterialTable::find(const std::string& name, const std::string& where) const {
  for (const Material& material : materials) {
    if (material.name == name) return material;
  }
  const std::string key = lower(name);
  for (const Material& material : materials) {
    if (lower(material.name) == key) return material;
  }
  std::ostringstream known;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    known << (i ? ", " : "") << materials[i].name;
  }
  throw InputError(
      "unknown material \"" + name + "\"", where,
      materials.empty() ? "the material table is empty" : "known materials: " + known.str());
}

MaterialTable material_table_from_json(const nlohmann::json& document, const std::string& source) {
  const JsonFields root(document, source);
  root.reject_unknown({"format", "version", "materials", "comment"});
  if (root.string("format") != kFormat) {
    throw InputError("not a drivecal material table", source + ": field 'format'",
                     std::string("expected \"") + kFormat + "\"");
  }
  root.integer("version", kVersion, kVersion);
  MaterialTable table;
  for (const JsonFields& item : root.objects("materials")) {
    std::vector<std::string> known = {"name", "description", "source", "comment"};
    for (const CoefficientField& f : kFields) known.emplace_back(f.file_key);
    item.reject_unknown(known);
    Material material;
    material.name = item.string("name");
    if (material.name.empty() || material.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw InputError("a material name must be non-empty and without white space",
                       source + ": field '" + item.field("name") + "'",
                       "it is the key given on the command line, e.g. \"Al7075-T6\"");
    }
    material.description = item.string_or("description", "");
    material.source = item.string("source");
    for (const CoefficientField& f : kFields) {
      // Ranges are checked by validate() in SI; its errors name the file's field.
      const double value = item.number(f.file_key, -1.0e12, 1.0e12);
      material.coefficients.*f.member =
          value * (f.cutting ? kN_per_m2_per_N_per_mm2 : kN_per_m_per_N_per_mm);
    }
    try {
      material.coefficients.validate("");
    } catch (const InputError& e) {
      std::string field = e.where();
      for (const CoefficientField& f : kFields) {
        if (field == f.si_name) field = f.file_key;
      }
      throw InputError(e.what_part(), source + ": field '" + item.field(field) + "'", e.hint());
    }
    for (const Material& other : table.materials) {
      if (lower(other.name) == lower(material.name)) {
        throw InputError("duplicate material name \"" + material.name + "\"",
                         source + ": field '" + item.field("name") + "'",
                         "names are compared without regard to case");
      }
    }
    table.materials.push_back(std::move(material));
  }
  return table;
}

MaterialTable read_material_table(const std::filesystem::path& path) {
  return material_table_from_json(read_json_file(path.string()), path.string());
}

nlohmann::json to_json(const MaterialTable& table) {
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& material : table.materials) {
    nlohmann::json item;
    item["name"] = material.name;
    item["description"] = material.description;
    item["source"] = material.source;
    for (const CoefficientField& f : kFields) {
      item[f.file_key] = material.coefficients.*f.member /
                         (f.cutting ? kN_per_m2_per_N_per_mm2 : kN_per_m_per_N_per_mm);
    }
    materials.push_back(std::move(item));
  }
  nlohmann::json document;
  document["format"] = kFormat;
  document["version"] = kVersion;
  document["materials"] = std::move(materials);
  return document;
}

}  // namespace drivecal::cutting
