// End-to-end commissioning of virtual-tnc's X axis (issue 3 "Done when"): drivecal captures a
// sweep and an impulse test from a local virtual-tnc as processes, `drivecal refit` writes the
// profile and the report, and the profile is compared with the machine definition's true values:
// the identification targets, the modes (closed-loop poles of docs/virtual-tnc.md) and the
// compensator's bandwidth on the simulated machine's true disturbance FRF.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "drivecal/compensator/bandwidth.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "identify/sim_sweep_capture.hpp"
#include "process.hpp"

namespace drivecal::scenario {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kEnvironment = {std::string("DRIVECAL_VIRTUAL_TNC=") +
                                               VIRTUAL_TNC_EXECUTABLE};

double relative_error(double estimate, double truth) { return std::abs(estimate - truth) / truth; }

class RefitScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(DRIVECAL_BINARY_DIR) / "scenarios" / "RefitScenario";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    capture_ = dir_ / "x.h5";
    profile_file_ = dir_ / "x.json";
    // The sweep at 600 µs (1.7 kHz), 20 times faster than real time; the impulse test at 10 kHz
    // with the axis traversing, 4 times faster (the scope keeps up with that).
    std::string out, err;
    sweep_status_ = run({DRIVECAL_EXECUTABLE, "capture", "sweep", "--axis", "X", "-o",
                         capture_.string(), "--interval-us", "600", "--sim-speed", "20"},
                        kEnvironment, dir_, 600, &out, &err);
    log_ += out + err;
    impulse_status_ = run({DRIVECAL_EXECUTABLE, "capture", "impulse", "--axis", "X", "-o",
                           capture_.string(), "--hits", "10", "--sim-speed", "4"},
                          kEnvironment, dir_, 600, &out, &err);
    log_ += out + err;
    refit_status_ = run({DRIVECAL_EXECUTABLE, "refit", capture_.string(), "-o",
                         profile_file_.string(), "--report", (dir_ / "report").string()},
                        {}, dir_, 600, &refit_out_, &refit_err_);
  }

  static fs::path dir_, capture_, profile_file_;
  static int sweep_status_, impulse_status_, refit_status_;
  static std::string log_, refit_out_, refit_err_;
};

fs::path RefitScenario::dir_, RefitScenario::capture_, RefitScenario::profile_file_;
int RefitScenario::sweep_status_ = -1, RefitScenario::impulse_status_ = -1,
    RefitScenario::refit_status_ = -1;
std::string RefitScenario::log_, RefitScenario::refit_out_, RefitScenario::refit_err_;

TEST_F(RefitScenario, CapturesAndRefitSucceedWithAReport) {
  ASSERT_EQ(sweep_status_, 0) << log_;
  ASSERT_EQ(impulse_status_, 0) << log_;
  ASSERT_EQ(refit_status_, 0) << refit_out_ << refit_err_;
  EXPECT_TRUE(refit_err_.empty()) << refit_err_;
  EXPECT_NE(refit_out_.find("axis X: ok"), std::string::npos) << refit_out_;
  EXPECT_TRUE(fs::exists(dir_ / "report" / "index.md"));
  EXPECT_TRUE(fs::exists(dir_ / "report" / "X_frf.png"));
  EXPECT_TRUE(fs::exists(dir_ / "report" / "X_compensation.png"));
  std::cout << refit_out_;
}

TEST_F(RefitScenario, MeetsTheInertiaAndFrictionTargetsOnTheTrueMachine) {
  ASSERT_EQ(refit_status_, 0) << refit_err_;
  const auto profile = profile::read_profile_file(profile_file_.string());
  const auto& x = profile.axis("X");
  const auto machine = sim::default_machine();
  const auto& truth = machine.axes[0];
  EXPECT_LT(relative_error(x.inertia_kgm2, identify::testing::true_equivalent_inertia_kgm2(truth)),
            0.02)
      << x.inertia_kgm2;
  const auto check = [](const physics::LuGreParameters& fit, const physics::LuGreParameters& t,
                        const char* direction) {
    SCOPED_TRACE(direction);
    EXPECT_LT(relative_error(fit.coulomb_Nm, t.coulomb_Nm), 0.03) << fit.coulomb_Nm;
    EXPECT_LT(relative_error(fit.static_Nm, t.static_Nm), 0.05) << fit.static_Nm;
    EXPECT_LT(relative_error(fit.viscous_Nms_per_rad, t.viscous_Nms_per_rad), 0.05)
        << fit.viscous_Nms_per_rad;
    EXPECT_LT(relative_error(fit.stribeck_velocity_rad_s, t.stribeck_velocity_rad_s), 0.15)
        << fit.stribeck_velocity_rad_s;
  };
  check(x.friction, truth.friction.positive, "positive");
  ASSERT_TRUE(x.friction_negative);
  check(*x.friction_negative, truth.friction.negative, "negative");
}

TEST_F(RefitScenario, FindsTheThreeModesOfTheClosedLoop) {
  ASSERT_EQ(refit_status_, 0) << refit_err_;
  const auto profile = profile::read_profile_file(profile_file_.string());
  const auto& modes = profile.axis("X").modes;
  // The closed-loop poles of the default X axis (docs/virtual-tnc.md; tests/modal).
  const std::vector<std::pair<double, double>> poles{{40.7, 0.061}, {64.9, 0.062}, {177.0, 0.082}};
  ASSERT_EQ(modes.size(), poles.size());
  for (std::size_t k = 0; k < poles.size(); ++k) {
    EXPECT_LT(relative_error(modes[k].frequency_hz, poles[k].first), 0.01) << k;
    EXPECT_LT(relative_error(modes[k].damping_ratio, poles[k].second), 0.10) << k;
  }
}

TEST_F(RefitScenario, CompensatorReachesTwoHundredFiftyHertzOnTheTrueFrf) {
  ASSERT_EQ(refit_status_, 0) << refit_err_;
  const auto profile = profile::read_profile_file(profile_file_.string());
  const auto& x = profile.axis("X");
  const auto machine = sim::default_machine();
  const auto response = [&](double f) {
    return x.compensator.frequency_response(f) * sim::disturbance_frf(machine, 0, f);
  };
  const double true_bw = compensator::bandwidth_hz(response, 0.5 * profile.sample_rate_hz);
  std::cout << "[ measured ] X: bandwidth on the true FRF " << true_bw << " Hz, on the fit "
            << x.validation.bandwidth_hz << " Hz, uncompensated "
            << x.validation.uncompensated_bandwidth_hz.value_or(0.0) << " Hz\n";
  EXPECT_GE(true_bw, 250.0);
  EXPECT_GE(x.validation.bandwidth_hz, 250.0);
}

TEST_F(RefitScenario, AFileThatIsNotACaptureIsRefusedWithOneLine) {
  const fs::path bad = dir_ / "bad.h5";
  std::ofstream(bad) << "not a capture";
  std::string out, err;
  const int status =
      run({DRIVECAL_EXECUTABLE, "refit", bad.string(), "-o", (dir_ / "bad.json").string()}, {},
          dir_, 60, &out, &err);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("bad.h5"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "bad.json"));
}

}  // namespace
}  // namespace drivecal::scenario
