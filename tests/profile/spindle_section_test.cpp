// The optional `spindle` extension of the profile (docs/profile-format.md, "Spindle"): read,
// written, validated with errors that name the field, and absent from profiles that lack it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/profile/profile_io.hpp"

namespace drivecal::profile {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json example_with_spindle() {
  json doc = read_json_file(std::string(DRIVECAL_SOURCE_DIR) +
                            "/tests/profile/data/contract_example.json");
  doc["spindle"] = {{"torque_constant_Nm_per_A", 0.3},
                    {"inertia_kgm2", 0.012},
                    {"friction",
                     {{"coulomb_Nm", 0.25},
                      {"static_Nm", 0.3},
                      {"stribeck_velocity_rad_s", 5.0},
                      {"viscous_Nms_per_rad", 0.0008},
                      {"sigma0_Nm_per_rad", 2000.0},
                      {"sigma1_Nms_per_rad", 0.5}}}};
  return doc;
}

std::string error_of(const json& doc, const ReadOptions& options = {}) {
  try {
    profile_from_json(doc, "p.json", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SpindleSection, IsReadWithEveryField) {
  const Profile p = profile_from_json(example_with_spindle(), "p.json");
  ASSERT_TRUE(p.spindle.has_value());
  EXPECT_EQ(p.spindle->torque_constant_Nm_per_A, 0.3);
  ASSERT_TRUE(p.spindle->inertia_kgm2.has_value());
  EXPECT_EQ(*p.spindle->inertia_kgm2, 0.012);
  ASSERT_TRUE(p.spindle->friction.has_value());
  EXPECT_EQ(p.spindle->friction->coulomb_Nm, 0.25);
  EXPECT_EQ(p.spindle->friction->sigma1_Nms_per_rad, 0.5);
}

TEST(SpindleSection, IsAbsentFromTheContractExampleAndNotWrittenThen) {
  json doc = example_with_spindle();
  doc.erase("spindle");
  const Profile p = profile_from_json(doc, "p.json");
  EXPECT_FALSE(p.spindle.has_value());
  EXPECT_FALSE(profile_to_json(p).contains("spindle"));
}

TEST(SpindleSection, OnlyTheTorqueConstantIsRequired) {
  json doc = example_with_spindle();
  doc["spindle"].erase("inertia_kgm2");
  doc["spindle"].erase("friction");
  const Profile p = profile_from_json(doc, "p.json");
  ASSERT_TRUE(p.spindle.has_value());
  EXPECT_FALSE(p.spindle->inertia_kgm2.has_value());
  EXPECT_FALSE(p.spindle->friction.has_value());
  doc["spindle"].erase("torque_constant_Nm_per_A");
  EXPECT_THAT(error_of(doc), HasSubstr("field 'spindle.torque_constant_Nm_per_A'"));
}

TEST(SpindleSection, RoundTripsBitExactAndStrictModeAcceptsIt) {
  const Profile p = profile_from_json(example_with_spindle(), "p.json");
  const std::string text = profile_to_text(p);
  ReadOptions strict;
  strict.reject_unknown_fields = true;
  const Profile back = parse_profile(text, "back.json", strict);
  ASSERT_TRUE(back.spindle.has_value());
  EXPECT_EQ(back.spindle->torque_constant_Nm_per_A, 0.3);
  EXPECT_EQ(*back.spindle->inertia_kgm2, 0.012);
  EXPECT_EQ(back.spindle->friction->viscous_Nms_per_rad, 0.0008);
  EXPECT_EQ(profile_to_text(back), text);
  // Written after the axes.
  const nlohmann::ordered_json doc = profile_to_json(back);
  std::vector<std::string> top;
  for (const auto& item : doc.items()) top.push_back(item.key());
  EXPECT_THAT(
      top, ::testing::ElementsAre("format", "format_version", "sample_rate_hz", "axes", "spindle"));
}

TEST(SpindleSection, NamesTheFieldOfAValueOutOfRange) {
  json doc = example_with_spindle();
  doc["spindle"]["torque_constant_Nm_per_A"] = 0.0;
  EXPECT_THAT(error_of(doc), HasSubstr("field 'spindle.torque_constant_Nm_per_A'"));
  doc = example_with_spindle();
  doc["spindle"]["inertia_kgm2"] = -1.0;
  EXPECT_THAT(error_of(doc), HasSubstr("field 'spindle.inertia_kgm2'"));
  doc = example_with_spindle();
  doc["spindle"]["friction"]["static_Nm"] = 0.1;  // below the Coulomb level
  EXPECT_THAT(error_of(doc), HasSubstr("spindle.friction"));
  doc = example_with_spindle();
  doc["spindle"]["friction"].erase("sigma0_Nm_per_rad");
  EXPECT_THAT(error_of(doc), HasSubstr("field 'spindle.friction.sigma0_Nm_per_rad'"));
  doc = example_with_spindle();
  doc["spindle"]["gear_ratio"] = 2.0;
  EXPECT_EQ(error_of(doc), "");
  ReadOptions strict;
  strict.reject_unknown_fields = true;
  EXPECT_THAT(error_of(doc, strict), HasSubstr("field 'spindle.gear_ratio'"));
}

}  // namespace
}  // namespace drivecal::profile
