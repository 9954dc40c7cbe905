#include "drivecal/cutting/tool.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::cutting {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kTight = 1e-12;

Tool flat_d20() {
  Tool t;
  t.id = 1;
  t.name = "D20 Z4";
  t.diameter_m = 0.020;
  t.flutes = 4;
  t.helix_angle_rad = 30.0 * kPi / 180.0;
  t.flute_length_m = 0.038;
  return t;
}

Tool bull_d16_r2() {
  Tool t;
  t.id = 3;
  t.shape = ToolShape::kBullNoseEndMill;
  t.diameter_m = 0.016;
  t.corner_radius_m = 0.002;
  t.flutes = 4;
  t.helix_angle_rad = 35.0 * kPi / 180.0;
  t.flute_length_m = 0.032;
  return t;
}

// The message of the InputError that `f` throws ("" when it throws none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTable = R"({
  "format": "drivecal-tools", "version": 1,
  "tools": [
    {"id": 1, "name": "D20", "type": "flat", "diameter_mm": 20, "flutes": 4, "helix_deg": 30,
     "flute_length_mm": 38},
    {"id": 3, "name": "D16 r2", "type": "bull-nose", "diameter_mm": 16, "corner_radius_mm": 2,
     "flutes": 4, "helix_deg": 35, "flute_length_mm": 32, "runout_um": 12,
     "runout_angle_deg": 45}
  ]
})";

TEST(Tool, FlatEndMillHasConstantRadiusAndRightAngleKappa) {
  const Tool t = flat_d20();
  for (double z : {0.0, 0.001, 0.02, 0.038}) {
    EXPECT_DOUBLE_EQ(t.radius_at_m(z), 0.010);
    EXPECT_DOUBLE_EQ(t.kappa_at_rad(z), kPi / 2);
  }
}

TEST(Tool, BullNoseCornerFollowsTheTorus) {
  const Tool t = bull_d16_r2();
  const double R = 0.008, rc = 0.002;
  EXPECT_NEAR(t.radius_at_m(0.0), R - rc, kTight);
  EXPECT_NEAR(t.kappa_at_rad(0.0), 0.0, kTight);
  // κ = 45° where the corner's normal points down at 45°: z = r_c (1 − cos 45°).
  const double z45 = rc * (1.0 - std::cos(kPi / 4));
  EXPECT_NEAR(t.kappa_at_rad(z45), kPi / 4, 1e-9);
  EXPECT_NEAR(t.radius_at_m(z45), R - rc + rc * std::sin(kPi / 4), kTight);
  EXPECT_NEAR(t.radius_at_m(rc), R, kTight);
  EXPECT_NEAR(t.kappa_at_rad(rc), kPi / 2, kTight);
  EXPECT_NEAR(t.radius_at_m(0.01), R, kTight);
  EXPECT_NEAR(t.kappa_at_rad(0.01), kPi / 2, kTight);
  // Radius grows monotonically on the corner.
  double last = 0.0;
  for (int i = 0; i <= 20; ++i) {
    const double r = t.radius_at_m(rc * i / 20.0);
    EXPECT_GE(r, last);
    last = r;
  }
}

TEST(Tool, ValidateAcceptsCatalogueTools) {
  EXPECT_NO_THROW(flat_d20().validate("t"));
  EXPECT_NO_THROW(bull_d16_r2().validate("t"));
}

TEST(Tool, ValidateNamesTheViolatedField) {
  Tool t = flat_d20();
  t.corner_radius_m = 0.001;
  EXPECT_THAT(input_error([&] { t.validate("tool T1"); }), HasSubstr("tool T1.corner_radius_m"));
  t = bull_d16_r2();
  t.corner_radius_m = 0.008;  // = D/2: that is a ball, not a bull-nose
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.corner_radius_m"));
  t = flat_d20();
  t.flutes = 17;
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.flutes"));
  t = flat_d20();
  t.helix_angle_rad = kPi / 3;
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.helix_angle_rad"));
  t = flat_d20();
  t.diameter_m = std::nan("");
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.diameter_m"));
  t = flat_d20();
  t.runout_m = -1e-6;
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.runout_m"));
  t = flat_d20();
  t.id = 0;
  EXPECT_THAT(input_error([&] { t.validate("x"); }), HasSubstr("x.id"));
}

TEST(ToolTable, ReadsMillimetresAndDegreesIntoSi) {
  const ToolTable table = tool_table_from_json(parse_json(kTable, "t.json"), "t.json");
  ASSERT_EQ(table.tools.size(), 2u);
  const Tool& t3 = table.find(3, "test");
  EXPECT_EQ(t3.shape, ToolShape::kBullNoseEndMill);
  EXPECT_DOUBLE_EQ(t3.diameter_m, 0.016);
  EXPECT_DOUBLE_EQ(t3.corner_radius_m, 0.002);
  EXPECT_DOUBLE_EQ(t3.helix_angle_rad, 35.0 * kPi / 180.0);
  EXPECT_DOUBLE_EQ(t3.runout_m, 12e-6);
  EXPECT_DOUBLE_EQ(t3.runout_angle_rad, kPi / 4);
  const Tool& t1 = table.find(1, "test");
  EXPECT_EQ(t1.shape, ToolShape::kFlatEndMill);
  EXPECT_EQ(t1.corner_radius_m, 0.0);
  EXPECT_EQ(t1.runout_m, 0.0);
}

