#include "drivecal/profile/profile_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::profile {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

const std::string kExample =
    std::string(DRIVECAL_SOURCE_DIR) + "/tests/profile/data/contract_example.json";

json example_document() { return read_json_file(kExample); }

// The JSON value at a field path such as "axes.X.modes[0].residue".
json& at_path(json& doc, const std::string& path, std::string* last_key = nullptr,
              json** parent = nullptr) {
  json* node = &doc;
  json* up = nullptr;
  std::string key;
  std::size_t pos = 0;
  while (pos < path.size()) {
    if (path[pos] == '.') ++pos;
    if (path[pos] == '[') {
      const std::size_t end = path.find(']', pos);
      const std::size_t index = std::stoul(path.substr(pos + 1, end - pos - 1));
      up = node;
      node = &(*node)[index];
      key = std::to_string(index);
      pos = end + 1;
    } else {
      const std::size_t end = path.find_first_of(".[", pos);
      key = path.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      up = node;
      node = &(*node)[key];
      pos = end == std::string::npos ? path.size() : end;
    }
  }
  if (last_key) *last_key = key;
  if (parent) *parent = up;
  return *node;
}

void erase_path(json& doc, const std::string& path) {
  std::string key;
  json* parent = nullptr;
  at_path(doc, path, &key, &parent);
  ASSERT_TRUE(parent != nullptr && parent->is_object()) << path;
  ASSERT_EQ(parent->erase(key), 1u) << path;
}

