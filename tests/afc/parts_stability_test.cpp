// Are the part programs of the feed-control and breakage scenarios stable in virtual-tnc?
// Each cut of the programs (depths from their header comments and blocks, datasets/parts/
// README.md) against the Altintas–Budak zero-order lobe floor of virtual-tnc's default tool-tip
// mode (sim::zero_order_critical_depth_m) with the cutting coefficient 15 % high (the largest
// deviation virtual-tnc draws). Immersion angles in Altintas' convention (from +Y of the feed
// frame, clockwise): down milling φ_st = acos(2 a_e/D − 1), φ_ex = π; up milling 0 …
// acos(1 − 2 a_e/D); slot 0 … π.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "drivecal/nc/program.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/cutting_process.hpp"
#include "drivecal/sim/machine.hpp"
#include "drivecal/sim/machine_definition.hpp"

namespace drivecal::afc {
namespace {

constexpr double kWorstCoefficientFactor = 1.15;  // docs/virtual-tnc.md: 1 ± U(3 %, 15 %)
constexpr double kAfcSafetyFactor = 2.0;          // afc_steps.nc keeps this margin

struct Material {
  double Ktc_N_per_m2 = 0.0;
  double Kr = 0.0;
};

Material material(const std::string& name) {
  std::ifstream in(std::string(DRIVECAL_SOURCE_DIR) + "/datasets/materials/materials.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const auto& m : j.at("materials")) {
    if (m.at("name") == name) {
      const double ktc = m.at("Ktc_N_per_mm2").get<double>();
      return {ktc * 1e6, m.at("Krc_N_per_mm2").get<double>() / ktc};
    }
  }
  ADD_FAILURE() << "no material " << name;
  return {};
}

enum class Mode { kSlot, kDown, kUp };

struct Cut {
  const char* what;
  Mode mode;
  double diameter_mm;
  double radial_mm;
  double axial_mm;
};

double floor_mm(const Material& m, int flutes, const Cut& c) {
  const double ratio = std::clamp(c.radial_mm / c.diameter_mm, 0.0, 1.0);
  double st = 0.0, ex = std::numbers::pi;
  if (c.mode == Mode::kDown) st = std::acos(2.0 * ratio - 1.0);
  if (c.mode == Mode::kUp) ex = std::acos(1.0 - 2.0 * ratio);
  const sim::MachineDefinition d = sim::default_machine();
  return 1e3 * sim::zero_order_critical_depth_m(d.cutting.tool_tip.x, d.cutting.tool_tip.y, flutes,
                                                m.Ktc_N_per_m2 * kWorstCoefficientFactor, m.Kr, st,
                                                ex);
}

double worst_margin(const char* program, const Material& m, int flutes,
                    const std::vector<Cut>& cuts) {
  double worst = 1e9;
  for (const Cut& c : cuts) {
    const double f = floor_mm(m, flutes, c);
    std::printf("%-24s %-40s a_p %4.1f mm, lobe floor %5.2f mm, margin %4.2f\n", program, c.what,
                c.axial_mm, f, f / c.axial_mm);
    worst = std::min(worst, f / c.axial_mm);
  }
  return worst;
}

TEST(PartsStability, AfcStepsStaysBelowHalfTheLobeFloorInEveryCut) {
  const Material al = material("Al7075-T6");
  const double margin =
      worst_margin("afc_steps.nc", al, 4,
                   {{"A N60 half immersion down", Mode::kDown, 20, 10, 2},
                    {"A N80 half immersion down", Mode::kDown, 20, 10, 5},
                    {"A N100 half immersion down", Mode::kDown, 20, 10, 3},
                    {"B N170 a_e 5 down", Mode::kDown, 20, 5, 3},
                    // the diagonals' largest engagement in the process file (drivecal virtual):
                    {"B N180 diagonal, a_e 15.9 down", Mode::kDown, 20, 15.9, 3},
                    {"B N190 a_e 12 (14.9 at its start)", Mode::kDown, 20, 14.9, 3},
                    {"B N210 a_e 6 down", Mode::kDown, 20, 6, 3}});
  EXPECT_GE(margin, kAfcSafetyFactor);
}

// The finding of issue 5's design check, kept as a test so that it is re-checked when the
// tool-tip mode or the materials change: immersion_steps.nc is stable, corners_depth_steps.nc
// is not (its steel slots are deeper than the lobe floor).
TEST(PartsStability, ImmersionStepsIsStableAndCornersDepthStepsIsNot) {
  const Material al = material("Al7075-T6");
  const double immersion = worst_margin("immersion_steps.nc", al, 2,
                                        {{"N60 slot", Mode::kSlot, 12, 12, 5},
                                         {"N100 half immersion down", Mode::kDown, 12, 6, 5},
                                         {"N140 half immersion up", Mode::kUp, 12, 6, 5},
                                         {"N180 finishing down", Mode::kDown, 12, 0.5, 5}});
  EXPECT_GT(immersion, 1.5);
  const Material steel = material("AISI1045");
  const double corners_a = worst_margin("corners_depth_steps.nc", steel, 4,
                                        {{"A N60-N110 side a_e 3 down", Mode::kDown, 16, 3, 6}});
  const double corners_slots = worst_margin("corners_depth_steps.nc", steel, 4,
                                            {{"B N140 slot", Mode::kSlot, 16, 16, 2},
                                             {"B N160 slot", Mode::kSlot, 16, 16, 4},
                                             {"B N180 slot", Mode::kSlot, 16, 16, 6},
                                             {"C N210 slot", Mode::kSlot, 16, 16, 3}});
  EXPECT_LT(corners_slots, 1.0);
  RecordProperty("corners_side_margin", std::to_string(corners_a));
}

// The same on virtual-tnc's machine itself (lib/sim in-process, default machine, regenerative
// tool-tip mode on): the program runs to its end, and in every cutting block the tool-tip
// deflection stays near the forced one, |q| <= 2.5 · |F_xy|/k (chatter grows it to more than 5×,
// docs/virtual-tnc.md; corners_depth_steps.nc reaches 3.7× in its 4 mm slot and then stalls).
TEST(PartsStability, AfcStepsRunsOnTheVirtualMachineWithoutChatter) {
  constexpr double kForcedDeflectionFactor = 2.5;
  const std::string dir = std::string(DRIVECAL_SOURCE_DIR) + "/datasets/";
  const nlohmann::json job = {{"stock_mm", {0, 0, -30, 100, 60, 0}},
                              {"material", "Al7075-T6"},
                              {"materials_file", dir + "materials/materials.json"},
                              {"tools_file", dir + "tools/tools.json"}};
  const sim::MachineDefinition d = sim::default_machine();
  sim::Machine m(d);
  m.set_up_job(sim::cutting_job_from_json(job, "afc_steps job", "/"));
  std::ifstream in(dir + "parts/afc_steps.nc");
  std::stringstream text;
  text << in.rdbuf();
  m.load_program(nc::parse_program(text.str(), "afc_steps.nc", m.setpoint_mm()));
  m.cycle_start();
  struct Block {
    double force_N = 0.0;
    double deflection_m = 0.0;
  };
  std::map<long, Block> blocks;
  while (m.time_s() < 60.0 && m.signals().program_state == sim::ProgramState::kRunning) {
    m.step();
    const sim::CuttingSignals& c = m.signals().cutting;
    Block& b = blocks[m.signals().block_number];
    b.force_N =
        std::max(b.force_N, std::hypot(c.force_on_workpiece_N[0], c.force_on_workpiece_N[1]));
    b.deflection_m = std::max(b.deflection_m,
                              std::hypot(c.tool_tip_deflection_m[0], c.tool_tip_deflection_m[1]));
  }
  EXPECT_EQ(m.signals().program_state, sim::ProgramState::kFinished) << m.cutting_error();
  EXPECT_FALSE(m.signals().cutting.chatter);
  const double k = d.cutting.tool_tip.x.stiffness_N_per_m;
  int cutting_blocks = 0;
  for (const auto& [number, b] : blocks) {
    if (b.force_N < 50.0) continue;
    ++cutting_blocks;
    std::printf("afc_steps.nc N%ld: peak |F_xy| %.0f N, peak |q| %.2f um, |q|/(|F|/k) %.2f\n",
                number, b.force_N, 1e6 * b.deflection_m, b.deflection_m / (b.force_N / k));
    EXPECT_LE(b.deflection_m, kForcedDeflectionFactor * b.force_N / k) << "N" << number;
  }
  EXPECT_GE(cutting_blocks, 8);
}

}  // namespace
}  // namespace drivecal::afc
