#include "drivecal/identify/presliding_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "drivecal/identify/segmentation.hpp"
#include "drivecal/physics/lugre.hpp"

namespace drivecal::identify {
namespace {

constexpr double kLead_mm = 10.0;
const physics::LuGreParameters kTruth{0.6, 0.8, 1.5, 0.002, 5000.0, 3.0};

// A rigid body moved by small strokes around standstill; the torque is the LuGre friction of the
// exact per-step update (the identification's own model) plus white noise. The position is
// recorded in counts of `resolution_mm` (0: exact), and the strokes run at `stroke_speed` rad/s.
SweepSignals model_consistent_signals(double noise_Nm, std::uint64_t seed,
                                      double resolution_mm = 0.0, double stroke_speed = 0.02) {
  const double fs = 1000.0, h = 1.0 / fs;
  std::vector<double> v;  // velocity per sample step
  const auto dwell = [&](double s) { v.insert(v.end(), static_cast<std::size_t>(s * fs), 0.0); };
  // A move by `distance` with a trapezoidal velocity (finite acceleration, as a drive moves).
  const auto stroke = [&](double distance, double speed) {
    constexpr double kAcceleration = 2.0;  // rad/s²: 10 ms to reach 0.02 rad/s
    const double sign = distance > 0 ? 1.0 : -1.0;
    const double d = std::abs(distance);
    const double peak = std::min(speed, std::sqrt(d * kAcceleration));
    const double ramp = peak / kAcceleration;
    const double cruise = (d - peak * ramp) / peak;
    const double total = 2.0 * ramp + cruise;
    const auto steps = static_cast<std::size_t>(std::ceil(total * fs));
    double done = 0.0;
    for (std::size_t k = 0; k < steps; ++k) {
      const double t = (static_cast<double>(k) + 0.5) * h;
      double u = peak;
      if (t < ramp) u = kAcceleration * t;
      if (t > ramp + cruise) u = std::max(0.0, peak - kAcceleration * (t - ramp - cruise));
      u = std::min(u, (d - done) / h);
      v.push_back(sign * u);
      done += u * h;
    }
  };
  dwell(0.3);
  for (double a : {1e-4, 4e-4, 2e-3}) {
    stroke(a, stroke_speed);
    for (int c = 0; c < 3; ++c) {
      stroke(-2 * a, stroke_speed);
      stroke(2 * a, stroke_speed);
    }
    stroke(-a, stroke_speed);
    dwell(0.1);
  }
  SweepSignals s;
  s.where = "run 'model'";
  s.sample_rate_hz = fs;
  s.torque_constant_Nm_per_A = 1.0;
  s.lead_mm = kLead_mm;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise_Nm);
  double theta = 0.0, z = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const auto step = physics::lugre_step(kTruth, z, v[k], h);
    s.t_s.push_back(static_cast<double>(k) * h);
    // Sample k holds the mean torque over step k and the angle at its middle.
    s.torque_Nm.push_back(step.mean_friction_Nm + gauss(rng));
    s.current_A.push_back(s.torque_Nm.back());
    const double x_mm = (theta + 0.5 * v[k] * h) * kLead_mm / (2.0 * std::numbers::pi);
    s.position_mm.push_back(resolution_mm > 0.0 ? std::round(x_mm / resolution_mm) * resolution_mm
                                                : x_mm);
    s.velocity_rad_per_s.push_back(v[k]);
    theta += v[k] * h;
    z = step.z_next;
  }
  return s;
}

StaticFrictionFit exact_map() {
  StaticFrictionFit f;
  for (DirectionFrictionFit* d : {&f.positive, &f.negative}) {
    d->identified = true;
    d->coulomb_Nm = {kTruth.coulomb_Nm, 0.0};
    d->static_Nm = {kTruth.static_Nm, 0.0};
    d->stribeck_velocity_rad_s = {kTruth.stribeck_velocity_rad_s, 0.0};
    d->viscous_Nms_per_rad = {kTruth.viscous_Nms_per_rad, 0.0};
  }
  f.positive.direction = 1;
  f.negative.direction = -1;
  return f;
}

