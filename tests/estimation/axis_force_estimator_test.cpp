// AxisForceEstimator against a plant simulated from the profile's own model
// (estimation_fixture.hpp): T_m = G_d·T_c + J_e·dΩ/dt + T_f with known T_c, motion and friction.
#include "drivecal/estimation/axis_force_estimator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "drivecal/core/error.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "estimation/estimation_fixture.hpp"

namespace drivecal::estimation {
namespace {

namespace fx = drivecal::estimation::testing;
constexpr double kRate = 10000.0;
constexpr double kPi = std::numbers::pi;

std::vector<AxisEstimate> run(AxisForceEstimator& estimator, const fx::PlantRecord& r,
                              bool with_nominal_acceleration = false) {
  std::vector<AxisEstimate> out;
  out.reserve(r.t_s.size());
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    AxisSample s{r.current_A[k], r.velocity_rad_per_s[k], std::nullopt};
    if (with_nominal_acceleration) s.nominal_acceleration_rad_per_s2 = r.acceleration_rad_per_s2[k];
    out.push_back(estimator.step(s));
  }
  return out;
}

fx::PlantInputs constant_velocity(double velocity, std::function<double(double)> load) {
  fx::PlantInputs in;
  in.load_torque_Nm = std::move(load);
  in.velocity_rad_per_s = [velocity](double) { return velocity; };
  in.acceleration_rad_per_s2 = [](double) { return 0.0; };
  return in;
}

std::vector<double> forces(const std::vector<AxisEstimate>& e, bool compensated) {
  std::vector<double> f;
  for (const AxisEstimate& x : e) f.push_back(compensated ? x.force_N : x.uncompensated_force_N);
  return f;
}

std::string where_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.where();
  }
  return "(no InputError)";
}

// A sine load inside the profile's bandwidth: the compensated amplitude is within the contract's
// ±10 % and equals the designed |C·G| (friction and inertia removed exactly at constant feed);
// the uncompensated one is |G|, far off.
TEST(AxisForceEstimator, CompensatedEstimateTracksLoadSinesUpToTheBandwidth) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const fx::DiscreteSystem g = fx::disturbance_model(axis, 1.0 / kRate);
  ASSERT_GT(axis.validation.bandwidth_hz, 250.0);
  const double offset_Nm = 1.0, amplitude_Nm = 0.5;
  for (const double f : {100.0, 150.0, 200.0, 250.0}) {
    const auto in = constant_velocity(
        20.0, [&](double t) { return offset_Nm + amplitude_Nm * std::sin(2.0 * kPi * f * t); });
    const fx::PlantRecord r = fx::simulate_axis(axis, kRate, 5000, in);
    AxisForceEstimator estimator(axis, kRate);
    const auto e = run(estimator, r);
    const auto truth = fx::fit_sine(r.load_force_N, kRate, f, 2000, 5000);
    const auto comp = fx::fit_sine(forces(e, true), kRate, f, 2000, 5000);
    const auto unc = fx::fit_sine(forces(e, false), kRate, f, 2000, 5000);
    const double ratio = comp.amplitude / truth.amplitude;
    const std::complex<double> cg = axis.compensator.frequency_response(f) * fx::response(g, f);
    const double designed = std::abs(cg);
    const double phase_deg = std::remainder(comp.phase_rad - truth.phase_rad, 2 * kPi) * 180 / kPi;
    std::printf(
        "  %5.0f Hz: compensated %.4f, phase %+.1f deg (designed %.4f, %+.1f deg), "
        "uncompensated %.4f\n",
        f, ratio, phase_deg, designed, std::arg(cg) * 180 / kPi, unc.amplitude / truth.amplitude);
    EXPECT_NEAR(phase_deg, std::arg(cg) * 180 / kPi, 0.1) << f << " Hz";
    EXPECT_NEAR(ratio, 1.0, 0.10) << f << " Hz";
    EXPECT_NEAR(ratio, designed, 1e-3 * designed) << f << " Hz";
    EXPECT_NEAR(unc.amplitude / truth.amplitude, std::abs(fx::response(g, f)), 1e-3) << f;
    EXPECT_GT(std::abs(unc.amplitude / truth.amplitude - 1.0), 0.3) << f << " Hz";
    EXPECT_NEAR(comp.offset, truth.offset, 1e-3 * truth.offset) << f << " Hz";
  }
}

