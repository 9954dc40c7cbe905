// libFuzzer target for the tool- and material-table readers (docs/tools-format.md,
// docs/materials-format.md): every input is parsed as JSON text and read both as a tool table and
// as a material table. The readers must answer with a table or a drivecal::Error, never crash,
// hang or throw anything else. A table they accept must write and read back to the same values,
// and every accepted tool must give the force model finite forces with the accepted coefficients
// (or Al7075-T6's when the input is a tool table).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/milling_force.hpp"
#include "drivecal/cutting/tool.hpp"

namespace {

using namespace drivecal::cutting;

constexpr double kRelative = 1e-9;  // mm/degree conversions may round in the last digits

bool close(double a, double b) {
  return std::abs(a - b) <= kRelative * (std::abs(a) + std::abs(b));
}

// The writer wraps angles to [−π, π].
bool same_angle(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * std::numbers::pi)) <= 1e-9;
}

CuttingCoefficients al7075() {
  CuttingCoefficients k;
  k.Ktc_N_per_m2 = 796e6;
  k.Krc_N_per_m2 = 168e6;
  k.Kac_N_per_m2 = 222e6;
  k.Kte_N_per_m = 26.8e3;
  k.Kre_N_per_m = 27.9e3;
  k.Kae_N_per_m = 2.4e3;
  return k;
}

// A slot over the first 4 mm (or the flute length), a plunge circle above it.
void check_forces(const Tool& tool, const CuttingCoefficients& k) {
  const MillingForceModel model(tool, k);  // accepted values must construct
  Engagement e;
  e.slice_count = 6;
  for (std::size_t i = 0; i < e.slice_count; ++i) {
    SliceEngagement& s = e.slices[i];
    s.dz_m = tool.flute_length_m / 5;
    s.z_m = (i + 0.5) * s.dz_m;
    s.interval_count = 1;
    s.intervals[0].begin_rad = i < 3 ? 1.5 * 3.14159265 : 0.5;
    s.intervals[0].end_rad = s.intervals[0].begin_rad + (i < 3 ? 3.14159265 : 6.3);
  }
  EdgeState edges;
  edges.broken[1] = true;
  const Eigen::Vector2d feed(1e-4, -2e-5);
  // Extreme angles and intervals must not reach undefined behaviour (UBSan aborts).
  Engagement odd = e;
  odd.slices[0].intervals[0] = {1e300, 1e300 + 1.0};
  odd.slices[1].intervals[0] = {std::nan(""), 1.0};
  odd.slices[2].intervals[0] = {-1e12, -1e12 + 7.0};
  for (double theta0 : {-1e300, 1e300, std::nan(""), HUGE_VAL, -4e9}) {
    (void)model.at(odd, theta0, feed, 100.0, edges);
    (void)model.revolution(odd, feed, 100.0, 4, theta0, edges);
    (void)model.revolution(odd, feed, 100.0, 70, theta0);  // sample by sample for N = 16
  }
  const ForceSample s = model.at(e, 0.3, feed, 100.0, edges);
  const RevolutionForces r = model.revolution(e, feed, 100.0, 4, 0.1, edges);
  if (!s.force_N.allFinite() || !std::isfinite(s.torque_Nm) || !r.mean_force_N.allFinite() ||
      !std::isfinite(r.mean_torque_Nm) || !std::isfinite(r.resultant_gain_N_per_m) ||
      !std::isfinite(r.torque_gain_Nm_per_m)) {
    std::abort();
  }
}

// Accepted tables must read back: a rejection of the written table, or any exception from the
// force model, escapes to libFuzzer as a crash.
void read_tools(const nlohmann::json& document) {
  ToolTable table;
  try {
    table = tool_table_from_json(document, "fuzz");
  } catch (const drivecal::Error&) {
    return;  // a rejected table: the expected answer to most inputs
  }
  {
    const ToolTable again = tool_table_from_json(to_json(table), "fuzz-written");
    if (again.tools.size() != table.tools.size()) std::abort();
    for (std::size_t i = 0; i < table.tools.size(); ++i) {
      const Tool& a = table.tools[i];
      const Tool& b = again.tools[i];
      if (a.id != b.id || a.name != b.name || a.shape != b.shape || a.flutes != b.flutes ||
          !close(a.diameter_m, b.diameter_m) || !close(a.corner_radius_m, b.corner_radius_m) ||
          !close(a.helix_angle_rad, b.helix_angle_rad) ||
          !close(a.flute_length_m, b.flute_length_m) || !close(a.runout_m, b.runout_m) ||
          !same_angle(a.runout_angle_rad, b.runout_angle_rad)) {
        std::abort();
      }
      if (i < 4) check_forces(a, al7075());
    }
  }
}

void read_materials(const nlohmann::json& document) {
  MaterialTable table;
  try {
    table = material_table_from_json(document, "fuzz");
  } catch (const drivecal::Error&) {
    return;
  }
  {
    const MaterialTable again = material_table_from_json(to_json(table), "fuzz-written");
    if (again.materials.size() != table.materials.size()) std::abort();
    Tool tool;
    tool.id = 1;
    tool.diameter_m = 0.02;
    tool.flutes = 4;
    tool.helix_angle_rad = 0.5;
    tool.flute_length_m = 0.03;
    tool.runout_m = 1e-5;
    for (std::size_t i = 0; i < table.materials.size(); ++i) {
      const CuttingCoefficients& a = table.materials[i].coefficients;
      const CuttingCoefficients& b = again.materials[i].coefficients;
      if (table.materials[i].name != again.materials[i].name ||
          !close(a.Ktc_N_per_m2, b.Ktc_N_per_m2) || !close(a.Krc_N_per_m2, b.Krc_N_per_m2) ||
          !close(a.Kac_N_per_m2, b.Kac_N_per_m2) || !close(a.Kte_N_per_m, b.Kte_N_per_m) ||
          !close(a.Kre_N_per_m, b.Kre_N_per_m) || !close(a.Kae_N_per_m, b.Kae_N_per_m)) {
        std::abort();
      }
      (void)table.find(table.materials[i].name, "fuzz");
      if (i < 4) check_forces(tool, a);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json document;
  try {
    document = drivecal::parse_json(text, "fuzz");
  } catch (const drivecal::Error&) {
    return 0;
  }
  read_tools(document);
  read_materials(document);
  return 0;
}
