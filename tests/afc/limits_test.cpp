// The limits table (docs/afc-limits.md): the shipped example, defaults, and errors that name the
// field.
#include <gtest/gtest.h>

#include <string>

#include "drivecal/afc/limits_io.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::afc {
namespace {

const std::string kExample =
    std::string(DRIVECAL_SOURCE_DIR) + "/datasets/limits/default-limits.json";

std::string error_of(const std::string& text) {
  try {
    (void)parse_limits(text, "L.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string with_tool(const std::string& row) {
  return R"({"format": "drivecal-limits", "version": 1, "tools": [)" + row + "]}";
}

TEST(Limits, ReadsTheShippedExampleForTheShippedTools) {
  const LimitsTable table = read_limits_file(kExample);
  for (int t = 1; t <= 5; ++t) EXPECT_TRUE(table.lists(t)) << "T" << t;
  const ToolLimits t3 = table.for_tool(3);
  EXPECT_EQ(t3.tool, 3);
  EXPECT_GT(t3.max_override, t3.min_override);
  EXPECT_GT(t3.min_override, t3.stop_floor_override);
}

TEST(Limits, GivesTheDefaultsForAToolNotListed) {
  const LimitsTable table = parse_limits(
      R"({"format": "drivecal-limits", "version": 1,
          "defaults": {"min_override_percent": 40, "reference_virtual_percent": 90},
          "tools": [{"tool": 1, "quantity": "spindle_torque", "reference_Nm": 12.5}]})",
      "L.json");
  const ToolLimits t7 = table.for_tool(7);
  EXPECT_FALSE(table.lists(7));
  EXPECT_EQ(t7.tool, 7);
  EXPECT_DOUBLE_EQ(t7.min_override, 0.4);
  EXPECT_EQ(t7.reference_kind, ReferenceKind::kVirtualFraction);
  EXPECT_DOUBLE_EQ(t7.resolved_reference(500.0), 450.0);
  const ToolLimits t1 = table.for_tool(1);
  EXPECT_EQ(t1.quantity, ControlledQuantity::kSpindleTorque);
  EXPECT_DOUBLE_EQ(t1.resolved_reference(500.0), 12.5);
  EXPECT_DOUBLE_EQ(t1.min_override, 0.4);  // inherited from the file's defaults
}

TEST(Limits, WritesAndReadsBackTheSameTable) {
  const LimitsTable table = read_limits_file(kExample);
  const LimitsTable again = parse_limits(limits_to_text(table), "written");
  ASSERT_EQ(again.tools.size(), table.tools.size());
  for (std::size_t i = 0; i < table.tools.size(); ++i) {
    EXPECT_EQ(again.tools[i].tool, table.tools[i].tool);
    EXPECT_EQ(again.tools[i].quantity, table.tools[i].quantity);
    EXPECT_NEAR(again.tools[i].reference, table.tools[i].reference, 1e-12);
    EXPECT_NEAR(again.tools[i].min_override, table.tools[i].min_override, 1e-12);
    EXPECT_EQ(again.tools[i].overload_reaction, table.tools[i].overload_reaction);
    EXPECT_EQ(again.tools[i].breakage_reaction, table.tools[i].breakage_reaction);
  }
}

TEST(Limits, RejectsAMinimumAboveTheMaximumNamingTheRowField) {
  const std::string e = error_of(with_tool(R"({"tool": 2}, {"tool": 3, "min_override_percent": 130,
                             "max_override_percent": 120})"));
  EXPECT_NE(e.find("tools[1].min_override_percent"), std::string::npos) << e;
}

TEST(Limits, RejectsAStopFloorAtTheMinimum) {
  const std::string e =
      error_of(with_tool(R"({"tool": 3, "min_override_percent": 30, "stop_floor_percent": 30})"));
  EXPECT_NE(e.find("tools[0].stop_floor_percent"), std::string::npos) << e;
}

TEST(Limits, RejectsAnUnknownReactionWord) {
  const std::string e = error_of(with_tool(R"({"tool": 3, "overload_reaction": "retract"})"));
  EXPECT_NE(e.find("tools[0].overload_reaction"), std::string::npos) << e;
}

TEST(Limits, RejectsAForceReferenceForATorqueTool) {
  const std::string e =
      error_of(with_tool(R"({"tool": 3, "quantity": "spindle_torque", "reference_N": 300})"));
  EXPECT_NE(e.find("tools[0].reference_N"), std::string::npos) << e;
}

TEST(Limits, RejectsTwoReferences) {
  const std::string e =
      error_of(with_tool(R"({"tool": 3, "reference_N": 300, "reference_virtual_percent": 90})"));
  EXPECT_NE(e.find("tools[0].reference_virtual_percent"), std::string::npos) << e;
}

TEST(Limits, RejectsAToolListedTwice) {
  const std::string e = error_of(with_tool(R"({"tool": 3}, {"tool": 3})"));
  EXPECT_NE(e.find("tools[1].tool"), std::string::npos) << e;
}

TEST(Limits, RejectsAMisspeltField) {
  const std::string e = error_of(with_tool(R"({"tool": 3, "max_overide_percent": 120})"));
  EXPECT_NE(e.find("tools[0].max_overide_percent"), std::string::npos) << e;
}

TEST(Limits, RejectsABreakageWithoutReaction) {
  const std::string e = error_of(
      R"({"format": "drivecal-limits", "version": 1, "defaults": {"breakage_reaction": "none"},
          "tools": []})");
  EXPECT_NE(e.find("defaults.breakage_reaction"), std::string::npos) << e;
}

TEST(Limits, RejectsAnotherFormatAndVersion) {
  EXPECT_NE(error_of(R"({"format": "drivecal-tools", "version": 1, "tools": []})").find("format"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"format": "drivecal-limits", "version": 2, "tools": []})").find("version"),
            std::string::npos);
}

TEST(Limits, ReportsAMissingFileAsIoError) {
  EXPECT_THROW((void)read_limits_file("/nonexistent/L.json"), IoError);
}

}  // namespace
}  // namespace drivecal::afc