// The phase of the compensated estimate, as an equivalent delay: the estimator's τ_c (from the
// profile's model) against the least-squares slope of the phases measured on the simulated axis.
TEST(AxisForceEstimator, ReportsTheCompensatedDelayThatTheEstimateShows) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  AxisForceEstimator probe(axis, kRate);
  double previous = 0.0, unwrapped = 0.0, num = 0.0, den = 0.0;
  for (int i = 1; i <= 10; ++i) {
    const double f = axis.validation.bandwidth_hz * i / 10.0;
    const auto in = constant_velocity(20.0, [&](double t) { return std::sin(2 * kPi * f * t); });
    const fx::PlantRecord r = fx::simulate_axis(axis, kRate, 6000, in);
    AxisForceEstimator estimator(axis, kRate);
    const auto e = run(estimator, r);
    const double phase = fx::fit_sine(forces(e, true), kRate, f, 3000, 6000).phase_rad -
                         fx::fit_sine(r.load_force_N, kRate, f, 3000, 6000).phase_rad;
    unwrapped += std::remainder(phase - previous, 2 * kPi);
    previous = phase;
    num += unwrapped * 2 * kPi * f;
    den += std::pow(2 * kPi * f, 2);
    std::printf("  %5.1f Hz: lag %.1f deg = %.2f ms\n", f, -unwrapped * 180 / kPi,
                -unwrapped / (2 * kPi * f) * 1e3);
  }
  std::printf("  measured delay %.2f ms, estimator's compensated_delay_s %.2f ms\n",
              -num / den * 1e3, probe.compensated_delay_s() * 1e3);
  EXPECT_NEAR(probe.compensated_delay_s(), -num / den, 0.05 * probe.compensated_delay_s());
}

// Steps of the load: after the compensator settles the estimate is the load; during the first
// 100 ms after each step the compensated error is a fraction of the uncompensated one, which
// rings on the 40 Hz mode.
TEST(AxisForceEstimator, TracksLoadStepsWhereTheUncompensatedEstimateRings) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const auto load = [](double t) { return t < 0.1 ? 0.0 : (t < 0.5 ? 2.0 : -1.0); };
  const fx::PlantRecord r = fx::simulate_axis(axis, kRate, 9000, constant_velocity(15.0, load));
  AxisForceEstimator estimator(axis, kRate);
  const auto e = run(estimator, r);
  for (const std::size_t step : {std::size_t{1000}, std::size_t{5000}}) {
    double comp2 = 0.0, unc2 = 0.0;
    for (std::size_t k = step; k < step + 1000; ++k) {
      comp2 += std::pow(e[k].force_N - r.load_force_N[k], 2);
      unc2 += std::pow(e[k].uncompensated_force_N - r.load_force_N[k], 2);
    }
    std::printf("  step at %.1f s: transient RMS error compensated %.1f N, uncompensated %.1f N\n",
                step / kRate, std::sqrt(comp2 / 1000), std::sqrt(unc2 / 1000));
    EXPECT_LT(comp2, 0.25 * unc2);  // half the RMS error or less
    // Settled: 0.2 s after the step, within 0.1 % of the step height.
    const double height = std::abs(r.load_force_N[step] - r.load_force_N[step - 1]);
    for (std::size_t k = step + 2000; k < step + 3000; ++k) {
      ASSERT_NEAR(e[k].force_N, r.load_force_N[k], 1e-3 * height) << k;
    }
  }
}

// No load, constant velocity: friction (Coulomb 0.6 / 0.7 N·m by direction, about 340 / 400 N)
// and inertia are removed, the estimate is zero.
TEST(AxisForceEstimator, EstimateIsZeroWithoutLoadAtConstantVelocityInBothDirections) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  for (const double v : {25.0, 3.0, -0.8, -30.0}) {
    const fx::PlantRecord r =
        fx::simulate_axis(axis, kRate, 3000, constant_velocity(v, [](double) { return 0.0; }));
    AxisForceEstimator estimator(axis, kRate);
    const auto e = run(estimator, r);
    double worst = 0.0;
    for (std::size_t k = 0; k < e.size(); ++k) {
      worst = std::max({worst, std::abs(e[k].force_N), std::abs(e[k].uncompensated_force_N)});
    }
    const double friction_N =
        std::abs(r.friction_Nm.back()) * estimator.force_per_torque_N_per_Nm();
    std::printf("  %+5.1f rad/s: friction %.0f N, largest estimate %.2e N\n", v, friction_N, worst);
    EXPECT_GT(friction_N, 300.0);
    EXPECT_LT(worst, 1e-6 * friction_N) << v;
  }
}

