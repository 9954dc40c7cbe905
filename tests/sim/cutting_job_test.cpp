// Job JSON and the machine definition's "cutting" section: what they read, and errors that
// name the field.

#include "drivecal/sim/cutting_job.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "drivecal/core/error.hpp"
#include "drivecal/sim/machine_definition.hpp"

namespace drivecal::sim {
namespace {

using nlohmann::json;

json tools_doc() {
  return {{"format", "drivecal-tools"},
          {"version", 1},
          {"tools",
           {{{"id", 1},
             {"name", "D20 Z2"},
             {"type", "flat"},
             {"diameter_mm", 20},
             {"flutes", 2},
             {"helix_deg", 30},
             {"flute_length_mm", 30}}}}};
}

json job_doc() {
  return {{"format", "drivecal-cutting-job"},
          {"format_version", 1},
          {"stock_mm", {0, -30, -20, 200, 30, 0}},
          {"material", "Al7075-T6"},
          {"coefficients",
           {{"Ktc_N_per_mm2", 796},
            {"Krc_N_per_mm2", 168},
            {"Kac_N_per_mm2", 222},
            {"Kte_N_per_mm", 27.7},
            {"Kre_N_per_mm", 30.8},
            {"Kae_N_per_mm", 1.8}}},
          {"tools", tools_doc()},
          {"events",
           {{{"type", "tooth_breakage"}, {"tooth", 1}, {"block", 60}},
            {{"type", "chatter"}, {"t_s", 2.5}, {"end_t_s", 4.0}, {"stiffness_factor", 0.2}}}}};
}

// The where of the InputError the document raises.
std::string error_where(const json& doc) {
  try {
    cutting_job_from_json(doc, "job.json", {});
  } catch (const Error& e) {
    return e.where();
  }
  return "(no error)";
}

TEST(CuttingJob, ReadsStockMaterialToolsAndEvents) {
  const CuttingJob job = cutting_job_from_json(job_doc(), "job.json", {});
  EXPECT_DOUBLE_EQ(job.stock.min_m.y(), -0.030);
  EXPECT_DOUBLE_EQ(job.stock.max_m.x(), 0.200);
  EXPECT_DOUBLE_EQ(job.resolution_m, 0.25e-3);
  EXPECT_EQ(job.material.name, "Al7075-T6");
  EXPECT_DOUBLE_EQ(job.material.coefficients.Ktc_N_per_m2, 796e6);
  EXPECT_DOUBLE_EQ(job.material.coefficients.Kte_N_per_m, 27.7e3);
  ASSERT_EQ(job.tools.tools.size(), 1u);
  EXPECT_EQ(job.tools.tools[0].flutes, 2);
  ASSERT_EQ(job.events.size(), 2u);
  EXPECT_EQ(job.events[0].type, CuttingEventType::kToothBreakage);
  EXPECT_EQ(job.events[0].tooth, 1);
  EXPECT_EQ(job.events[0].block, 60);
  EXPECT_EQ(job.events[1].type, CuttingEventType::kChatter);
  EXPECT_DOUBLE_EQ(*job.events[1].t_s, 2.5);
  EXPECT_DOUBLE_EQ(*job.events[1].stiffness_factor, 0.2);
}

TEST(CuttingJob, ReadsTheMaterialAndToolsFromFilesBesideTheJob) {
  const auto dir = std::filesystem::path(DRIVECAL_BINARY_DIR) / "tests" / "sim" / "job_files";
  std::filesystem::create_directories(dir);
  const json materials = {{"format", "drivecal-materials"},
                          {"version", 1},
                          {"materials",
                           {{{"name", "AISI1045"},
                             {"source", "test"},
                             {"Ktc_N_per_mm2", 2000},
                             {"Krc_N_per_mm2", 800},
                             {"Kac_N_per_mm2", 400},
                             {"Kte_N_per_mm", 30},
                             {"Kre_N_per_mm", 40},
                             {"Kae_N_per_mm", 2}}}}};
  std::ofstream(dir / "materials.json") << materials.dump();
  std::ofstream(dir / "tools.json") << tools_doc().dump();
  json doc = job_doc();
  doc.erase("coefficients");
  doc.erase("tools");
  doc["material"] = "AISI1045";
  doc["materials_file"] = "materials.json";
  doc["tools_file"] = "tools.json";
  std::ofstream(dir / "job.json") << doc.dump();
  const CuttingJob job = read_cutting_job(dir / "job.json");
  EXPECT_DOUBLE_EQ(job.material.coefficients.Ktc_N_per_m2, 2000e6);
  EXPECT_EQ(job.tools.tools.at(0).id, 1);
}

TEST(CuttingJob, BadDocumentsNameTheField) {
  json d = job_doc();
  d["stock_mm"] = {0, 0, 0, 10, 10};
  EXPECT_NE(error_where(d).find("stock_mm"), std::string::npos);
  d = job_doc();
  d["stock_mm"] = {0, 0, 0, 10, -10, 5};
  EXPECT_NE(error_where(d).find("stock_mm"), std::string::npos);
  d = job_doc();
  d["events"][1]["type"] = "earthquake";
  EXPECT_NE(error_where(d).find("events[1].type"), std::string::npos) << error_where(d);
  d = job_doc();
  d["events"][0]["tooth"] = 40;
  EXPECT_NE(error_where(d).find("events[0].tooth"), std::string::npos) << error_where(d);
  d = job_doc();
  d["events"][0]["stiffness_factor"] = 0.5;
  EXPECT_NE(error_where(d).find("events[0].stiffness_factor"), std::string::npos);
  d = job_doc();
  d["events"][1]["block"] = 3;
  EXPECT_NE(error_where(d).find("events[1].t_s"), std::string::npos) << error_where(d);
  d = job_doc();
  d["coefficients"].erase("Ktc_N_per_mm2");
  EXPECT_NE(error_where(d).find("coefficients.Ktc_N_per_mm2"), std::string::npos);
  d = job_doc();
  d.erase("coefficients");
  EXPECT_NE(error_where(d).find("material"), std::string::npos);
  d = job_doc();
  d["colour"] = "red";
  EXPECT_NE(error_where(d).find("colour"), std::string::npos);
  d = job_doc();
  d["tools"]["tools"][0]["flutes"] = 0;
  EXPECT_NE(error_where(d).find("flutes"), std::string::npos) << error_where(d);
  d = job_doc();
  d["materials_file"] = "/nonexistent/materials.json";
  EXPECT_NE(error_where(d).find("material"), std::string::npos);
}

TEST(MachineDefinitionCutting, RoundTripsAndNamesBadFields) {
  MachineDefinition d = default_machine();
  d.cutting.coefficient_factors = CoefficientFactors{1.1, 0.9, 1.05, 1.2, 0.95, 1.0};
  d.cutting.runout_angle_deg = 30.0;
  d.cutting.tool_tip.x.natural_frequency_hz = 900.0;
  const MachineDefinition back = machine_from_json(to_json(d), "m.json");
  ASSERT_TRUE(back.cutting.coefficient_factors.has_value());
  EXPECT_DOUBLE_EQ(back.cutting.coefficient_factors->Kte, 1.2);
  EXPECT_DOUBLE_EQ(*back.cutting.runout_angle_deg, 30.0);
  EXPECT_DOUBLE_EQ(back.cutting.tool_tip.x.natural_frequency_hz, 900.0);
  EXPECT_DOUBLE_EQ(back.cutting.dynamometer.bandwidth_hz, 3000.0);
  // The default draws the factors from the seed and writes none.
  EXPECT_FALSE(to_json(default_machine())["cutting"].contains("coefficient_factors"));

  auto where = [](const json& j) {
    try {
      machine_from_json(j, "m.json");
    } catch (const Error& e) {
      return e.where();
    }
    return std::string("(no error)");
  };
  EXPECT_NE(where({{"cutting", {{"tool_tip", {{"z", {}}}}}}}).find("cutting.tool_tip.z"),
            std::string::npos);
  EXPECT_NE(where({{"cutting", {{"coefficient_factors", {{"Ktc", 9.0}}}}}})
                .find("cutting.coefficient_factors.Ktc"),
            std::string::npos);
  EXPECT_NE(where({{"cutting", {{"tool_tip", {{"x", {{"natural_frequency_hz", 5000.0}}}}}}}})
                .find("cutting.tool_tip.x.natural_frequency_hz"),
            std::string::npos);
  EXPECT_NE(where({{"cutting", {{"dynamometer", {{"bits", 40}}}}}}).find("dynamometer.bits"),
            std::string::npos);
  EXPECT_NE(where({{"cutting", {{"wear", {{"edge_factor_per_min", -1}}}}}})
                .find("cutting.wear.edge_factor_per_min"),
            std::string::npos);
}

}  // namespace
}  // namespace drivecal::sim
