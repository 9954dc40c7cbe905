// Bad inputs of the virtual machining model give clear errors (issue 4 §4): unknown tool, a
// tool call other than the simulated tool, a malformed program, zero or missing feed, the
// spindle stopped or reversed while cutting, a rapid into material, the tool below the stock
// bottom, a program that never meets the stock, invalid options.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivecal/core/error.hpp"
#include "machining_fixture.hpp"

namespace drivecal::machining {
namespace {

using ::testing::HasSubstr;

// A short slot with the D12 tool (T4) through a 40 × 30 × 20 mm stock; `body` replaces the
// cutting part.
std::string slot_program(const std::string& body, const std::string& spindle = "S3000 M3") {
  return "N10 G17 G90 G71\nN20 T4 M6\nN30 " + spindle + "\nN40 G0 X-10 Y15 Z5\nN50 G0 Z-3\n" +
         body + "N90 G0 Z10\nN100 M30\n";
}

workpiece::Stock small_stock() {
  workpiece::Stock s;
  s.min_m = {0.0, 0.0, -20e-3};
  s.max_m = {40e-3, 30e-3, 0.0};
  return s;
}

SimulationResult run(const std::string& text, int tool = 4,
                     const workpiece::Stock& stock = small_stock()) {
  const nc::Program program = nc::parse_program(text, "bad.nc");
  MachiningOptions options;
  options.resolution_m = 0.5e-3;
  return simulate(program, text, testing::shipped_tools(), tool,
                  testing::shipped_materials().find("Al7075-T6", "test"), stock, options);
}

// The InputError of `f`, or a failure.
template <class F>
InputError input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("none");
}

TEST(VirtualErrors, AGoodSlotSimulates) {
  const auto r = run(slot_program("N60 G1 X50 F600\n"));
  EXPECT_NEAR(r.summary.removed_volume_m3, 40e-3 * 12e-3 * 3e-3, 0.03 * 40e-3 * 12e-3 * 3e-3);
}

TEST(VirtualErrors, UnknownToolListsTheTable) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50 F600\n"), 99); });
  EXPECT_THAT(e.what(), HasSubstr("99"));
}

TEST(VirtualErrors, AToolCallOtherThanTheSimulatedToolPointsAtTheTWord) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50 F600\n"), 2); });
  EXPECT_EQ(e.where(), "bad.nc:2:5");
  EXPECT_THAT(e.what_part(), HasSubstr("T4"));
  EXPECT_THAT(e.hint(), HasSubstr("--tool 4"));
}

TEST(VirtualErrors, AMalformedProgramGivesFileLineAndColumn) {
  const auto e = input_error([] { run(slot_program("N60 G1 X5Q0 F600\n")); });
  EXPECT_THAT(e.where(), HasSubstr("bad.nc:6:"));
}

TEST(VirtualErrors, ZeroFeedIsRejected) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50 F0\n")); });
  EXPECT_THAT(e.where(), HasSubstr("bad.nc:6:"));
}

TEST(VirtualErrors, NoFeedBeforeTheFirstCutIsRejected) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50\n")); });
  EXPECT_THAT(e.where(), HasSubstr("bad.nc:6:"));
}

TEST(VirtualErrors, CuttingWithTheSpindleStoppedNamesTheBlock) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50 F600\n", "S3000")); });
  EXPECT_EQ(e.where(), "bad.nc:6");
  EXPECT_THAT(e.what_part(), HasSubstr("spindle stopped"));
  EXPECT_THAT(e.what_part(), HasSubstr("N60"));
}

TEST(VirtualErrors, SpindleStoppedInTheMiddleOfTheCutIsAnError) {
  const auto e = input_error([] { run(slot_program("N60 G1 X20 F600\nN70 M5\nN80 G1 X50\n")); });
  EXPECT_EQ(e.where(), "bad.nc:8");
  EXPECT_THAT(e.what_part(), HasSubstr("N80"));
}

TEST(VirtualErrors, CuttingWithM4IsAnError) {
  const auto e = input_error([] { run(slot_program("N60 G1 X50 F600\n", "S3000 M4")); });
  EXPECT_THAT(e.what_part(), HasSubstr("M4"));
}

TEST(VirtualErrors, ARapidIntoMaterialIsAnError) {
  const auto e = input_error([] { run(slot_program("N60 G0 X50\n")); });
  EXPECT_EQ(e.where(), "bad.nc:6");
  EXPECT_THAT(e.what_part(), HasSubstr("rapid"));
}

TEST(VirtualErrors, CuttingBelowTheStockBottomNamesTheBlock) {
  const auto e = input_error([] { run(slot_program("N60 G1 X20 F600\nN70 G1 Z-25\n")); });
  EXPECT_EQ(e.where(), "bad.nc:7");
  EXPECT_THAT(e.what_part(), HasSubstr("N70"));
}

TEST(VirtualErrors, AProgramThatNeverMeetsTheStockIsAnError) {
  workpiece::Stock far = small_stock();
  far.min_m.x() += 1.0;
  far.max_m.x() += 1.0;
  const auto e = input_error([&] { run(slot_program("N60 G1 X50 F600\n"), 4, far); });
  EXPECT_THAT(e.what_part(), HasSubstr("never meets the stock"));
  EXPECT_THAT(e.hint(), HasSubstr("--stock"));
}

TEST(VirtualErrors, InvalidOptionsNameTheField) {
  const std::string text = slot_program("N60 G1 X50 F600\n");
  const nc::Program program = nc::parse_program(text, "bad.nc");
  for (const auto& [name, change] :
       std::vector<std::pair<std::string, void (*)(MachiningOptions&)>>{
           {"resolution_m", [](MachiningOptions& o) { o.resolution_m = 0.0; }},
           {"axial_slices", [](MachiningOptions& o) { o.axial_slices = 65; }},
           {"samples_per_tooth", [](MachiningOptions& o) { o.samples_per_tooth = 2; }},
           {"state_period_s", [](MachiningOptions& o) { o.state_period_s = -1.0; }}}) {
    MachiningOptions options;
    change(options);
    const auto e = input_error([&] {
      simulate(program, text, testing::shipped_tools(), 4,
               testing::shipped_materials().find("Al7075-T6", "t"), small_stock(), options);
    });
    EXPECT_THAT(e.what(), HasSubstr(name));
  }
}

}  // namespace
}  // namespace drivecal::machining