// Reversals through standstill (pre-sliding and Stribeck regime): the estimator's live LuGre
// state, advanced once per sample, follows the plant's (20 substeps per sample).
TEST(AxisForceEstimator, RunsTheLuGreStateLiveThroughReversals) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  fx::PlantInputs in;
  in.load_torque_Nm = [](double) { return 0.0; };
  in.velocity_rad_per_s = [](double t) { return 2.0 * std::sin(2.0 * kPi * 1.0 * t); };
  in.acceleration_rad_per_s2 = [](double t) {
    return 2.0 * 2.0 * kPi * std::cos(2.0 * kPi * 1.0 * t);
  };
  const fx::PlantRecord r = fx::simulate_axis(axis, kRate, 20000, in);
  AxisForceEstimator estimator(axis, kRate);
  const auto e = run(estimator, r, /*with_nominal_acceleration=*/true);
  double worst = 0.0, rms = 0.0;
  for (std::size_t k = 0; k < e.size(); ++k) {
    worst = std::max(worst, std::abs(e[k].friction_torque_Nm - r.friction_Nm[k]));
    rms += std::pow(e[k].friction_torque_Nm - r.friction_Nm[k], 2);
  }
  rms = std::sqrt(rms / static_cast<double>(e.size()));
  std::printf("  friction error: largest %.3g N·m, RMS %.3g N·m (static level 0.8 / 0.9 N·m)\n",
              worst, rms);
  EXPECT_LT(worst, 0.02);  // 2.5 % of the breakaway torque, at the reversals
  EXPECT_LT(rms, 0.002);
}

// An accelerating move without load: with the control's nominal acceleration the inertia is
// removed exactly; with the differentiator the residual is J_e·(jω − H(ω))·Ω̂, as designed.
TEST(AxisForceEstimator, RemovesTheInertiaOfAMoveAsTheDifferentiatorPredicts) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const double f = 2.0, amplitude = 30.0, w = 2.0 * kPi * f;
  fx::PlantInputs in;
  in.load_torque_Nm = [](double) { return 0.0; };
  in.velocity_rad_per_s = [&](double t) { return 40.0 + amplitude * std::sin(w * t); };
  in.acceleration_rad_per_s2 = [&](double t) { return amplitude * w * std::cos(w * t); };
  const fx::PlantRecord r = fx::simulate_axis(axis, kRate, 20000, in);

  AxisForceEstimator with_nominal(axis, kRate);
  double worst = 0.0;
  for (const AxisEstimate& e : run(with_nominal, r, true)) {
    worst = std::max(worst, std::abs(e.uncompensated_force_N));
  }
  const double inertia_N =
      axis.inertia_kgm2 * amplitude * w * with_nominal.force_per_torque_N_per_Nm();
  std::printf(
      "  inertial force amplitude %.0f N; with nominal acceleration largest residual %.2e N\n",
      inertia_N, worst);
  EXPECT_LT(worst, 1e-6 * inertia_N);

  AxisForceEstimator differentiated(axis, kRate);
  const auto e = run(differentiated, r, false);
  const auto residual = fx::fit_sine(forces(e, false), kRate, f, 5000, 20000);
  const std::complex<double> error =
      std::complex<double>(0.0, w) - differentiated.differentiator().frequency_response(f);
  const double predicted =
      axis.inertia_kgm2 * std::abs(error) * amplitude * differentiated.force_per_torque_N_per_Nm();
  std::printf("  with the %.0f Hz differentiator: residual %.1f N (predicted %.1f N)\n",
              AccelerationDifferentiatorOptions{}.filter_hz, residual.amplitude, predicted);
  EXPECT_NEAR(residual.amplitude, predicted, 0.01 * predicted);
}