TEST(PreslidingFit, RecoversSigma0AndSigma1FromModelConsistentReversals) {
  const SweepSignals s = model_consistent_signals(0.003, 11);
  const SweepSegmentation seg = segment_sweep(s);
  ASSERT_EQ(seg.presliding.size(), 1u) << seg.report();
  EXPECT_GE(seg.presliding[0].reversals, 20);
  const PreslidingFit f = fit_presliding(s, seg, exact_map(), std::nullopt);
  ASSERT_TRUE(f.identified) << f.reason;
  EXPECT_NEAR(f.sigma0_Nm_per_rad.value, 5000.0, 0.03 * 5000.0) << f.report();
  EXPECT_NEAR(f.sigma1_Nms_per_rad.value, 3.0, 0.3 * 3.0) << f.report();
  // The reported uncertainties are honest: the truth within three standard deviations plus the
  // bias of smoothing the quantisation away (a few tenths of a percent on these sharp strokes).
  constexpr double kSmoothingBias = 0.01;
  EXPECT_LT(std::abs(f.sigma0_Nm_per_rad.value - 5000.0),
            3.0 * f.sigma0_Nm_per_rad.std + kSmoothingBias * 5000.0)
      << f.report();
  EXPECT_LT(std::abs(f.sigma1_Nms_per_rad.value - 3.0),
            3.0 * f.sigma1_Nms_per_rad.std + kSmoothingBias * 3.0)
      << f.report();
  EXPECT_LT(f.rms_residual_Nm, 0.02);
  EXPECT_FALSE(f.series.empty());
  EXPECT_GT(f.strokes, 20);
}

TEST(PreslidingFit, ReportsSigma1HonestlyFromAPositionQuantisedToAFifthOfTheBristleDeflection) {
  // Creep strokes at 0.004 rad/s recorded in counts of 0.05 µm (3.1e-5 rad; the bristles deflect
  // g/σ0 = 1.6e-4 rad): a count every 8 samples. Smoothing the staircase attenuates σ1 (errors
  // in its regressor, the bristle rate); the level-crossing reconstruction does not.
  const SweepSignals s = model_consistent_signals(0.003, 11, 5e-5, 0.004);
  const SweepSegmentation seg = segment_sweep(s);
  ASSERT_EQ(seg.presliding.size(), 1u) << seg.report();
  const PreslidingFit f = fit_presliding(s, seg, exact_map(), std::nullopt);
  ASSERT_TRUE(f.identified) << f.reason;
  EXPECT_TRUE(f.angle_from_level_crossings) << f.report();
  EXPECT_GT(f.repeated_angle_fraction, 0.5);
  EXPECT_LT(f.alternative_angle_weight, 0.01) << f.report();
  EXPECT_NEAR(f.sigma0_Nm_per_rad.value, 5000.0, 0.1 * 5000.0) << f.report();
  EXPECT_LT(std::abs(f.sigma0_Nm_per_rad.value - 5000.0), 2.0 * f.sigma0_Nm_per_rad.std)
      << f.report();
  const double s1 = f.sigma1_Nms_per_rad.value;
  EXPECT_TRUE(std::abs(s1 - 3.0) < 0.5 * 3.0 ||
              std::abs(s1 - 3.0) <= 2.0 * f.sigma1_Nms_per_rad.std)
      << f.report();
}

TEST(PreslidingFit, SaysWhyWithoutAPreslidingSegment) {
  const SweepSignals s = model_consistent_signals(0.003, 1);
  SweepSegmentation seg = segment_sweep(s);
  seg.presliding.clear();
  const PreslidingFit f = fit_presliding(s, seg, exact_map(), 0.004);
  EXPECT_FALSE(f.identified);
  EXPECT_NE(f.reason.find("no pre-sliding segment"), std::string::npos);
}

}  // namespace
}  // namespace drivecal::identify
