#include "drivecal/cutting/material.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::cutting {
namespace {

using ::testing::HasSubstr;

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
  "format": "drivecal-materials", "version": 1,
  "materials": [
    {"name": "Al7075-T6", "description": "aluminium", "source": "Altintas 2012, ch. 2",
     "Ktc_N_per_mm2": 796, "Krc_N_per_mm2": 168, "Kac_N_per_mm2": 222,
     "Kte_N_per_mm": 26.8, "Kre_N_per_mm": 27.9, "Kae_N_per_mm": 2.4},
    {"name": "Steel", "source": "estimate",
     "Ktc_N_per_mm2": 2000, "Krc_N_per_mm2": 700, "Kac_N_per_mm2": 500,
     "Kte_N_per_mm": 50, "Kre_N_per_mm": 60, "Kae_N_per_mm": 5}
  ]
})";

TEST(MaterialTable, ReadsNPerMm2AndNPerMmIntoSi) {
  const MaterialTable table = material_table_from_json(parse_json(kTable, "m.json"), "m.json");
  ASSERT_EQ(table.materials.size(), 2u);
  const CuttingCoefficients& k = table.find("Al7075-T6", "test").coefficients;
  EXPECT_DOUBLE_EQ(k.Ktc_N_per_m2, 796e6);
  EXPECT_DOUBLE_EQ(k.Krc_N_per_m2, 168e6);
  EXPECT_DOUBLE_EQ(k.Kac_N_per_m2, 222e6);
  EXPECT_DOUBLE_EQ(k.Kte_N_per_m, 26.8e3);
  EXPECT_DOUBLE_EQ(k.Kre_N_per_m, 27.9e3);
  EXPECT_DOUBLE_EQ(k.Kae_N_per_m, 2.4e3);
  EXPECT_EQ(table.materials[0].source, "Altintas 2012, ch. 2");
  EXPECT_EQ(table.materials[1].description, "");
}

TEST(MaterialTable, FindIgnoresCaseAndListsKnownNamesWhenAbsent) {
  const MaterialTable table = material_table_from_json(parse_json(kTable, "m.json"), "m.json");
  EXPECT_EQ(&table.find("al7075-t6", "x"), &table.materials[0]);
  const std::string message = input_error([&] { table.find("Ti6Al4V", "--material"); });
  EXPECT_THAT(message, HasSubstr("Ti6Al4V"));
  EXPECT_THAT(message, HasSubstr("--material"));
  EXPECT_THAT(message, HasSubstr("Al7075-T6, Steel"));
}

TEST(MaterialTable, WritesWhatItReads) {
  const MaterialTable table = material_table_from_json(parse_json(kTable, "m.json"), "m.json");
  const MaterialTable again = material_table_from_json(to_json(table), "written");
  ASSERT_EQ(again.materials.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const Material& a = table.materials[i];
    const Material& b = again.materials[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.description, b.description);
    EXPECT_EQ(a.source, b.source);
    EXPECT_NEAR(a.coefficients.Ktc_N_per_m2, b.coefficients.Ktc_N_per_m2, 1e-6);
    EXPECT_NEAR(a.coefficients.Krc_N_per_m2, b.coefficients.Krc_N_per_m2, 1e-6);
    EXPECT_NEAR(a.coefficients.Kac_N_per_m2, b.coefficients.Kac_N_per_m2, 1e-6);
    EXPECT_NEAR(a.coefficients.Kte_N_per_m, b.coefficients.Kte_N_per_m, 1e-9);
    EXPECT_NEAR(a.coefficients.Kre_N_per_m, b.coefficients.Kre_N_per_m, 1e-9);
    EXPECT_NEAR(a.coefficients.Kae_N_per_m, b.coefficients.Kae_N_per_m, 1e-9);
  }
}

