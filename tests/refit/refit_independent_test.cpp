// drivecal refit on an independent plant (no code shared with lib/sim): the issue-3 targets on the
// parameters of a synthetic drive and the modes of a known disturbance FRF, the compensator's
// bandwidth on the true FRF, and the pipeline's handling of bad and incomplete captures.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/provenance/provenance.hpp"
#include "drivecal/refit/refit.hpp"
#include "drivecal/refit/refit_command.hpp"
#include "independent_capture.hpp"
#include "refit_fixture.hpp"

namespace drivecal::refit {
namespace {

using testing::axis_result;
using testing::fixture;
using testing::IndependentPlant;

double relative_error(double estimate, double truth) { return std::abs(estimate - truth) / truth; }

void expect_friction_targets(const AxisRefit& a, const identify::testing::SyntheticPlant& drive) {
  ASSERT_TRUE(a.profile) << a.errors.front();
  const auto& p = *a.profile;
  EXPECT_LT(relative_error(p.inertia_kgm2, drive.equivalent_inertia_kgm2()), 0.02);
  const auto check_direction = [&](const physics::LuGreParameters& fit,
                                   const identify::testing::SyntheticFriction& truth,
                                   const char* name) {
    SCOPED_TRACE(name);
    EXPECT_LT(relative_error(fit.coulomb_Nm, truth.coulomb_Nm), 0.03);
    EXPECT_LT(relative_error(fit.static_Nm, truth.static_Nm), 0.05);
    EXPECT_LT(relative_error(fit.viscous_Nms_per_rad, truth.viscous_Nms_per_rad), 0.05);
    EXPECT_LT(relative_error(fit.stribeck_velocity_rad_s, truth.stribeck_velocity_rad_s), 0.15);
  };
  check_direction(p.friction, drive.positive, "positive");
  ASSERT_TRUE(p.friction_negative);
  check_direction(*p.friction_negative, drive.negative, "negative");
  EXPECT_LT(relative_error(p.friction.sigma0_Nm_per_rad, drive.sigma0_Nm_per_rad), 0.30);
  ASSERT_TRUE(p.friction_std);
  const double sigma1_error = std::abs(p.friction.sigma1_Nms_per_rad - drive.sigma1_Nms_per_rad);
  EXPECT_TRUE(sigma1_error < 0.5 * drive.sigma1_Nms_per_rad ||
              sigma1_error < 2.0 * p.friction_std->sigma1_Nms_per_rad)
      << "σ1 " << p.friction.sigma1_Nms_per_rad << " ± " << p.friction_std->sigma1_Nms_per_rad;
}

void expect_modal_targets(const AxisRefit& a, const IndependentPlant& plant) {
  ASSERT_TRUE(a.profile) << a.errors.front();
  const auto& modes = a.profile->modes;
  // Every structural mode (ζ < 0.2) found within 1 % in frequency and 10 % in damping.
  std::size_t structural = 0;
  for (const auto& [frequency_hz, damping_ratio] : plant.structure.modes(0.2)) {
    const frf::test::ModeSpec truth{frequency_hz, damping_ratio, 0.0};
    ++structural;
    const profile::Mode* best = nullptr;
    for (const auto& m : modes) {
      if (!best || std::abs(m.frequency_hz - truth.frequency_hz) <
                       std::abs(best->frequency_hz - truth.frequency_hz)) {
        best = &m;
      }
    }
    ASSERT_NE(best, nullptr);
    EXPECT_LT(relative_error(best->frequency_hz, truth.frequency_hz), 0.01)
        << truth.frequency_hz << " Hz";
    EXPECT_LT(relative_error(best->damping_ratio, truth.damping_ratio), 0.10)
        << truth.frequency_hz << " Hz: ζ " << best->damping_ratio;
  }
  // No spurious mode: as many lightly damped modes as the plant has.
  std::size_t lightly_damped = 0;
  for (const auto& m : modes) lightly_damped += m.damping_ratio < 0.2 ? 1 : 0;
  EXPECT_EQ(lightly_damped, structural);
}

TEST(RefitIndependentPlant, FitsEveryAxisOfTheCapture) {
  const auto& r = fixture().result;
  ASSERT_EQ(r.axes.size(), 2u);
  for (const auto& a : r.axes) {
    EXPECT_TRUE(a.ok()) << a.axis << ": " << (a.errors.empty() ? "" : a.errors.front());
  }
  ASSERT_TRUE(r.profile);
  EXPECT_EQ(r.profile->axes.size(), 2u);
  EXPECT_DOUBLE_EQ(r.profile->sample_rate_hz, 10000.0);
  EXPECT_NO_THROW(r.profile->validate());
}

TEST(RefitIndependentPlant, MeetsTheFrictionAndInertiaTargetsOnX) {
  expect_friction_targets(axis_result("X"), fixture().plant_x.drive);
}

TEST(RefitIndependentPlant, MeetsTheFrictionAndInertiaTargetsOnY) {
  expect_friction_targets(axis_result("Y"), fixture().plant_y.drive);
}

TEST(RefitIndependentPlant, FindsEveryModeWithoutSpuriousOnesOnX) {
  expect_modal_targets(axis_result("X"), fixture().plant_x);
}

TEST(RefitIndependentPlant, FindsEveryModeWithoutSpuriousOnesOnY) {
  expect_modal_targets(axis_result("Y"), fixture().plant_y);
}

TEST(RefitIndependentPlant, RecordsEveryHitDecisionAndTheRunsInTheProvenance) {
  const auto& a = axis_result("X");
  ASSERT_TRUE(a.profile);
  const auto& prov = a.profile->provenance;
  EXPECT_EQ(prov.at("sweep_run"), "sweep_X_1");
  EXPECT_EQ(prov.at("impulse_run"), "impulse_X_1");
  const auto& hits = prov.at("frf").at("hits");
  EXPECT_EQ(hits.size(), static_cast<std::size_t>(fixture().plant_x.hits));
  for (const auto& h : hits) {
    EXPECT_TRUE(h.contains("decision"));
    EXPECT_TRUE(h.contains("peak_N"));
  }
  EXPECT_EQ(fixture().result.profile->provenance.at("capture_sha256"), "0123");
}

TEST(RefitIndependentPlant, SummaryTableNamesEveryAxisAndItsBandwidth) {
  const std::string table = fixture().result.summary_table();
  EXPECT_NE(table.find("axis X: ok"), std::string::npos) << table;
  EXPECT_NE(table.find("axis Y: ok"), std::string::npos) << table;
  EXPECT_NE(table.find("Hz compensated"), std::string::npos) << table;
}

TEST(RefitIndependentPlant, WritesTheMeasuredValidationIntoTheProfileAndTheSummary) {
  const RefitResult& r = fixture().result;
  const nlohmann::ordered_json document = profile_document(r);
  for (const std::string axis : {"X", "Y"}) {
    SCOPED_TRACE(axis);
    const AxisRefit& a = axis_result(axis);
    ASSERT_TRUE(a.compensator && a.compensator->measured);
    const auto& v = document.at("axes").at(axis).at("validation");
    EXPECT_EQ(v.at("bandwidth_hz").get<double>(), a.compensator->bandwidth_hz);
    EXPECT_EQ(v.at("measured_bandwidth_hz").get<double>(), a.compensator->measured->bandwidth_hz);
    EXPECT_EQ(v.at("measured_band_max_hz").get<double>(), a.compensator->measured->reliable_max_hz);
    EXPECT_GT(a.compensator->measured->reliable_max_hz, 100.0);
    EXPECT_LE(a.compensator->measured->bandwidth_hz, a.compensator->measured->reliable_max_hz);
  }
  // The document with its extension fields is a valid profile for the shared reader.
  const profile::Profile back =
      profile::profile_from_json(nlohmann::json::parse(document.dump()), "refit document");
  EXPECT_EQ(back.axes.size(), 2u);
  const std::string table = r.summary_table();
  EXPECT_NE(table.find("Hz on the measured FRF (coherent to"), std::string::npos) << table;
}

TEST(RefitIndependentPlant, IdentifiesAVerticalAxisWithItsNetWeightAsAConstantLoadTorque) {
  // Symmetric friction and a net weight of about twice the Coulomb level, in the sweep and in
  // the impulse record's current (docs/friction-identification.md, "Constant load torque").
  IndependentPlant z;
  z.drive.seed = 51;
  z.drive.negative = z.drive.positive;
  z.drive.load_torque_Nm = 1.1;
  z.seed = 53;
  const RefitResult r =
      refit_capture(testing::make_capture({{"Z", make_independent_runs(z, "Z")}}), "vertical");
  ASSERT_EQ(r.axes.size(), 1u);
  const AxisRefit& a = r.axes.front();
  ASSERT_TRUE(a.ok()) << (a.errors.empty() ? "" : a.errors.front());
  ASSERT_TRUE(a.profile->load_torque_Nm);
  EXPECT_NEAR(*a.profile->load_torque_Nm, z.drive.load_torque_Nm,
              0.03 * z.drive.positive.coulomb_Nm);
  ASSERT_TRUE(a.profile->load_torque_std_Nm);
  EXPECT_GT(*a.profile->load_torque_std_Nm, 0.0);
  expect_friction_targets(a, z.drive);
  expect_modal_targets(a, z);
  EXPECT_EQ(a.profile->provenance.at("sweep").at("load_torque").at("source"), "estimated");
  EXPECT_NE(r.summary_table().find("load torque T_L"), std::string::npos) << r.summary_table();
  const profile::Profile back = profile::profile_from_json(
      nlohmann::json::parse(profile_document(r).dump()), "refit document");
  EXPECT_EQ(back.axes.at("Z").load_torque_Nm, a.profile->load_torque_Nm);
}

TEST(RefitCapture, TakesAGivenLoadTorquePerAxisAndRejectsAMalformedOne) {
  IndependentPlant z;
  z.drive.negative = z.drive.positive;
  z.drive.load_torque_Nm = 1.1;
  RefitOptions options;
  options.load_torque["Z"] = LoadTorqueSetting::parse("1.1", "--load-torque Z");
  const RefitResult r = refit_capture(testing::make_capture({{"Z", make_independent_runs(z, "Z")}}),
                                      "given", options);
  ASSERT_TRUE(r.axes.front().ok());
  EXPECT_EQ(r.axes.front().profile->load_torque_Nm, 1.1);
  EXPECT_EQ(r.axes.front().profile->provenance.at("sweep").at("load_torque").at("source"), "given");
  EXPECT_EQ(LoadTorqueSetting::parse("none", "x").mode, identify::LoadTorqueMode::none);
  EXPECT_FALSE(LoadTorqueSetting::parse("auto", "x").known_Nm);
  for (const char* bad : {"", "heavy", "1.5Nm", "nan", "inf"}) {
    try {
      LoadTorqueSetting::parse(bad, "--load-torque Z");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--load-torque Z"), std::string::npos) << e.what();
    }
  }
}

// ---- bad and incomplete captures ------------------------------------------------------------

TEST(RefitCapture, AnAxisWithoutImpulseRunFailsAloneAndNamesWhatIsMissing) {
  auto x = testing::make_independent_runs(IndependentPlant{}, "X");
  auto y = x;
  y.sweep.name = "sweep_Y_1";
  y.sweep.axis = "Y";
  y.impulse = {};
  const auto capture = testing::make_capture({{"X", x}, {"Y", y}}, "partial.h5");
  const auto r = refit_capture(capture, "ab");
  ASSERT_EQ(r.axes.size(), 2u);
  EXPECT_FALSE(r.all_ok());
  ASSERT_TRUE(r.profile);
  EXPECT_EQ(r.profile->axes.count("X"), 1u);
  EXPECT_EQ(r.profile->axes.count("Y"), 0u);
  const auto lines = r.error_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("no impulse run for axis Y"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("partial.h5"), std::string::npos) << lines[0];
  EXPECT_TRUE(r.profile->provenance.at("failed_axes").contains("Y"));
}

TEST(RefitCapture, AnImpulseRunWithoutItsForceDatasetNamesTheRunAndDataset) {
  auto x = testing::make_independent_runs(IndependentPlant{}, "X");
  x.impulse.datasets.erase("hammer_force");
  const auto r = refit_capture(testing::make_capture({{"X", x}}, "noforce.h5"), "ab");
  ASSERT_EQ(r.axes.size(), 1u);
  EXPECT_FALSE(r.profile);
  const auto lines = r.error_lines();
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("/runs/impulse_X_1"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("hammer_force"), std::string::npos) << lines[0];
}

TEST(RefitCapture, ARequestedAxisThatIsNotThereIsReported) {
  auto x = testing::make_independent_runs(IndependentPlant{}, "X");
  RefitOptions options;
  options.axes = {"Z"};
  const auto r = refit_capture(testing::make_capture({{"X", x}}), "ab", options);
  EXPECT_FALSE(r.profile);
  ASSERT_EQ(r.error_lines().size(), 1u);
  EXPECT_NE(r.error_lines()[0].find("axis Z"), std::string::npos);
}

TEST(RefitCapture, RejectsInvalidOptionsNamingTheField) {
  RefitOptions options;
  options.sample_rate_hz = -1.0;
  try {
    options.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "RefitOptions.sample_rate_hz");
  }
}

// ---- the command on files ---------------------------------------------------------------------

class RefitCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("drivecal_refit_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  // Writes a capture of the independent plant's X axis and names it and the profile to write.
  RefitCommand x_capture_command() const {
    RefitCommand command;
    command.capture_file = (directory_ / "cap.h5").string();
    command.profile_file = (directory_ / "profile.json").string();
    testing::write_capture_file(
        testing::make_capture({{"X", testing::make_independent_runs(IndependentPlant{}, "X")}}),
        command.capture_file);
    return command;
  }
  std::filesystem::path directory_;
};

TEST_F(RefitCommandTest, WritesAProfileTheSharedReaderAcceptsWithTheFileHash) {
  const RefitCommand command = x_capture_command();
  std::ostringstream out, err;
  EXPECT_EQ(run_refit_command(command, out, err), 0) << err.str();
  EXPECT_TRUE(err.str().empty()) << err.str();
  const auto p = profile::read_profile_file(command.profile_file);
  EXPECT_EQ(p.axes.count("X"), 1u);
  EXPECT_EQ(p.provenance.at("capture_sha256"), provenance::sha256_file(command.capture_file));
  EXPECT_EQ(p.provenance.at("tool"), "drivecal refit");
  EXPECT_NE(out.str().find("profile written"), std::string::npos);
}

TEST_F(RefitCommandTest, WritesTheReportPlotsOfEveryAxisAndTheirIndex) {
  RefitCommand command = x_capture_command();
  command.report_directory = (directory_ / "report").string();
  std::ostringstream out, err;
  EXPECT_EQ(run_refit_command(command, out, err), 0) << err.str();
  for (const char* name :
       {"frf", "stabilisation", "stribeck", "presliding", "inertia", "compensation"}) {
    const auto png = directory_ / "report" / (std::string("X_") + name + ".png");
    EXPECT_TRUE(std::filesystem::exists(png)) << png;
    if (std::filesystem::exists(png)) {
      EXPECT_GT(std::filesystem::file_size(png), 10000u) << png;
    }
  }
  std::ifstream index(directory_ / "report" / "index.md");
  std::stringstream text;
  text << index.rdbuf();
  EXPECT_NE(text.str().find("X_frf.png"), std::string::npos) << text.str();
  EXPECT_NE(out.str().find("report written"), std::string::npos);
}

TEST_F(RefitCommandTest, AFileThatIsNotACaptureGivesOneLineAndNoProfile) {
  const auto bad = (directory_ / "bad.h5").string();
  std::ofstream(bad) << "not an HDF5 file";
  RefitCommand command;
  command.capture_file = bad;
  command.profile_file = (directory_ / "profile.json").string();
  std::ostringstream out, err;
  EXPECT_NE(run_refit_command(command, out, err), 0);
  const std::string message = err.str();
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_NE(err.str().find("bad.h5"), std::string::npos) << err.str();
  EXPECT_FALSE(std::filesystem::exists(command.profile_file));
}

TEST_F(RefitCommandTest, RefusesToOverwriteTheCapture) {
  const auto capture_path = (directory_ / "cap.h5").string();
  std::ofstream(capture_path) << "precious";
  RefitCommand command;
  command.capture_file = capture_path;
  command.profile_file = capture_path;
  std::ostringstream out, err;
  EXPECT_NE(run_refit_command(command, out, err), 0);
  std::ifstream in(capture_path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  EXPECT_NE(err.str().find("overwrite the capture"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace drivecal::refit