TEST(ToolTable, WritesWhatItReads) {
  const ToolTable table = tool_table_from_json(parse_json(kTable, "t.json"), "t.json");
  const nlohmann::json written = to_json(table);
  const ToolTable again = tool_table_from_json(written, "written");
  ASSERT_EQ(again.tools.size(), table.tools.size());
  for (std::size_t i = 0; i < table.tools.size(); ++i) {
    const Tool& a = table.tools[i];
    const Tool& b = again.tools[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.shape, b.shape);
    EXPECT_EQ(a.flutes, b.flutes);
    EXPECT_NEAR(a.diameter_m, b.diameter_m, kTight);
    EXPECT_NEAR(a.corner_radius_m, b.corner_radius_m, kTight);
    EXPECT_NEAR(a.helix_angle_rad, b.helix_angle_rad, kTight);
    EXPECT_NEAR(a.flute_length_m, b.flute_length_m, kTight);
    EXPECT_NEAR(a.runout_m, b.runout_m, kTight);
    EXPECT_NEAR(a.runout_angle_rad, b.runout_angle_rad, kTight);
  }
  EXPECT_FALSE(written["tools"][0].contains("runout_um"));  // optional fields stay optional
}

TEST(ToolTable, FindListsTheKnownToolsWhenAbsent) {
  const ToolTable table = tool_table_from_json(parse_json(kTable, "t.json"), "t.json");
  const std::string message = input_error([&] { table.find(7, "--tool"); });
  EXPECT_THAT(message, HasSubstr("T7"));
  EXPECT_THAT(message, HasSubstr("--tool"));
  EXPECT_THAT(message, HasSubstr("T1, T3"));
}

// Each malformed table and the field path its error must name.
struct BadTable {
  const char* replace;  // text of kTable to replace
  const char* with;
  const char* field;
};

class ToolTableErrors : public ::testing::TestWithParam<BadTable> {};

TEST_P(ToolTableErrors, NameTheSourceAndField) {
  std::string text = kTable;
  const BadTable& bad = GetParam();
  const auto at = text.find(bad.replace);
  ASSERT_NE(at, std::string::npos) << bad.replace;
  text.replace(at, std::string(bad.replace).size(), bad.with);
  const std::string message =
      input_error([&] { tool_table_from_json(parse_json(text, "tools.json"), "tools.json"); });
  EXPECT_THAT(message, HasSubstr("tools.json"));
  EXPECT_THAT(message, HasSubstr(bad.field));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ToolTableErrors,
    ::testing::Values(
        BadTable{"\"drivecal-tools\"", "\"drivecal-materials\"", "format"},
        BadTable{"\"version\": 1", "\"version\": 2", "version"},
        BadTable{"\"diameter_mm\": 20,", "", "tools[0].diameter_mm"},
        BadTable{"\"diameter_mm\": 16", "\"diameter_mm\": -16", "tools[1].diameter_mm"},
        BadTable{"\"type\": \"flat\"", "\"type\": \"ball\"", "tools[0].type"},
        BadTable{"\"corner_radius_mm\": 2", "\"corner_radius_mm\": 8", "tools[1].corner_radius_mm"},
        BadTable{"\"corner_radius_mm\": 2,", "", "tools[1].corner_radius_mm"},
        BadTable{"\"flutes\": 4, \"helix_deg\": 30", "\"flutes\": 0, \"helix_deg\": 30",
                 "tools[0].flutes"},
        BadTable{"\"helix_deg\": 35", "\"helix_deg\": 75", "tools[1].helix_deg"},
        BadTable{"\"runout_um\": 12", "\"runout_um\": \"12\"", "tools[1].runout_um"},
        BadTable{"\"id\": 3", "\"id\": 1", "tools[1].id"},
        BadTable{"\"helix_deg\": 30,", "\"helix_deg\": 30, \"helixdeg\": 30,", "tools[0].helixdeg"},
        BadTable{"\"flute_length_mm\": 32", "\"flute_length_mm\": 1.5",
                 "tools[1].flute_length_mm"}));

TEST(ToolTable, ShippedTableParsesWithTheSeedPaperTool) {
  const ToolTable table = read_tool_table(DRIVECAL_SOURCE_DIR "/datasets/tools/tools.json");
  ASSERT_GE(table.tools.size(), 4u);
  const Tool& t1 = table.find(1, "test");  // seed paper Fig. 3: D20, 4 flutes, 30° helix
  EXPECT_DOUBLE_EQ(t1.diameter_m, 0.020);
  EXPECT_EQ(t1.flutes, 4);
  EXPECT_NEAR(t1.helix_angle_rad, kPi / 6, kTight);
  bool straight = false, bull = false;
  for (const Tool& t : table.tools) {
    EXPECT_NO_THROW(t.validate("shipped"));
    straight = straight || t.helix_angle_rad == 0.0;
    bull = bull || t.shape == ToolShape::kBullNoseEndMill;
  }
  EXPECT_TRUE(straight);
  EXPECT_TRUE(bull);
}

TEST(ToolTable, MissingFileIsAnIoError) {
  EXPECT_THROW(read_tool_table("/nonexistent/tools.json"), IoError);
}

}  // namespace
}  // namespace drivecal::cutting
