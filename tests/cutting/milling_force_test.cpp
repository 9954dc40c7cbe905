#include "drivecal/cutting/milling_force.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::cutting {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// The acceptance limit for the closed-form checks.
constexpr double kOnePercent = 0.01;
// Samples per tooth period for the closed-form checks: the sampled mean of a force with jumps at
// entry and exit converges like 1/samples; 720 per pitch keeps it below 0.4 % (10 % immersion,
// two straight teeth; the slot and half immersion stay below 0.2 %).
constexpr int kFineSamples = 720;

CuttingCoefficients al7075() {  // Altintas, Manufacturing Automation, ch. 2
  CuttingCoefficients k;
  k.Ktc_N_per_m2 = 796e6;
  k.Krc_N_per_m2 = 168e6;
  k.Kac_N_per_m2 = 222e6;
  k.Kte_N_per_m = 26.8e3;
  k.Kre_N_per_m = 27.9e3;
  k.Kae_N_per_m = 2.4e3;
  return k;
}

Tool flat_tool(int flutes, double diameter_m, double helix_rad = 0.0) {
  Tool t;
  t.id = 1;
  t.diameter_m = diameter_m;
  t.flutes = flutes;
  t.helix_angle_rad = helix_rad;
  t.flute_length_m = 0.040;
  return t;
}

Tool bull_nose_d16_r2() {
  Tool t;
  t.id = 3;
  t.shape = ToolShape::kBullNoseEndMill;
  t.diameter_m = 0.016;
  t.corner_radius_m = 0.002;
  t.flutes = 4;
  t.flute_length_m = 0.032;
  return t;
}

double wrap(double a) { return a - 2 * kPi * std::floor(a / (2 * kPi)); }

// One angular interval, in the machine frame, on every slice from the tip up to axial depth ap.
Engagement arc_engagement(double begin_rad, double end_rad, double ap_m, int slices) {
  Engagement e;
  e.slice_count = static_cast<std::size_t>(slices);
  const double dz = ap_m / slices;
  for (int i = 0; i < slices; ++i) {
    SliceEngagement& s = e.slices[static_cast<std::size_t>(i)];
    s.z_m = (i + 0.5) * dz;
    s.dz_m = dz;
    s.interval_count = 1;
    s.intervals[0].begin_rad = wrap(begin_rad);
    s.intervals[0].end_rad = s.intervals[0].begin_rad + (end_rad - begin_rad);
  }
  e.axial_depth_m = ap_m;
  return e;
}

enum class Cut { kUpMilling, kDownMilling, kSlot };

// The engagement of a straight cut, built from the geometry alone: the cutter's front half (behind
// it the material is gone) intersected with the strip of width a_e that the cut removes. With
// the clockwise (M3) spindle, a tooth on the left of the feed direction enters at the finished
// wall with zero chip: up-milling has its material on the left, down-milling on the right.
// θ_f is measured from the feed direction psi, counter-clockwise.
Engagement straight_cut(double R, Cut cut, double ae, double ap, int slices, double psi) {
  const double inner = std::asin((R - ae) / R);  // where the strip's inner edge meets the circle
  double lo = -kPi / 2, hi = kPi / 2;
  if (cut == Cut::kUpMilling) lo = inner;
  if (cut == Cut::kDownMilling) hi = -inner;
  Engagement e = arc_engagement(psi + lo, psi + hi, ap, slices);
  e.radial_depth_m = cut == Cut::kSlot ? 2 * R : ae;
  return e;
}

// Altintas, Manufacturing Automation (2nd ed.), ch. 2: mean forces per revolution of a straight
// or helical end mill with the linear edge-force model, in the feed frame (X_A along the feed,
// Y_A to its left, φ from +Y_A clockwise, tooth immersed from φ_st to φ_ex):
//   F̄x = {N a c/(8π)·[K_tc cos 2φ − K_rc(2φ − sin 2φ)] + N a/(2π)·[−K_te sin φ + K_re cos φ]}
//   F̄y = {N a c/(8π)·[K_tc(2φ − sin 2φ) + K_rc cos 2φ] − N a/(2π)·[K_te cos φ + K_re sin φ]}
//   F̄z = {N a/(2π)·[−K_ac c cos φ + K_ae φ]}                       (Altintas: dF_z = +dF_a)
//   T̄  = {N a R/(2π)·[−K_tc c cos φ + K_te φ]}                      (∫ dF_t·R)
// each {·} evaluated from φ_st to φ_ex.
struct MeanForces {
  double Fx = 0, Fy = 0, Fz = 0, T = 0;
};