TEST(CuttingCoefficients, ValidateNamesTheViolatedField) {
  CuttingCoefficients k;
  k.Ktc_N_per_m2 = 796e6;
  EXPECT_NO_THROW(k.validate("m"));
  k.Ktc_N_per_m2 = 0.0;
  EXPECT_THAT(input_error([&] { k.validate("m"); }), HasSubstr("m.Ktc_N_per_m2"));
  k.Ktc_N_per_m2 = 796e6;
  k.Kre_N_per_m = std::nan("");
  EXPECT_THAT(input_error([&] { k.validate("m"); }), HasSubstr("m.Kre_N_per_m"));
  k.Kre_N_per_m = 0.0;
  k.Kte_N_per_m = -1.0;
  EXPECT_THAT(input_error([&] { k.validate("m"); }), HasSubstr("m.Kte_N_per_m"));
}

struct BadTable {
  const char* replace;
  const char* with;
  const char* field;
};

class MaterialTableErrors : public ::testing::TestWithParam<BadTable> {};

TEST_P(MaterialTableErrors, NameTheSourceAndField) {
  std::string text = kTable;
  const BadTable& bad = GetParam();
  const auto at = text.find(bad.replace);
  ASSERT_NE(at, std::string::npos) << bad.replace;
  text.replace(at, std::string(bad.replace).size(), bad.with);
  const std::string message = input_error(
      [&] { material_table_from_json(parse_json(text, "materials.json"), "materials.json"); });
  EXPECT_THAT(message, HasSubstr("materials.json"));
  EXPECT_THAT(message, HasSubstr(bad.field));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MaterialTableErrors,
    ::testing::Values(
        BadTable{"\"drivecal-materials\"", "\"drivecal-tools\"", "format"},
        BadTable{"\"Ktc_N_per_mm2\": 796,", "", "materials[0].Ktc_N_per_mm2"},
        BadTable{"\"Ktc_N_per_mm2\": 2000", "\"Ktc_N_per_mm2\": -2000",
                 "materials[1].Ktc_N_per_mm2"},
        BadTable{"\"Kte_N_per_mm\": 50", "\"Kte_N_per_mm\": -5", "materials[1].Kte_N_per_mm"},
        BadTable{"\"Kae_N_per_mm\": 2.4", "\"Kae_N_per_mm\": 2e9", "materials[0].Kae_N_per_mm"},
        BadTable{"\"source\": \"estimate\",", "", "materials[1].source"},
        BadTable{"\"name\": \"Steel\"", "\"name\": \"AL7075-t6\"", "materials[1].name"},
        BadTable{"\"name\": \"Steel\"", "\"name\": \"mild steel\"", "materials[1].name"},
        BadTable{"\"Kre_N_per_mm\": 60", "\"Kre_N_per_mm\": 60, \"Kre\": 60", "materials[1].Kre"},
        BadTable{"\"Krc_N_per_mm2\": 168", "\"Krc_N_per_mm2\": \"168\"",
                 "materials[0].Krc_N_per_mm2"}));

TEST(MaterialTable, ShippedTableParsesAndCitesEverySet) {
  const MaterialTable table =
      read_material_table(DRIVECAL_SOURCE_DIR "/datasets/materials/materials.json");
  ASSERT_GE(table.materials.size(), 5u);
  const CuttingCoefficients& k = table.find("Al7075-T6", "test").coefficients;
  // Altintas' identified set for Al7075-T6.
  EXPECT_DOUBLE_EQ(k.Ktc_N_per_m2, 796e6);
  EXPECT_DOUBLE_EQ(k.Krc_N_per_m2, 168e6);
  EXPECT_DOUBLE_EQ(k.Kac_N_per_m2, 222e6);
  EXPECT_DOUBLE_EQ(k.Kte_N_per_m, 26.8e3);
  EXPECT_DOUBLE_EQ(k.Kre_N_per_m, 27.9e3);
  EXPECT_DOUBLE_EQ(k.Kae_N_per_m, 2.4e3);
  for (const Material& m : table.materials) {
    EXPECT_FALSE(m.source.empty()) << m.name;
    // An estimate says so where the user reads it.
    if (m.source.find("estimate") != std::string::npos) {
      EXPECT_THAT(m.description, HasSubstr("ESTIMATE")) << m.name;
    }
  }
  for (const char* name : {"Al6061-T6", "AISI1045", "Ti6Al4V", "GJL-250"}) {
    EXPECT_NO_THROW(table.find(name, "test"));
  }
}

}  // namespace
}  // namespace drivecal::cutting