// A vertical axis already holding its weight: the compensator starts in its steady state.
TEST(AxisForceEstimator, StartsWithoutTransientOnAStandingLoad) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const fx::PlantRecord r =
      fx::simulate_axis(axis, kRate, 2000, constant_velocity(0.0, [](double) { return 3.0; }));
  AxisForceEstimator bumpless(axis, kRate);
  for (const AxisEstimate& e : run(bumpless, r)) {
    ASSERT_NEAR(e.force_N, r.load_force_N[0], 1e-9 * r.load_force_N[0]);
  }
  AxisEstimatorOptions cold;
  cold.steady_start = false;
  AxisForceEstimator from_zero(axis, kRate, cold);
  const auto e = run(from_zero, r);
  EXPECT_LT(e[0].force_N, 0.9 * r.load_force_N[0]);  // starts from x = 0
}

// The contract's example profile file (one mode, its own Kalman compensator) read by the shared
// reader: a steady load is estimated exactly (C(1)·G(0) = 1).
TEST(AxisForceEstimator, EstimatesASteadyLoadFromTheContractExampleProfile) {
  const profile::Profile p = profile::read_profile_file(
      std::string(DRIVECAL_SOURCE_DIR) + "/tests/profile/data/contract_example.json");
  const profile::AxisProfile& axis = p.axis("X");
  const auto load = [](double t) { return t < 0.05 ? 0.5 : 1.5; };
  const fx::PlantRecord r =
      fx::simulate_axis(axis, p.sample_rate_hz, 6000, constant_velocity(12.0, load));
  AxisForceEstimator estimator(axis, p.sample_rate_hz);
  const auto e = run(estimator, r);
  EXPECT_NEAR(e.back().force_N, r.load_force_N.back(), 1e-4 * r.load_force_N.back());
}

// A vertical axis: the plant carries its net weight at all times; with the profile's constant
// load torque (extension load_torque_Nm) the estimate is the process load alone, both ways.
TEST(AxisForceEstimator, RemovesTheProfilesConstantLoadTorqueFromTheEstimate) {
  profile::AxisProfile axis = fx::seed_like_axis(kRate);
  constexpr double kWeightNm = 1.2, kCutNm = 0.5;
  axis.load_torque_Nm = kWeightNm;
  for (const double v : {8.0, -8.0}) {
    const fx::PlantRecord r = fx::simulate_axis(
        axis, kRate, 6000,
        constant_velocity(v, [](double t) { return kWeightNm + (t < 0.05 ? 0.0 : kCutNm); }));
    AxisForceEstimator estimator(axis, kRate);
    const auto e = run(estimator, r);
    const double cut_N = kCutNm * estimator.force_per_torque_N_per_Nm();
    EXPECT_NEAR(e[100].force_N, 0.0, 1e-6 * cut_N) << v;
    EXPECT_NEAR(e.back().force_N, cut_N, 1e-4 * cut_N) << v;
    EXPECT_EQ(e.back().constant_load_torque_Nm, kWeightNm);
    profile::AxisProfile without = axis;
    without.load_torque_Nm.reset();
    AxisForceEstimator contract_reader(without, kRate);  // sees the weight as load torque
    const auto w = run(contract_reader, r);
    EXPECT_NEAR(w.back().force_N, cut_N + kWeightNm * estimator.force_per_torque_N_per_Nm(),
                1e-4 * cut_N)
        << v;
  }
  axis.load_torque_Nm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(where_of([&] { AxisForceEstimator(axis, kRate, {}, "Z"); }),
            "profile: field 'axes.Z.load_torque_Nm'");
}

TEST(AxisForceEstimator, SkipsANonFiniteSampleWithoutTouchingItsState) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const fx::PlantRecord r = fx::simulate_axis(
      axis, kRate, 500, constant_velocity(5.0, [](double t) { return std::sin(300.0 * t); }));
  AxisForceEstimator clean(axis, kRate), broken(axis, kRate);
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    if (k == 200) {
      const AxisEstimate bad =
          broken.step({std::numeric_limits<double>::quiet_NaN(), r.velocity_rad_per_s[k], {}});
      EXPECT_FALSE(bad.valid);
    }
    const AxisEstimate a = clean.step({r.current_A[k], r.velocity_rad_per_s[k], {}});
    const AxisEstimate b = broken.step({r.current_A[k], r.velocity_rad_per_s[k], {}});
    ASSERT_TRUE(b.valid);
    ASSERT_EQ(a.force_N, b.force_N) << k;
  }
}