// The error message of reading `doc`, or "" when it reads.
std::string read_error(const json& doc, const ReadOptions& options = {}) {
  try {
    profile_from_json(doc, "profile.json", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A full profile with every optional field set.
Profile full_profile() {
  Profile p = profile_from_json(example_document(), kExample);
  AxisProfile& x = p.axes.at("X");
  x.inertia_std_kgm2 = 4.1e-5;
  x.friction_std = physics::LuGreParameters{0.01, 0.02, 0.1, 1e-4, 800.0, 1.7};
  x.friction_negative = physics::LuGreParameters{0.63, 0.85, 1.4, 0.0021, 5000.0, 3.0};
  x.friction_negative_std = physics::LuGreParameters{0.011, 0.021, 0.11, 1.1e-4, 810.0, 1.8};
  x.load_torque_Nm = 1.556;
  x.load_torque_std_Nm = 0.0036;
  x.modes.push_back({64.1, 0.061, -2.2e4, 13.7});
  x.modes.push_back({175.3, 0.08, 1.0 / 3.0, -0.1});
  x.damped_pairs.push_back({41.1, 1.03, 7.9e4, 391.0});
  x.real_poles.push_back({12.5, -0.75});
  x.direct_term = 1.23456789e-3;
  x.compensator.process_noise_Nm2 = 2.5e-6;
  x.compensator.measurement_noise_Nm2 = 1.44e-4;
  x.validation.uncompensated_bandwidth_hz = 10.2;
  x.validation.noise_rms_gain = 4.2;
  x.provenance = {{"hits", json::array({"accepted", "double hit"})}, {"rms_Nm", 0.012}};
  AxisProfile y = x;
  y.friction_negative.reset();
  y.modes.clear();
  p.axes.emplace("Y", y);
  p.provenance = {{"tool", "drivecal 0.1.0"}, {"input_sha256", "ab12"}, {"date", "2024-05-01"}};
  return p;
}

void expect_same(const physics::LuGreParameters& a, const physics::LuGreParameters& b) {
  EXPECT_EQ(a.coulomb_Nm, b.coulomb_Nm);
  EXPECT_EQ(a.static_Nm, b.static_Nm);
  EXPECT_EQ(a.stribeck_velocity_rad_s, b.stribeck_velocity_rad_s);
  EXPECT_EQ(a.viscous_Nms_per_rad, b.viscous_Nms_per_rad);
  EXPECT_EQ(a.sigma0_Nm_per_rad, b.sigma0_Nm_per_rad);
  EXPECT_EQ(a.sigma1_Nms_per_rad, b.sigma1_Nms_per_rad);
}

void expect_same(const std::optional<physics::LuGreParameters>& a,
                 const std::optional<physics::LuGreParameters>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (a) expect_same(*a, *b);
}

void expect_same(const Profile& a, const Profile& b) {
  EXPECT_EQ(a.sample_rate_hz, b.sample_rate_hz);
  EXPECT_EQ(a.provenance, b.provenance);
  ASSERT_EQ(a.axes.size(), b.axes.size());
  for (const auto& [name, x] : a.axes) {
    SCOPED_TRACE(name);
    const AxisProfile& y = b.axes.at(name);
    EXPECT_EQ(x.torque_constant_Nm_per_A, y.torque_constant_Nm_per_A);
    EXPECT_EQ(x.screw_lead_mm, y.screw_lead_mm);
    EXPECT_EQ(x.efficiency, y.efficiency);
    EXPECT_EQ(x.inertia_kgm2, y.inertia_kgm2);
    EXPECT_EQ(x.inertia_std_kgm2, y.inertia_std_kgm2);
    expect_same(x.friction, y.friction);
    expect_same(x.friction_std, y.friction_std);
    expect_same(x.friction_negative, y.friction_negative);
    expect_same(x.friction_negative_std, y.friction_negative_std);
    EXPECT_EQ(x.load_torque_Nm, y.load_torque_Nm);
    EXPECT_EQ(x.load_torque_std_Nm, y.load_torque_std_Nm);
    ASSERT_EQ(x.modes.size(), y.modes.size());
    for (std::size_t k = 0; k < x.modes.size(); ++k) {
      EXPECT_EQ(x.modes[k].frequency_hz, y.modes[k].frequency_hz);
      EXPECT_EQ(x.modes[k].damping_ratio, y.modes[k].damping_ratio);
      EXPECT_EQ(x.modes[k].residue, y.modes[k].residue);
      EXPECT_EQ(x.modes[k].residue_s, y.modes[k].residue_s);
    }
    ASSERT_EQ(x.damped_pairs.size(), y.damped_pairs.size());
    for (std::size_t k = 0; k < x.damped_pairs.size(); ++k) {
      EXPECT_EQ(x.damped_pairs[k].frequency_hz, y.damped_pairs[k].frequency_hz);
      EXPECT_EQ(x.damped_pairs[k].damping_ratio, y.damped_pairs[k].damping_ratio);
      EXPECT_EQ(x.damped_pairs[k].residue, y.damped_pairs[k].residue);
      EXPECT_EQ(x.damped_pairs[k].residue_s, y.damped_pairs[k].residue_s);
    }
    ASSERT_EQ(x.real_poles.size(), y.real_poles.size());
    for (std::size_t k = 0; k < x.real_poles.size(); ++k) {
      EXPECT_EQ(x.real_poles[k].frequency_hz, y.real_poles[k].frequency_hz);
      EXPECT_EQ(x.real_poles[k].residue, y.real_poles[k].residue);
    }
    EXPECT_EQ(x.direct_term, y.direct_term);
    EXPECT_EQ(x.compensator.sample_time_s, y.compensator.sample_time_s);
    EXPECT_EQ(x.compensator.A, y.compensator.A);
    EXPECT_EQ(x.compensator.B, y.compensator.B);
    EXPECT_EQ(x.compensator.C, y.compensator.C);
    EXPECT_EQ(x.compensator.D, y.compensator.D);
    EXPECT_EQ(x.compensator.process_noise_Nm2, y.compensator.process_noise_Nm2);
    EXPECT_EQ(x.compensator.measurement_noise_Nm2, y.compensator.measurement_noise_Nm2);
    EXPECT_EQ(x.validation.bandwidth_hz, y.validation.bandwidth_hz);
    EXPECT_EQ(x.validation.uncompensated_bandwidth_hz, y.validation.uncompensated_bandwidth_hz);
    EXPECT_EQ(x.validation.noise_rms_gain, y.validation.noise_rms_gain);
    EXPECT_EQ(x.provenance, y.provenance);
  }
}

TEST(ProfileReader, ParsesTheContractExampleDocument) {
  const Profile p = read_profile_file(kExample);
  EXPECT_EQ(p.sample_rate_hz, 10000.0);
  ASSERT_EQ(p.axes.size(), 1u);
  const AxisProfile& x = p.axis("X");
  EXPECT_EQ(x.torque_constant_Nm_per_A, 1.2);
  EXPECT_EQ(x.screw_lead_mm, 10.0);
  EXPECT_EQ(x.efficiency, 0.9);
  EXPECT_EQ(x.inertia_kgm2, 0.004);
  EXPECT_EQ(x.friction.coulomb_Nm, 0.6);
  EXPECT_EQ(x.friction.static_Nm, 0.8);
  EXPECT_EQ(x.friction.stribeck_velocity_rad_s, 1.5);
  EXPECT_EQ(x.friction.viscous_Nms_per_rad, 0.002);
  EXPECT_EQ(x.friction.sigma0_Nm_per_rad, 5000.0);
  EXPECT_EQ(x.friction.sigma1_Nms_per_rad, 3.0);
  ASSERT_EQ(x.modes.size(), 1u);
  EXPECT_EQ(x.modes[0].frequency_hz, 40.2);
  EXPECT_EQ(x.modes[0].damping_ratio, 0.05);
  EXPECT_EQ(x.modes[0].residue, 6.3e4);
  EXPECT_EQ(x.modes[0].residue_s, 0.0);  // absent: the contract's pure form
  EXPECT_EQ(x.direct_term, 0.0);
  EXPECT_EQ(x.compensator.sample_time_s, 1e-4);
  EXPECT_EQ(x.compensator.state_count(), 3);
  EXPECT_EQ(x.compensator.A(1, 0), -0.533664094734);
  EXPECT_EQ(x.compensator.B(2, 0), 0.921275440942);
  EXPECT_EQ(x.compensator.C(0, 2), 1.0);
  EXPECT_EQ(x.compensator.D(0, 0), 0.921275440942);
  EXPECT_FALSE(x.inertia_std_kgm2.has_value());
  EXPECT_FALSE(x.friction_std.has_value());
  EXPECT_FALSE(x.validation.uncompensated_bandwidth_hz.has_value());
  EXPECT_TRUE(x.provenance.empty());
}

TEST(ProfileReader, RoundTripsEveryFieldBitExact) {
  const Profile original = full_profile();
  const std::string text = profile_to_text(original);
  const Profile back = parse_profile(text, "round-trip");
  expect_same(original, back);
  EXPECT_EQ(profile_to_text(back), text);
}

TEST(ProfileReader, RoundTripsThroughAFile) {
  const std::string file = std::string(DRIVECAL_BINARY_DIR) + "/profile_round_trip_" +
                           std::to_string(::getpid()) + ".json";
  const Profile original = full_profile();
  write_profile_file(original, file);
  const Profile back = read_profile_file(file);
  std::filesystem::remove(file);
  expect_same(original, back);
}

TEST(ProfileWriter, WritesTheContractKeysInTheContractOrderPlusExtensions) {
  const nlohmann::ordered_json doc = profile_to_json(full_profile());
  std::vector<std::string> top;
  for (const auto& item : doc.items()) top.push_back(item.key());
  EXPECT_THAT(top, ::testing::ElementsAre("format", "format_version", "sample_rate_hz", "axes",
                                          "provenance"));
  EXPECT_EQ(doc["format"], "drivecal-profile");
  EXPECT_EQ(doc["format_version"], 1);
  std::vector<std::string> axis;
  for (const auto& item : doc["axes"]["X"].items()) axis.push_back(item.key());
  EXPECT_THAT(axis,
              ::testing::ElementsAre("torque_constant_Nm_per_A", "screw_lead_mm", "efficiency",
                                     "inertia_kgm2", "inertia_std_kgm2", "friction", "friction_std",
                                     "friction_negative", "friction_negative_std", "load_torque_Nm",
                                     "load_torque_std_Nm", "modes", "damped_pairs", "real_poles",
                                     "direct_term", "compensator", "validation", "provenance"));
  std::vector<std::string> compensator;
  for (const auto& item : doc["axes"]["X"]["compensator"].items()) {
    compensator.push_back(item.key());
  }
  EXPECT_THAT(compensator, ::testing::ElementsAre("sample_time_s", "A", "B", "C", "D",
                                                  "process_noise_Nm2", "measurement_noise_Nm2"));
  // Matrices are row-major nested arrays.
  EXPECT_EQ(doc["axes"]["X"]["compensator"]["A"].size(), 3u);
  EXPECT_EQ(doc["axes"]["X"]["compensator"]["A"][1].size(), 3u);
  EXPECT_EQ(doc["axes"]["X"]["compensator"]["A"][1][0], -0.533664094734);
  EXPECT_EQ(doc["axes"]["X"]["compensator"]["B"][2][0], 0.921275440942);
}

TEST(ProfileWriter, OmitsAbsentOptionalFields) {
  const Profile p = read_profile_file(kExample);
  const nlohmann::ordered_json doc = profile_to_json(p);
  const auto& x = doc["axes"]["X"];
  for (const char* key :
       {"inertia_std_kgm2", "friction_std", "friction_negative", "friction_negative_std",
        "load_torque_Nm", "load_torque_std_Nm", "damped_pairs", "real_poles", "provenance"}) {
    EXPECT_FALSE(x.contains(key)) << key;
  }
  EXPECT_FALSE(x["validation"].contains("uncompensated_bandwidth_hz"));
  EXPECT_FALSE(doc.contains("provenance"));
}

TEST(ProfileWriter, RefusesToWriteAnInvalidProfileNamingTheField) {
  Profile p = full_profile();
  p.axes.at("X").compensator.B(1, 0) = std::nan("");
  try {
    profile_to_text(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'axes.X.compensator.B[1][0]'"));
    EXPECT_THAT(e.what(), HasSubstr("not finite"));
  }
}

// Every required field of the contract: its absence is an error that names it.
class MissingField : public ::testing::TestWithParam<const char*> {};

TEST_P(MissingField, IsNamedInTheError) {
  json doc = example_document();
  erase_path(doc, GetParam());
  const std::string message = read_error(doc);
  EXPECT_THAT(message, HasSubstr("profile.json: field '" + std::string(GetParam()) + "'"));
  EXPECT_THAT(message, HasSubstr("missing"));
}

INSTANTIATE_TEST_SUITE_P(
    EveryRequiredField, MissingField,
    ::testing::Values(
        "format", "format_version", "sample_rate_hz", "axes", "axes.X.torque_constant_Nm_per_A",
        "axes.X.screw_lead_mm", "axes.X.efficiency", "axes.X.inertia_kgm2", "axes.X.friction",
        "axes.X.friction.coulomb_Nm", "axes.X.friction.static_Nm",
        "axes.X.friction.stribeck_velocity_rad_s", "axes.X.friction.viscous_Nms_per_rad",
        "axes.X.friction.sigma0_Nm_per_rad", "axes.X.friction.sigma1_Nms_per_rad", "axes.X.modes",
        "axes.X.modes[0].frequency_hz", "axes.X.modes[0].damping_ratio", "axes.X.modes[0].residue",
        "axes.X.compensator", "axes.X.compensator.sample_time_s", "axes.X.compensator.A",
        "axes.X.compensator.B", "axes.X.compensator.C", "axes.X.compensator.D", "axes.X.validation",
        "axes.X.validation.bandwidth_hz"));

struct BadValue {
  const char* path;
  json value;
  const char* message;  // a part of the expected error text
};

void PrintTo(const BadValue& b, std::ostream* out) { *out << b.path << " = " << b.value.dump(); }

class OutOfRange : public ::testing::TestWithParam<BadValue> {};

TEST_P(OutOfRange, IsNamedInTheError) {
  json doc = example_document();
  if (std::string(GetParam().path).find("friction_std") != std::string::npos) {
    doc["axes"]["X"]["friction_std"] = doc["axes"]["X"]["friction"];
  }
  at_path(doc, GetParam().path) = GetParam().value;
  const std::string message = read_error(doc);
  EXPECT_THAT(message, HasSubstr("profile.json: field '" + std::string(GetParam().path) + "'"));
  EXPECT_THAT(message, HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    EveryRangeRule, OutOfRange,
    ::testing::Values(
        BadValue{"format", "drivecal-capture", "expected \"drivecal-profile\""},
        BadValue{"format_version", 2, "format version 2 is not supported"},
        BadValue{"format_version", 1.5, "expected an integer"},
        BadValue{"sample_rate_hz", 0.0, "outside [1, 1e+06]"},
        BadValue{"sample_rate_hz", "fast", "expected a number"},
        BadValue{"axes", json::object(), "no axis"},
        BadValue{"axes.X.torque_constant_Nm_per_A", 0.0, "outside (0, 10000]"},
        BadValue{"axes.X.screw_lead_mm", -10.0, "outside (0, 10000]"},
        BadValue{"axes.X.efficiency", 1.5, "outside (0, 1]"},
        BadValue{"axes.X.efficiency", 0.0, "outside (0, 1]"},
        BadValue{"axes.X.inertia_kgm2", -0.004, "outside (0, 10000]"},
        BadValue{"axes.X.inertia_std_kgm2", -1e-5, "negative"},
        BadValue{"axes.X.friction.coulomb_Nm", 0.0, "Coulomb friction must be positive"},
        BadValue{"axes.X.friction.static_Nm", 0.5, "at least the Coulomb friction"},
        BadValue{"axes.X.friction.stribeck_velocity_rad_s", 0.0, "Stribeck velocity"},
        BadValue{"axes.X.friction.viscous_Nms_per_rad", -0.1, "viscous friction"},
        BadValue{"axes.X.friction.sigma0_Nm_per_rad", 0.0, "sigma0"},
        BadValue{"axes.X.friction.sigma1_Nms_per_rad", -3.0, "sigma1"},
        BadValue{"axes.X.friction_std.sigma1_Nms_per_rad", -1.0, "negative"},
        BadValue{"axes.X.modes", json::object(), "expected an array of objects"},
        BadValue{"axes.X.modes[0].frequency_hz", -40.2, "outside (0, 1e+06]"},
        BadValue{"axes.X.modes[0].damping_ratio", 0.0, "outside (0, 100]"},
        BadValue{"axes.X.modes[0].residue", "big", "expected a number"},

        BadValue{"axes.X.compensator.sample_time_s", 0.001, "does not match sample_rate_hz"},
        BadValue{"axes.X.compensator.sample_time_s", 0.0, "outside (0, 1]"},
        BadValue{"axes.X.compensator.A", json::array(), "has 0 rows, expected 1 to 256"},
        BadValue{"axes.X.compensator.A", "[[1,0],[0,1]]", "expected an array of rows"},
        BadValue{"axes.X.compensator.A[1]", json::array({0.1, 0.2}),
                 "row has 2 columns, expected 3"},
        BadValue{"axes.X.compensator.A[1][2]", "x", "expected a number, found string"},
        BadValue{"axes.X.compensator.A[2]", 7.0, "expected an array of numbers"},
        BadValue{"axes.X.compensator.B", json::array({json::array({1.0})}),
                 "has 1 rows, expected 3"},
        BadValue{"axes.X.compensator.B[0]", json::array({1.0, 2.0}),
                 "row has 2 columns, expected 1"},
        BadValue{"axes.X.compensator.C",
                 json::array({json::array({1.0, 2.0, 3.0}), json::array({1.0, 2.0, 3.0})}),
                 "has 2 rows, expected 1"},
        BadValue{"axes.X.compensator.C[0]", json::array({1.0, 2.0}),
                 "row has 2 columns, expected 3"},
        BadValue{"axes.X.compensator.D[0]", json::array({1.0, 2.0}),
                 "row has 2 columns, expected 1"},
        BadValue{"axes.X.compensator.process_noise_Nm2", -1.0, "negative"},
        BadValue{"axes.X.validation.bandwidth_hz", 6000.0, "above the Nyquist frequency"},
        BadValue{"axes.X.validation.bandwidth_hz", -1.0, "negative"},
        BadValue{"axes.X.validation.uncompensated_bandwidth_hz", -1.0, "negative"},
        BadValue{"axes.X.validation.noise_rms_gain", -1.0, "negative"},
        BadValue{"axes.X.provenance", json::array(), "expected a JSON object"},
        BadValue{"provenance", "today", "expected a JSON object"}));

TEST(ProfileReader, NamesBadExtensionTermsOfTheFrf) {
  json doc = example_document();
  doc["axes"]["X"]["damped_pairs"] =
      json::parse(R"([{"frequency_hz": 41, "damping_ratio": 1.03, "residue": 7.9e4}])");
  doc["axes"]["X"]["real_poles"] = json::parse(R"([{"frequency_hz": 12.5, "residue": -0.7}])");
  ASSERT_EQ(read_error(doc), "");
  doc["axes"]["X"]["damped_pairs"][0]["damping_ratio"] = 101.0;
  EXPECT_THAT(read_error(doc), HasSubstr("field 'axes.X.damped_pairs[0].damping_ratio': value 101 "
                                         "is outside (0, 100]"));
  doc["axes"]["X"]["damped_pairs"][0]["damping_ratio"] = 1.03;
  doc["axes"]["X"]["real_poles"][0].erase("residue");
  EXPECT_THAT(read_error(doc), HasSubstr("field 'axes.X.real_poles[0].residue': missing"));
}

TEST(ProfileReader, NamesTheRowOfAMatrixWithTheWrongColumnCount) {
  json doc = example_document();
  auto& c = doc["axes"]["X"]["compensator"];
  c["A"] = json::parse("[[0.5,0,0,0],[0,0.5,0,0],[0,0,0.5,0],[0,0,0,0.5]]");
  c["B"] = json::parse("[[1],[1],[1],[1]]");
  c["C"] = json::parse("[[1,1,1,1]]");
  ASSERT_EQ(read_error(doc), "");
  c["A"][2] = json::parse("[0,0,0.5]");
  EXPECT_EQ(read_error(doc),
            "profile.json: field 'axes.X.compensator.A[2]': row has 3 columns, expected 4 (A is "
            "square, one row and column per state)");
}

TEST(ProfileReader, RejectsAnUnstableCompensator) {
  json doc = example_document();
  doc["axes"]["X"]["compensator"]["A"] = json::parse("[[1.01,0,0],[0,0.5,0],[0,0,0.5]]");
  const std::string message = read_error(doc);
  EXPECT_THAT(message, HasSubstr("field 'axes.X.compensator.A'"));
  EXPECT_THAT(message, HasSubstr("spectral radius 1.01"));
  // A complex pair just outside the unit circle, diagonal entries inside it.
  doc["axes"]["X"]["compensator"]["A"] = json::parse("[[0.8,0.61,0],[-0.61,0.8,0],[0,0,0.5]]");
  EXPECT_THAT(read_error(doc), HasSubstr("is not below 1"));
  // A marginally stable integrator is rejected too.
  doc["axes"]["X"]["compensator"]["A"] = json::parse("[[1,0,0],[0,0.5,0],[0,0,0.5]]");
  EXPECT_THAT(read_error(doc), HasSubstr("is not below 1"));
}

TEST(ProfileReader, AcceptsUnknownFieldsUnlessStrict) {
  json doc = example_document();
  doc["axes"]["X"]["compensator"]["observer_form"] = "current";
  doc["comment"] = "written by another tool";
  EXPECT_EQ(read_error(doc), "");
  ReadOptions strict;
  strict.reject_unknown_fields = true;
  EXPECT_THAT(read_error(doc, strict), HasSubstr("field 'comment'"));
  doc.erase("comment");
  EXPECT_THAT(read_error(doc, strict), HasSubstr("field 'axes.X.compensator.observer_form'"));
  EXPECT_THAT(read_error(doc, strict), HasSubstr("unknown field"));
}

TEST(ProfileReader, StrictModeAcceptsEveryFieldTheWriterWrites) {
  ReadOptions strict;
  strict.reject_unknown_fields = true;
  EXPECT_NO_THROW(parse_profile(profile_to_text(full_profile()), "full", strict));
}

TEST(ProfileReader, ReportsASyntaxErrorWithItsBytePosition) {
  try {
    parse_profile("{\"format\": \"drivecal-profile\",", "broken.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.json: byte"));
  }
}

TEST(ProfileReader, ReportsANumberTooLargeForADoubleAsInputError) {
  try {
    parse_profile("{\"format\": \"drivecal-profile\", \"sample_rate_hz\": 1e501}", "huge.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("huge.json"));
    EXPECT_THAT(e.what(), HasSubstr("number overflow"));
  }
}

TEST(ProfileReader, ReportsAFileThatCannotBeOpened) {
  EXPECT_THROW(read_profile_file("/nonexistent/profile.json"), IoError);
}

TEST(ProfileReader, NamesTheAxisInItsErrors) {
  json doc = example_document();
  doc["axes"]["Z2"] = doc["axes"]["X"];
  doc["axes"]["Z2"]["efficiency"] = 2.0;
  EXPECT_THAT(read_error(doc), HasSubstr("field 'axes.Z2.efficiency'"));
}

}  // namespace
}  // namespace drivecal::profile