MeanForces altintas_mean(const CuttingCoefficients& k, int N, double a, double R, double c,
                         double phi_st, double phi_ex) {
  auto at = [&](double p) {
    MeanForces m;
    m.Fx = N * a * c / (8 * kPi) *
               (k.Ktc_N_per_m2 * std::cos(2 * p) - k.Krc_N_per_m2 * (2 * p - std::sin(2 * p))) +
           N * a / (2 * kPi) * (-k.Kte_N_per_m * std::sin(p) + k.Kre_N_per_m * std::cos(p));
    m.Fy = N * a * c / (8 * kPi) *
               (k.Ktc_N_per_m2 * (2 * p - std::sin(2 * p)) + k.Krc_N_per_m2 * std::cos(2 * p)) -
           N * a / (2 * kPi) * (k.Kte_N_per_m * std::cos(p) + k.Kre_N_per_m * std::sin(p));
    m.Fz = N * a / (2 * kPi) * (-k.Kac_N_per_m2 * c * std::cos(p) + k.Kae_N_per_m * p);
    m.T = N * a * R / (2 * kPi) * (-k.Ktc_N_per_m2 * c * std::cos(p) + k.Kte_N_per_m * p);
    return m;
  };
  const MeanForces e = at(phi_ex), s = at(phi_st);
  return {e.Fx - s.Fx, e.Fy - s.Fy, e.Fz - s.Fz, e.T - s.T};
}

MeanForces altintas_straight_cut(const CuttingCoefficients& k, int N, double a, double R, double c,
                                 Cut cut, double ae) {
  const double swept = std::acos((R - ae) / R);
  switch (cut) {
    case Cut::kUpMilling:
      return altintas_mean(k, N, a, R, c, 0.0, swept);
    case Cut::kDownMilling:
      return altintas_mean(k, N, a, R, c, kPi - swept, kPi);
    case Cut::kSlot:
      break;
  }
  return altintas_mean(k, N, a, R, c, 0.0, kPi);
}

// The oracle in the machine frame for feed direction psi. drivecal gives the force on the tool
// with the axial force along −Z for positive K_ac (the general end-mill model,
// docs/cutting-model.md eq. 8), where Altintas' flat-end-mill expression takes +Z: F_z changes
// sign.
Eigen::Vector3d to_machine(const MeanForces& m, double psi) {
  return {m.Fx * std::cos(psi) - m.Fy * std::sin(psi), m.Fx * std::sin(psi) + m.Fy * std::cos(psi),
          -m.Fz};
}

void expect_within(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double relative,
                   const std::string& what) {
  // Each component within `relative` of the expected force's magnitude (a component near zero
  // has no meaningful relative error of its own).
  const double scale = expected.norm();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(actual[i], expected[i], relative * scale) << what << " component " << i;
  }
}

struct StraightCutCase {
  int flutes;
  double diameter_m;
  Cut cut;
  double ae_over_D;
  double psi_rad;  // feed direction in the machine frame
};

std::string case_name(const ::testing::TestParamInfo<StraightCutCase>& info) {
  const StraightCutCase& c = info.param;
  const char* cut = c.cut == Cut::kSlot ? "Slot" : c.cut == Cut::kUpMilling ? "Up" : "Down";
  return std::string(cut) + "_Z" + std::to_string(c.flutes) + "_D" +
         std::to_string(static_cast<int>(std::lround(c.diameter_m * 1000))) + "_ae" +
         std::to_string(static_cast<int>(std::lround(c.ae_over_D * 100))) + "pct_psi" +
         std::to_string(static_cast<int>(std::lround(wrap(c.psi_rad) / kDeg)));
}

class StraightCutClosedForm : public ::testing::TestWithParam<StraightCutCase> {};