TEST(AxisForceEstimator, RefusesACompensatorBuiltForAnotherSampleRate) {
  const profile::AxisProfile axis = fx::seed_like_axis(kRate);
  const std::string where = where_of([&] { AxisForceEstimator(axis, 5000.0, {}, "X"); });
  EXPECT_EQ(where, "profile: field 'axes.X.compensator.sample_time_s'");
}

TEST(AxisForceEstimator, RefusesInconsistentCompensatorDimensionsNamingTheMatrix) {
  const profile::AxisProfile good = fx::seed_like_axis(kRate);
  const int n = good.compensator.state_count();
  const auto where_with = [&](const std::function<void(profile::Compensator&)>& change) {
    profile::AxisProfile a = good;
    change(a.compensator);
    return where_of([&] { AxisForceEstimator(a, kRate, {}, "Y", "p.json"); });
  };
  EXPECT_EQ(where_with([&](auto& c) { c.A = Eigen::MatrixXd::Identity(n, n + 1) * 0.5; }),
            "p.json: field 'axes.Y.compensator.A'");
  EXPECT_EQ(where_with([&](auto& c) { c.B = Eigen::MatrixXd::Zero(n + 1, 1); }),
            "p.json: field 'axes.Y.compensator.B'");
  EXPECT_EQ(where_with([&](auto& c) { c.C = Eigen::MatrixXd::Zero(1, n - 1); }),
            "p.json: field 'axes.Y.compensator.C'");
  EXPECT_EQ(where_with([&](auto& c) { c.D = Eigen::MatrixXd::Zero(2, 1); }),
            "p.json: field 'axes.Y.compensator.D'");
  EXPECT_EQ(where_with([&](auto& c) { c.B(1, 0) = std::numeric_limits<double>::infinity(); }),
            "p.json: field 'axes.Y.compensator.B'");
  EXPECT_EQ(where_with([&](auto& c) { c.A = Eigen::MatrixXd::Identity(n, n); }),
            "p.json: field 'axes.Y.compensator.A'");  // eigenvalue 1: no steady state
}

TEST(AxisForceEstimator, RefusesOutOfRangeAxisValuesNamingTheField) {
  const profile::AxisProfile good = fx::seed_like_axis(kRate);
  const auto where_with = [&](const std::function<void(profile::AxisProfile&)>& change) {
    profile::AxisProfile a = good;
    change(a);
    return where_of([&] { AxisForceEstimator(a, kRate); });
  };
  EXPECT_EQ(where_with([](auto& a) { a.efficiency = 1.5; }), "profile: field 'axes.X.efficiency'");
  EXPECT_EQ(where_with([](auto& a) { a.screw_lead_mm = 0.0; }),
            "profile: field 'axes.X.screw_lead_mm'");
  EXPECT_EQ(where_with([](auto& a) { a.torque_constant_Nm_per_A = -1.0; }),
            "profile: field 'axes.X.torque_constant_Nm_per_A'");
  EXPECT_EQ(where_with([](auto& a) { a.inertia_kgm2 = std::nan(""); }),
            "profile: field 'axes.X.inertia_kgm2'");
  EXPECT_EQ(where_with([](auto& a) { a.friction.coulomb_Nm = -0.1; }),
            "profile: field 'axes.X.friction.coulomb_Nm'");
  EXPECT_EQ(where_with([](auto& a) { a.friction_negative->static_Nm = 0.1; }),
            "profile: field 'axes.X.friction_negative.static_Nm'");
  AxisEstimatorOptions o;
  o.acceleration.filter_hz = 6000.0;
  EXPECT_EQ(where_of([&] { AxisForceEstimator(good, kRate, o); }),
            "options.acceleration.filter_hz");
}

}  // namespace
}  // namespace drivecal::estimation