TEST_P(StraightCutClosedForm, MeanForcesAndTorqueMatchAltintasWithinOnePercent) {
  const StraightCutCase& p = GetParam();
  const Tool tool = flat_tool(p.flutes, p.diameter_m);  // straight flutes
  const CuttingCoefficients k = al7075();
  const MillingForceModel model(tool, k);
  const double R = tool.radius_m(), ap = 0.004, c = 0.1e-3, ae = p.ae_over_D * p.diameter_m;
  const double omega = 1000.0 * 2 * kPi / 60;  // 1000 rev/min
  const Engagement e = straight_cut(R, p.cut, ae, ap, 4, p.psi_rad);
  const Eigen::Vector2d feed = c * Eigen::Vector2d(std::cos(p.psi_rad), std::sin(p.psi_rad));
  const RevolutionForces r = model.revolution(e, feed, omega, kFineSamples, 0.3);

  const MeanForces oracle = altintas_straight_cut(k, p.flutes, ap, R, c, p.cut, ae);
  expect_within(r.mean_force_N, to_machine(oracle, p.psi_rad), kOnePercent, "mean force");
  EXPECT_NEAR(r.mean_torque_Nm, oracle.T, kOnePercent * oracle.T);
  EXPECT_NEAR(r.mean_power_W, oracle.T * omega, kOnePercent * oracle.T * omega);
  // On the tool, with K_ac > 0: pulled down. In a slot and up-milling the workpiece also pushes
  // it back against the feed (down-milling tends to pull it forward: no sign to check).
  EXPECT_LT(r.mean_force_N.z(), 0.0);
  if (p.cut != Cut::kDownMilling) {
    EXPECT_LT(r.mean_force_N.head<2>().dot(feed), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Altintas, StraightCutClosedForm,
    ::testing::Values(StraightCutCase{4, 0.020, Cut::kSlot, 1.0, 0.0},
                      StraightCutCase{2, 0.012, Cut::kSlot, 1.0, 0.0},
                      StraightCutCase{3, 0.010, Cut::kSlot, 1.0, 0.0},
                      StraightCutCase{4, 0.020, Cut::kUpMilling, 0.5, 0.0},
                      StraightCutCase{4, 0.020, Cut::kDownMilling, 0.5, 0.0},
                      StraightCutCase{4, 0.020, Cut::kUpMilling, 0.25, 0.0},
                      StraightCutCase{4, 0.020, Cut::kDownMilling, 0.25, 0.0},
                      StraightCutCase{2, 0.012, Cut::kUpMilling, 0.1, 0.0},
                      StraightCutCase{2, 0.012, Cut::kDownMilling, 0.1, 0.0},
                      StraightCutCase{2, 0.012, Cut::kUpMilling, 0.75, 0.0},
                      StraightCutCase{2, 0.012, Cut::kDownMilling, 0.75, 0.0},
                      // Frame invariance: the same cuts fed along other directions.
                      StraightCutCase{4, 0.020, Cut::kSlot, 1.0, kPi / 2},
                      StraightCutCase{4, 0.020, Cut::kUpMilling, 0.5, 30 * kDeg},
                      StraightCutCase{4, 0.020, Cut::kDownMilling, 0.5, 135 * kDeg},
                      StraightCutCase{2, 0.012, Cut::kUpMilling, 0.25, -100 * kDeg},
                      StraightCutCase{2, 0.012, Cut::kDownMilling, 0.25, 200 * kDeg},
                      StraightCutCase{3, 0.010, Cut::kSlot, 1.0, -45 * kDeg}),
    case_name);

TEST(MillingForce, RevolutionMeansDoNotDependOnTheHelixAngle) {
  const CuttingCoefficients k = al7075();
  const double D = 0.020, R = 0.010, ap = 0.004, c = 0.1e-3, psi = 20 * kDeg;
  const Eigen::Vector2d feed = c * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  for (Cut cut : {Cut::kSlot, Cut::kDownMilling, Cut::kUpMilling}) {
    const Engagement e = straight_cut(R, cut, 0.5 * D, ap, 40, psi);
    const MeanForces oracle = altintas_straight_cut(k, 4, ap, R, c, cut, 0.5 * D);
    for (double helix : {0.0, 30 * kDeg, 45 * kDeg}) {
      const MillingForceModel model(flat_tool(4, D, helix), k);
      const RevolutionForces r = model.revolution(e, feed, 100.0, kFineSamples);
      expect_within(r.mean_force_N, to_machine(oracle, psi), kOnePercent,
                    "helix " + std::to_string(helix));
      EXPECT_NEAR(r.mean_torque_Nm, oracle.T, kOnePercent * oracle.T);
    }
  }
}

TEST(MillingForce, HelixSmoothsTheForceButNotItsMean) {
  // A helical edge spreads the entry over the axial depth: the peak drops, the mean stays.
  const CuttingCoefficients k = al7075();
  const Engagement e = straight_cut(0.010, Cut::kDownMilling, 0.005, 0.010, 40, 0.0);
  const Eigen::Vector2d feed(0.1e-3, 0.0);
  const RevolutionForces straight =
      MillingForceModel(flat_tool(4, 0.020), k).revolution(e, feed, 100.0, kFineSamples);
  const RevolutionForces helical =
      MillingForceModel(flat_tool(4, 0.020, 30 * kDeg), k).revolution(e, feed, 100.0, kFineSamples);
  EXPECT_LT(helical.peak_resultant_N, 0.9 * straight.peak_resultant_N);
  EXPECT_NEAR(helical.mean_torque_Nm, straight.mean_torque_Nm, 1e-3 * straight.mean_torque_Nm);
}

TEST(MillingForce, HelixLagsTheUpperEdgeBehindTheTip) {
  // Right-hand helix, clockwise spindle: the edge at height z trails the tip by z·tan β / R,
  // i.e. it sits counter-clockwise of the tip and reaches an angle later.
  const double beta = 30 * kDeg, R = 0.010, z = 0.005, lag = z * std::tan(beta) / R;
  const MillingForceModel model(flat_tool(4, 2 * R, beta), al7075());
  Engagement e = arc_engagement(-0.02, 0.02, 1e-4, 1);  // a thin slice, a narrow arc at θ = 0
  e.slices[0].z_m = z;
  const Eigen::Vector2d feed(1e-4, 0.0);
  EXPECT_EQ(model.at(e, -lag, feed, 100.0).cutting_teeth, 1);  // tip at −lag: edge at 0
  EXPECT_EQ(model.at(e, 0.0, feed, 100.0).cutting_teeth, 0);
  EXPECT_EQ(model.at(e, lag, feed, 100.0).cutting_teeth, 0);
}

TEST(MillingForce, TorqueIsTangentialForceTimesRadius) {
  // One straight tooth in the cut at θ: T = R·(F·t̂), t̂ = (−sin θ, cos θ).
  const Tool tool = flat_tool(2, 0.012);
  const MillingForceModel model(tool, al7075());
  const Engagement e = straight_cut(0.006, Cut::kDownMilling, 0.003, 0.004, 1, 0.0);
  for (double theta : {-80 * kDeg, -60 * kDeg, -35 * kDeg}) {  // inside [−90°, −30°]
    const ForceSample s = model.at(e, theta, Eigen::Vector2d(0.1e-3, 0.0), 150.0);
    ASSERT_EQ(s.cutting_teeth, 1);
    const double Ft = -s.force_N.x() * std::sin(theta) + s.force_N.y() * std::cos(theta);
    EXPECT_NEAR(s.torque_Nm, Ft * tool.radius_m(), 1e-9 * s.torque_Nm);
    EXPECT_NEAR(s.power_W, 150.0 * s.torque_Nm, 1e-9 * s.power_W);
    // Tangential force of the linear model, straight flute: (K_tc h + K_te)·a_p.
    const double h = 0.1e-3 * std::cos(theta);
    EXPECT_NEAR(Ft, (796e6 * h + 26.8e3) * 0.004, 1e-9 * Ft);
    EXPECT_NEAR(s.max_chip_thickness_m, h, 1e-15);
  }
}

// revolution() evaluates short revolutions edge by edge into a buffer (all teeth alike: tooth 0
// only, shifted; otherwise every tooth) and long ones (> 1024 samples) sample by sample: every
// path must give the aggregates of at() at the sample angles.
struct AggregateCase {
  double runout_m;
  bool broken_tooth;
  int samples_per_tooth;
  const char* path;
};

std::string aggregate_case_name(const ::testing::TestParamInfo<AggregateCase>& info) {
  return info.param.path;
}

class RevolutionAggregates : public ::testing::TestWithParam<AggregateCase> {};

TEST_P(RevolutionAggregates, AreThoseOfTheInstantaneousSamples) {
  const AggregateCase& c = GetParam();
  Tool tool = flat_tool(3, 0.016, 35 * kDeg);
  tool.runout_m = c.runout_m;
  tool.runout_angle_rad = 70 * kDeg;
  const MillingForceModel model(tool, al7075());
  // Two intervals on each slice (an island in the cut), one wrapping through θ = 0.
  Engagement e = straight_cut(0.008, Cut::kUpMilling, 0.006, 0.012, 24, 1.0);
  for (std::size_t i = 0; i < e.slice_count; ++i) {
    e.slices[i].interval_count = 2;
    e.slices[i].intervals[1] = {5.9, 6.6};
  }
  const Eigen::Vector2d feed(0.06e-3, 0.08e-3);
  EdgeState edges;
  edges.broken[1] = c.broken_tooth;
  const int spt = c.samples_per_tooth;
  const double theta0 = 0.7, omega = 300.0;
  const RevolutionForces r = model.revolution(e, feed, omega, spt, theta0, edges);
  const int samples = 3 * spt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double mean_T = 0, mean_res = 0, peak_res = 0, peak_T = 0;
  std::vector<double> tooth_T(3, 0.0);
  for (int k = 0; k < samples; ++k) {
    const double theta = theta0 - (k + 0.5) * 2 * kPi / samples;  // midpoints, clockwise
    const ForceSample s = model.at(e, theta, feed, omega, edges);
    mean += s.force_N / samples;
    mean_T += s.torque_Nm / samples;
    mean_res += s.force_N.head<2>().norm() / samples;
    peak_res = std::max(peak_res, s.force_N.head<2>().norm());
    peak_T = std::max(peak_T, s.torque_Nm);
    tooth_T[static_cast<std::size_t>(k / spt)] += s.torque_Nm / spt;
  }
  ASSERT_GT(mean_T, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.mean_force_N[i], mean[i], 1e-9 * mean.norm());
  EXPECT_NEAR(r.mean_torque_Nm, mean_T, 1e-9 * mean_T);
  EXPECT_NEAR(r.mean_resultant_N, mean_res, 1e-9 * mean_res);
  EXPECT_NEAR(r.peak_resultant_N, peak_res, 1e-9 * peak_res);
  EXPECT_NEAR(r.peak_torque_Nm, peak_T, 1e-9 * peak_T);
  EXPECT_NEAR(r.mean_power_W, mean_T * omega, 1e-9 * mean_T * omega);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(r.tooth_mean_torque_Nm[j], tooth_T[j], 1e-9);
  EXPECT_EQ(r.tooth_mean_torque_Nm[3], 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Paths, RevolutionAggregates,
    ::testing::Values(AggregateCase{8e-6, true, 16, "BufferedEveryTooth"},
                      AggregateCase{0.0, false, 16, "BufferedToothZeroShifted"},
                      AggregateCase{0.0, false, 341, "BufferedLargest"},
                      AggregateCase{0.0, false, 400, "SampleBySample"},
                      AggregateCase{8e-6, true, 400, "SampleBySampleEveryTooth"}),
    aggregate_case_name);

// A narrow arc θ ∈ [−30°, 30°] around the feed direction +X, straight flutes. With the
// revolution started at θ0 = 30° + (pitch − 60°)/2, tooth k sweeps the whole arc in tooth
// period k.
struct NarrowArc {
  int N;
  Tool tool;
  Engagement engagement;
  double theta0;
  double ap = 0.004;
  double c = 0.1e-3;
};

NarrowArc narrow_arc(int N, double D) {
  NarrowArc a{N, flat_tool(N, D), arc_engagement(-30 * kDeg, 30 * kDeg, 0.004, 2), 0.0};
  a.theta0 = 30 * kDeg + 0.5 * (2 * kPi / N - 60 * kDeg);
  return a;
}

TEST(MillingForce, BrokenToothLeavesItsChipToTheNextTooth) {
  const NarrowArc a = narrow_arc(3, 0.012);
  CuttingCoefficients k = al7075();
  k.Kte_N_per_m = k.Kre_N_per_m = k.Kae_N_per_m = 0.0;  // chip forces only
  const MillingForceModel model(a.tool, k);
  const Eigen::Vector2d feed(a.c, 0.0);
  const RevolutionForces healthy = model.revolution(a.engagement, feed, 100.0, 120, a.theta0);
  EdgeState edges;
  edges.broken[0] = true;
  const RevolutionForces broken = model.revolution(a.engagement, feed, 100.0, 120, a.theta0, edges);
  const double T = healthy.tooth_mean_torque_Nm[0];
  ASSERT_GT(T, 0.0);
  EXPECT_NEAR(healthy.tooth_mean_torque_Nm[1], T, 1e-9 * T);
  EXPECT_NEAR(healthy.tooth_mean_torque_Nm[2], T, 1e-9 * T);
  EXPECT_EQ(broken.tooth_mean_torque_Nm[0], 0.0);                // tooth 0 no longer cuts
  EXPECT_NEAR(broken.tooth_mean_torque_Nm[1], 2 * T, 1e-9 * T);  // tooth 1 takes both chips
  EXPECT_NEAR(broken.tooth_mean_torque_Nm[2], T, 1e-9 * T);      // tooth 2 as before
  // The material removed per revolution is the same: so is the mean of the chip forces.
  EXPECT_NEAR(broken.mean_torque_Nm, healthy.mean_torque_Nm, 1e-9 * healthy.mean_torque_Nm);
  expect_within(broken.mean_force_N, healthy.mean_force_N, 1e-9, "mean force");

  // Instantaneously: tooth 1 at θ = 10° (spindle at 10° − 120°) cuts twice the chip.
  const double theta = 10 * kDeg;
  const ForceSample s_healthy = model.at(a.engagement, theta - 2 * kPi / 3, feed, 100.0);
  const ForceSample s_broken = model.at(a.engagement, theta - 2 * kPi / 3, feed, 100.0, edges);
  EXPECT_NEAR(s_healthy.max_chip_thickness_m, a.c * std::cos(theta), 1e-15);
  EXPECT_NEAR(s_broken.max_chip_thickness_m, 2 * a.c * std::cos(theta), 1e-15);
  // Tooth 0 at that angle cuts nothing.
  EXPECT_EQ(model.at(a.engagement, theta, feed, 100.0, edges).cutting_teeth, 0);

  // Two teeth broken: the last takes three chips.
  edges.broken[1] = true;
  const RevolutionForces two = model.revolution(a.engagement, feed, 100.0, 120, a.theta0, edges);
  EXPECT_NEAR(two.tooth_mean_torque_Nm[2], 3 * T, 1e-9 * T);
  EXPECT_EQ(two.tooth_mean_torque_Nm[1], 0.0);
}

TEST(MillingForce, LostTipCutsNothing) {
  const MillingForceModel model(flat_tool(4, 0.020, 30 * kDeg), al7075());
  const Engagement e = straight_cut(0.010, Cut::kSlot, 0.020, 0.004, 8, 0.0);
  EdgeState edges;
  edges.tip_lost = true;
  const ForceSample s = model.at(e, 0.2, Eigen::Vector2d(1e-4, 0), 100.0, edges);
  EXPECT_EQ(s.force_N, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.torque_Nm, 0.0);
  EXPECT_EQ(s.cutting_teeth, 0);
  const RevolutionForces r = model.revolution(e, Eigen::Vector2d(1e-4, 0), 100.0, 32, 0.0, edges);
  EXPECT_EQ(r.mean_force_N, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.peak_resultant_N, 0.0);
  EXPECT_EQ(r.mean_torque_Nm, 0.0);
  EXPECT_EQ(r.torque_gain_Nm_per_m, 0.0);
  // ... and so do all teeth broken.
  EdgeState all;
  for (int j = 0; j < 4; ++j) all.broken[static_cast<std::size_t>(j)] = true;
  EXPECT_EQ(model.revolution(e, Eigen::Vector2d(1e-4, 0), 100.0, 32, 0.0, all).mean_torque_Nm, 0.0);
}

TEST(MillingForce, RunoutShiftsToothMeansButNotTheRevolutionMean) {
  NarrowArc a = narrow_arc(4, 0.020);
  const double rho = 10e-6, lambda = 20 * kDeg, R = 0.010;
  const CuttingCoefficients k = al7075();
  const Eigen::Vector2d feed(a.c, 0.0);
  const int spt = kFineSamples;
  const RevolutionForces centred =
      MillingForceModel(a.tool, k).revolution(a.engagement, feed, 100.0, spt, a.theta0);
  a.tool.runout_m = rho;
  a.tool.runout_angle_rad = lambda;
  const RevolutionForces eccentric =
      MillingForceModel(a.tool, k).revolution(a.engagement, feed, 100.0, spt, a.theta0);
  // Σ_j (r_j − r_{j−1}) = 0: with every tooth in contact the chip forces per revolution are those
  // without runout (the torque differs by O(ρ²) through r_j).
  expect_within(eccentric.mean_force_N, centred.mean_force_N, 1e-9, "revolution mean");
  EXPECT_NEAR(eccentric.mean_torque_Nm, centred.mean_torque_Nm, 1e-3 * centred.mean_torque_Nm);
  // Tooth j in period j: T_j = a_p r_j/φ_p·[K_tc(c·∫cos θ dθ + Δr_j·w) + K_te·w], ∫cos θ dθ over
  // [−30°, 30°] = 1, w = 60°, r_j = R + ρ cos(jφ_p − λ), Δr_j = r_j − r_{j−1}.
  const double pitch = kPi / 2, w = kPi / 3;
  double spread = 0;
  for (int j = 0; j < 4; ++j) {
    const double rj = R + rho * std::cos(j * pitch - lambda);
    const double dr = rho * (std::cos(j * pitch - lambda) - std::cos((j - 1) * pitch - lambda));
    const double Tj =
        a.ap * rj / pitch * (k.Ktc_N_per_m2 * (a.c * 1.0 + dr * w) + k.Kte_N_per_m * w);
    EXPECT_NEAR(eccentric.tooth_mean_torque_Nm[static_cast<std::size_t>(j)], Tj, kOnePercent * Tj)
        << "tooth " << j;
    spread = std::max(spread, std::abs(Tj / centred.tooth_mean_torque_Nm[0] - 1));
  }
  EXPECT_GT(spread, 0.05);  // the runout is visible per tooth (10 µm on a 0.1 mm chip)
}

TEST(MillingForce, EdgeAndCuttingFactorsScaleTheirParts) {
  const Tool tool = flat_tool(4, 0.020, 30 * kDeg);
  const CuttingCoefficients k = al7075();
  CuttingCoefficients chip_only = k;
  chip_only.Kte_N_per_m = chip_only.Kre_N_per_m = chip_only.Kae_N_per_m = 0.0;
  const Engagement e = straight_cut(0.010, Cut::kDownMilling, 0.004, 0.006, 12, 0.4);
  const Eigen::Vector2d feed(0.08e-3, 0.03e-3);
  const RevolutionForces full = MillingForceModel(tool, k).revolution(e, feed, 100.0);
  const RevolutionForces chip = MillingForceModel(tool, chip_only).revolution(e, feed, 100.0);
  EdgeState worn;
  worn.cutting_factor = 1.1;
  worn.edge_factor = 1.6;
  const RevolutionForces scaled =
      MillingForceModel(tool, k).revolution(e, feed, 100.0, 32, 0, worn);
  const Eigen::Vector3d expected =
      1.1 * chip.mean_force_N + 1.6 * (full.mean_force_N - chip.mean_force_N);
  expect_within(scaled.mean_force_N, expected, 1e-9, "worn");
  EXPECT_NEAR(scaled.mean_torque_Nm,
              1.1 * chip.mean_torque_Nm + 1.6 * (full.mean_torque_Nm - chip.mean_torque_Nm),
              1e-9 * full.mean_torque_Nm);
}

TEST(MillingForce, ProcessGainsAreTheDerivativesOfTheMeansWithRespectToFeed) {
  const double psi = 30 * kDeg;
  const Eigen::Vector2d dir(std::cos(psi), std::sin(psi));
  const double c = 0.1e-3;
  // Without runout the teeth in cut do not depend on the feed (h = 0 only at θ_f = ±90°): the
  // sampled means are smooth in f_t and a central difference checks the analytic gains tightly.
  // With runout the angle where h_j = 0 moves with f_t: without edge coefficients the force is
  // continuous there and the gains stay exact (finer sampling, wider step, since samples switch
  // in and out); with edge coefficients the gains omit the edge-force step that moves with that
  // angle (docs/cutting-model.md, "Process gain"), about 1.5 % here (5 µm runout, 0.1 mm/tooth).
  struct Case {
    double runout_m;
    bool edge_forces;
    int samples_per_tooth;
    double dc_m;
    double tolerance;
  };
  for (const Case& k : {Case{0.0, true, 64, 1e-6, 1e-3}, Case{5e-6, false, 2048, 5e-6, 2e-3},
                        Case{5e-6, true, 2048, 5e-6, 0.03}}) {
    Tool tool = flat_tool(4, 0.020, 30 * kDeg);
    tool.runout_m = k.runout_m;
    tool.runout_angle_rad = 0.3;
    CuttingCoefficients coefficients = al7075();
    if (!k.edge_forces) {
      coefficients.Kte_N_per_m = coefficients.Kre_N_per_m = coefficients.Kae_N_per_m = 0.0;
    }
    const MillingForceModel model(tool, coefficients);
    for (Cut cut : {Cut::kSlot, Cut::kDownMilling, Cut::kUpMilling}) {
      const Engagement e = straight_cut(0.010, cut, 0.006, 0.004, 20, psi);
      const int spt = k.samples_per_tooth;
      const RevolutionForces r = model.revolution(e, c * dir, 100.0, spt);
      const RevolutionForces up = model.revolution(e, (c + k.dc_m) * dir, 100.0, spt);
      const RevolutionForces down = model.revolution(e, (c - k.dc_m) * dir, 100.0, spt);
      const double dres = (up.mean_resultant_N - down.mean_resultant_N) / (2 * k.dc_m);
      const double dT = (up.mean_torque_Nm - down.mean_torque_Nm) / (2 * k.dc_m);
      EXPECT_NEAR(r.resultant_gain_N_per_m, dres, k.tolerance * dres)
          << k.runout_m << " " << k.edge_forces;
      EXPECT_NEAR(r.torque_gain_Nm_per_m, dT, k.tolerance * dT)
          << k.runout_m << " " << k.edge_forces;
      EXPECT_GT(r.resultant_gain_N_per_m, 0.0);
    }
  }
  // Straight-flute slot: ∂T̄/∂c = N a R K_tc/π (from the closed form above).
  const MillingForceModel straight(flat_tool(4, 0.020), al7075());
  const Engagement slot = straight_cut(0.010, Cut::kSlot, 0.020, 0.004, 1, 0.0);
  const RevolutionForces r = straight.revolution(slot, Eigen::Vector2d(0.1e-3, 0), 100.0, 360);
  const double expected = 4 * 0.004 * 0.010 * 796e6 / kPi;
  EXPECT_NEAR(r.torque_gain_Nm_per_m, expected, kOnePercent * expected);
}

TEST(MillingForce, BullNoseCornerChipAndForceFollowKappa) {
  // A thin slice where κ = 45°, one straight tooth at θ = 0 with the feed along +X: chip
  // h·sin κ, radial force along the edge normal n = (sin κ, 0, −cos κ): F_z/(−F_x) = cot κ.
  Tool tool = bull_nose_d16_r2();
  CuttingCoefficients k = al7075();
  k.Kac_N_per_m2 = k.Kae_N_per_m = 0.0;
  k.Kte_N_per_m = k.Kre_N_per_m = 0.0;
  const MillingForceModel model(tool, k);
  const double rc = 0.002, z45 = rc * (1 - std::cos(kPi / 4)), dz = 1e-6;
  Engagement e = arc_engagement(-0.1, 0.1, dz, 1);
  e.slices[0].z_m = z45;
  const double f = 0.1e-3;
  const ForceSample s = model.at(e, 0.0, Eigen::Vector2d(f, 0.0), 100.0);
  ASSERT_EQ(s.cutting_teeth, 1);
  EXPECT_NEAR(s.max_chip_thickness_m, f * std::sin(kPi / 4), 1e-12);
  EXPECT_NEAR(s.force_N.z() / -s.force_N.x(), 1.0, 1e-6);
  // Chip width db = dz / sin κ: the tangential force is K_tc·(h sin κ)·(dz/sin κ) = K_tc h dz.
  EXPECT_NEAR(s.force_N.y(), 796e6 * f * dz, 1e-4 * 796e6 * f * dz);
  EXPECT_NEAR(s.torque_Nm, s.force_N.y() * tool.radius_at_m(z45), 1e-9 * s.torque_Nm);
  EXPECT_LT(tool.radius_at_m(z45), tool.radius_m());
  // With the axial coefficient alone the force lies along −a = −(cos κ, 0, sin κ).
  CuttingCoefficients axial;
  axial.Ktc_N_per_m2 = 1.0;  // must be positive; negligible
  axial.Kac_N_per_m2 = 300e6;
  const ForceSample sa = MillingForceModel(tool, axial).at(e, 0.0, Eigen::Vector2d(f, 0), 100.0);
  EXPECT_LT(sa.force_N.z(), 0.0);
  EXPECT_NEAR(sa.force_N.x() / sa.force_N.z(), 1.0, 1e-6);
}

TEST(MillingForce, BullNoseEdgeLengthIsTheCornerArc) {
  // Edge forces only (feed 1 nm: the chip term is 1e-5 of the edge term), the corner cut in a
  // slot: each tooth rubs half a revolution, T̄ = N/2 · K_te ∫ r ds over the quarter-circle arc,
  // ∫ r ds = r_c·[(R − r_c)·π/2 + r_c].
  const Tool tool = bull_nose_d16_r2();
  const MillingForceModel model(tool, al7075());
  const double R = 0.008, rc = 0.002;
  const Engagement e = straight_cut(R, Cut::kSlot, 2 * R, rc, 64, 0.0);
  const RevolutionForces r = model.revolution(e, Eigen::Vector2d(1e-9, 0.0), 100.0, 90);
  const double expected = 4 / 2.0 * 26.8e3 * rc * ((R - rc) * kPi / 2 + rc);
  EXPECT_NEAR(r.mean_torque_Nm, expected, 0.005 * expected);
  // The same slot cut on the cylinder above the corner has the edge length a_p.
  Engagement high = straight_cut(R, Cut::kSlot, 2 * R, rc, 8, 0.0);
  for (std::size_t i = 0; i < 8; ++i) high.slices[i].z_m += 0.005;
  const RevolutionForces rh = model.revolution(high, Eigen::Vector2d(1e-9, 0.0), 100.0, 90);
  const double expected_high = 4 / 2.0 * 26.8e3 * rc * R;
  EXPECT_NEAR(rh.mean_torque_Nm, expected_high, 0.005 * expected_high);
}

TEST(MillingForce, AirAndShankCutNothing) {
  const MillingForceModel model(flat_tool(4, 0.020), al7075());
  Engagement air;
  air.slice_count = 3;
  for (std::size_t i = 0; i < 3; ++i) {
    air.slices[i].z_m = 0.001 * (i + 0.5);
    air.slices[i].dz_m = 0.001;
  }
  EXPECT_EQ(model.at(air, 0.0, Eigen::Vector2d(1e-4, 0), 100.0).force_N, Eigen::Vector3d::Zero());
  // Material only above the 40 mm flutes: the shank does not cut.
  Engagement shank = arc_engagement(-kPi / 2, kPi / 2, 0.004, 4);
  for (std::size_t i = 0; i < 4; ++i) shank.slices[i].z_m += 0.041;
  EXPECT_EQ(model.revolution(shank, Eigen::Vector2d(1e-4, 0), 100.0).mean_torque_Nm, 0.0);
  // Zero feed: no chip, no edge rubbing (h ≤ 0 does not cut).
  const Engagement slot = straight_cut(0.010, Cut::kSlot, 0.020, 0.004, 4, 0.0);
  EXPECT_EQ(model.revolution(slot, Eigen::Vector2d::Zero(), 100.0).mean_torque_Nm, 0.0);
}

TEST(MillingForce, WholeCircleIntervalIsHandled) {
  // An interval of 2π (a plunge into a closed pocket floor) engages every angle: h = f·u > 0 on
  // the half facing the feed, so the result equals the slot's.
  const MillingForceModel model(flat_tool(4, 0.020), al7075());
  const Engagement full = arc_engagement(1.0, 1.0 + 2 * kPi, 0.004, 2);
  const Engagement slot = straight_cut(0.010, Cut::kSlot, 0.020, 0.004, 2, 0.0);
  const Eigen::Vector2d feed(1e-4, 0);
  const RevolutionForces a = model.revolution(full, feed, 100.0, 90);
  const RevolutionForces b = model.revolution(slot, feed, 100.0, 90);
  expect_within(a.mean_force_N, b.mean_force_N, 1e-9, "full circle");
}

TEST(MillingForce, OverlappingIntervalsCountOnce) {
  const MillingForceModel model(flat_tool(4, 0.020, 30 * kDeg), al7075());
  const Engagement slot = straight_cut(0.010, Cut::kSlot, 0.020, 0.004, 4, 0.0);
  Engagement split = slot;
  for (std::size_t i = 0; i < split.slice_count; ++i) {
    SliceEngagement& s = split.slices[i];
    s.interval_count = 3;
    s.intervals[0] = {wrap(-kPi / 2), wrap(-kPi / 2) + kPi / 2 + 0.2};  // −90° … 11.5°
    s.intervals[1] = {0.1, kPi / 2};                                    // 5.7° … 90°
    s.intervals[2] = {0.3, 0.5};                                        // inside the second
  }
  const Eigen::Vector2d feed(1e-4, 0);
  for (int spt : {32, 400}) {  // buffered and sample by sample
    const RevolutionForces a = model.revolution(slot, feed, 100.0, spt);
    const RevolutionForces b = model.revolution(split, feed, 100.0, spt);
    expect_within(b.mean_force_N, a.mean_force_N, 1e-9, "split");
    EXPECT_NEAR(b.peak_resultant_N, a.peak_resultant_N, 1e-9 * a.peak_resultant_N);
  }
  const ForceSample a = model.at(slot, 0.4, feed, 100.0);
  const ForceSample b = model.at(split, 0.4, feed, 100.0);
  EXPECT_NEAR(b.torque_Nm, a.torque_Nm, 1e-12);
}

TEST(MillingForce, ModelRejectsInvalidToolOrCoefficients) {
  Tool bad = flat_tool(4, 0.020);
  bad.flutes = 0;
  EXPECT_THROW(MillingForceModel(bad, al7075()), InputError);
  CuttingCoefficients zero;
  EXPECT_THROW(MillingForceModel(flat_tool(4, 0.020), zero), InputError);
}

TEST(MillingForce, AtAndRevolutionDoNotAllocate) {
  Tool tool = flat_tool(4, 0.020, 30 * kDeg);
  tool.runout_m = 5e-6;
  const MillingForceModel model(tool, al7075());
  const Engagement e = straight_cut(0.010, Cut::kDownMilling, 0.006, 0.020, 64, 0.5);
  EdgeState edges;
  edges.broken[2] = true;
  test::g_allocations = 0;
  test::g_count_allocations = true;
  const ForceSample s = model.at(e, 0.3, Eigen::Vector2d(1e-4, 0), 100.0, edges);
  const RevolutionForces r = model.revolution(e, Eigen::Vector2d(1e-4, 0), 100.0, 32, 0.0, edges);
  const RevolutionForces uniform = model.revolution(e, Eigen::Vector2d(1e-4, 0), 100.0, 32);
  const RevolutionForces fine = model.revolution(e, Eigen::Vector2d(1e-4, 0), 100.0, 400);
  test::g_count_allocations = false;
  EXPECT_EQ(test::g_allocations.load(), 0);
  EXPECT_GT(s.torque_Nm, 0.0);
  EXPECT_GT(r.mean_torque_Nm, 0.0);
  EXPECT_GT(uniform.mean_torque_Nm, 0.0);
  EXPECT_GT(fine.mean_torque_Nm, 0.0);
}

}  // namespace
}  // namespace drivecal::cutting
