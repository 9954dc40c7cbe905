// Identification of an independent synthetic plant (synthetic_plant.hpp): the targets,
// and the segmentation's edge cases (no pre-sliding, one direction, saturated current).
#include "synthetic_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/identify/sweep_identification.hpp"

namespace drivecal::identify {
namespace {

using testing::SyntheticFriction;
using testing::SyntheticPlant;
using testing::SyntheticSweep;

// Targets of issue 3 §1.
constexpr double kInertiaTolerance = 0.02;
constexpr double kCoulombTolerance = 0.03;
constexpr double kStaticTolerance = 0.05;
constexpr double kViscousTolerance = 0.05;
constexpr double kStribeckTolerance = 0.15;
constexpr double kSigma0Tolerance = 0.30;
constexpr double kSigma1Tolerance = 0.50;

double relative_error(double value, double truth) { return std::abs(value / truth - 1.0); }

void expect_direction_within_targets(const DirectionFrictionFit& f, const SyntheticFriction& t) {
  ASSERT_TRUE(f.identified) << f.reason;
  EXPECT_LT(relative_error(f.coulomb_Nm.value, t.coulomb_Nm), kCoulombTolerance);
  EXPECT_LT(relative_error(f.static_Nm.value, t.static_Nm), kStaticTolerance);
  EXPECT_LT(relative_error(f.viscous_Nms_per_rad.value, t.viscous_Nms_per_rad), kViscousTolerance);
  EXPECT_LT(relative_error(f.stribeck_velocity_rad_s.value, t.stribeck_velocity_rad_s),
            kStribeckTolerance);
  for (const Estimate* e :
       {&f.coulomb_Nm, &f.static_Nm, &f.viscous_Nms_per_rad, &f.stribeck_velocity_rad_s}) {
    EXPECT_TRUE(std::isfinite(e->std));
    EXPECT_GT(e->std, 0.0);
  }
}

bool any_discarded_with(const SweepSegmentation& s, SegmentKind kind, const std::string& text) {
  for (const DiscardedSegment& d : s.discarded) {
    if (d.kind == kind && d.reason.find(text) != std::string::npos) return true;
  }
  return false;
}

class SyntheticPlantIdentification : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto capture = testing::simulate_synthetic_sweep(SyntheticPlant{}, SyntheticSweep{});
    result_ = new SweepIdentification(identify_sweep(capture.run, capture.datasheet));
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  static SweepIdentification* result_;
};
SweepIdentification* SyntheticPlantIdentification::result_ = nullptr;

TEST_F(SyntheticPlantIdentification, FindsPlateausBothWaysRampsAndOnePreslidingSegment) {
  const SweepSegmentation& s = result_->segmentation;
  int positive = 0, negative = 0;
  for (const Plateau& p : s.plateaus) (p.direction > 0 ? positive : negative)++;
  EXPECT_EQ(positive, 11) << s.report();
  EXPECT_EQ(negative, 11) << s.report();
  EXPECT_GE(s.ramps.size(), 8u);
  ASSERT_EQ(s.presliding.size(), 1u) << s.report();
  EXPECT_GE(s.presliding[0].reversals, 12);
  EXPECT_NEAR(s.angle_scale_ratio, 1.0, 1e-3);
  EXPECT_FALSE(s.saturation_current_A.has_value());
}

TEST_F(SyntheticPlantIdentification, RecoversInertiaWithinTwoPercent) {
  const InertiaFit& f = result_->inertia;
  ASSERT_TRUE(f.identified) << f.reason;
  const double truth = SyntheticPlant{}.equivalent_inertia_kgm2();
  EXPECT_LT(relative_error(f.inertia_kgm2.value, truth), kInertiaTolerance) << f.report();
  EXPECT_LT(f.inertia_kgm2.relative_std(), kInertiaTolerance);
  EXPECT_GT(f.inertia_kgm2.std, 0.0);
  EXPECT_FALSE(f.series.empty());
}

TEST_F(SyntheticPlantIdentification, RecoversTheStaticMapOfEachDirectionWithinTargets) {
  const SyntheticPlant plant;
  expect_direction_within_targets(result_->friction.positive, plant.positive);
  expect_direction_within_targets(result_->friction.negative, plant.negative);
}

TEST_F(SyntheticPlantIdentification, RecoversSigma0AndReportsSigma1Honestly) {
  const SyntheticPlant plant;
  const PreslidingFit& f = result_->presliding;
  ASSERT_TRUE(f.identified) << f.reason;
  EXPECT_LT(relative_error(f.sigma0_Nm_per_rad.value, plant.sigma0_Nm_per_rad), kSigma0Tolerance)
      << f.report();
  const bool close =
      relative_error(f.sigma1_Nms_per_rad.value, plant.sigma1_Nms_per_rad) < kSigma1Tolerance;
  const bool covered = std::abs(f.sigma1_Nms_per_rad.value - plant.sigma1_Nms_per_rad) <=
                       2.0 * f.sigma1_Nms_per_rad.std;
  EXPECT_TRUE(close || covered) << f.report();
  EXPECT_TRUE(std::isfinite(f.sigma0_Nm_per_rad.std));
}

TEST_F(SyntheticPlantIdentification,
       ProfileFrictionTakesThePositiveDirectionAndStandardDeviations) {
  const ProfileFriction p = result_->profile_friction(1);
  EXPECT_EQ(p.value.coulomb_Nm, result_->friction.positive.coulomb_Nm.value);
  EXPECT_EQ(p.std.static_Nm, result_->friction.positive.static_Nm.std);
  EXPECT_EQ(p.value.sigma0_Nm_per_rad, result_->presliding.sigma0_Nm_per_rad.value);
  const ProfileFriction n = result_->profile_friction(-1);
  EXPECT_EQ(n.value.coulomb_Nm, result_->friction.negative.coulomb_Nm.value);
  EXPECT_NO_THROW(result_->lugre().positive.validate("identified"));
  EXPECT_NO_THROW(result_->lugre().negative.validate("identified"));
}

TEST_F(SyntheticPlantIdentification, BriefReportNamesEveryResult) {
  const std::string r = result_->summary.brief_report();
  for (const char* text : {"J_e", "friction +", "friction −", "σ0", "σ1", "plateaus"}) {
    EXPECT_NE(r.find(text), std::string::npos) << text << "\n" << r;
  }
  EXPECT_TRUE(result_->summary.inertia_identified);
  EXPECT_TRUE(result_->summary.friction_identified);
  EXPECT_TRUE(result_->summary.presliding_identified);
  EXPECT_NE(result_->report().find("discarded"), std::string::npos);
}

TEST_F(SyntheticPlantIdentification, TakesASmallDirectionAsymmetryAsFrictionNotAsALoad) {
  // 0.45 against 0.48 N·m: the friction's own asymmetry, kept per direction.
  const LoadTorqueEstimate& load = result_->friction.load;
  EXPECT_EQ(load.source, LoadTorqueEstimate::Source::none) << load.decision;
  EXPECT_LT(load.offset_ratio, StaticFrictionOptions{}.load_detection_ratio);
  EXPECT_GE(load.matched_pairs, 5);
}

// A vertical axis: symmetric friction and a net weight of twice the Coulomb level (S2).
SyntheticPlant vertical_plant() {
  SyntheticPlant p;
  p.negative = p.positive;
  p.load_torque_Nm = 0.9;
  return p;
}

const SweepIdentification& vertical_identification() {
  static const SweepIdentification id = [] {
    const auto capture = testing::simulate_synthetic_sweep(vertical_plant(), SyntheticSweep{});
    return identify_sweep(capture.run, capture.datasheet);
  }();
  return id;
}

TEST(SyntheticPlantConstantLoad, EstimatesTheNetWeightAndMeetsTheTargetsOfBothDirections) {
  const SyntheticPlant plant = vertical_plant();
  const SweepIdentification& id = vertical_identification();
  const LoadTorqueEstimate& load = id.friction.load;
  ASSERT_EQ(load.source, LoadTorqueEstimate::Source::estimated) << load.decision;
  std::cout << "[ measured ] vertical synthetic axis: " << load.decision << "; T_C "
            << id.friction.positive.coulomb_Nm.value << " / "
            << id.friction.negative.coulomb_Nm.value << " N·m (true " << plant.positive.coulomb_Nm
            << ")\n";
  // T_L within 3 % of the Coulomb level (the scale the friction targets are on).
  EXPECT_LT(std::abs(load.load_torque_Nm.value - plant.load_torque_Nm),
            kCoulombTolerance * plant.positive.coulomb_Nm)
      << load.decision;
  EXPECT_GT(load.load_torque_Nm.std, 0.0);
  EXPECT_LT(load.load_torque_Nm.std, 0.01 * plant.load_torque_Nm);
  expect_direction_within_targets(id.friction.positive, plant.positive);
  expect_direction_within_targets(id.friction.negative, plant.negative);
  ASSERT_TRUE(id.inertia.identified) << id.inertia.reason;
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, plant.equivalent_inertia_kgm2()),
            kInertiaTolerance)
      << id.inertia.report();
  ASSERT_TRUE(id.presliding.identified) << id.presliding.reason;
  EXPECT_LT(relative_error(id.presliding.sigma0_Nm_per_rad.value, plant.sigma0_Nm_per_rad),
            kSigma0Tolerance)
      << id.presliding.report();
  EXPECT_NE(id.summary.brief_report().find("constant load torque"), std::string::npos);
}

TEST(SyntheticPlantConstantLoad, FindsANetWeightOfAFifthOfTheCoulombLevel) {
  // A nearly balanced vertical axis: 0.1 N·m net weight against 0.45 N·m Coulomb friction.
  SyntheticPlant plant = vertical_plant();
  plant.load_torque_Nm = 0.1;
  const auto capture = testing::simulate_synthetic_sweep(plant, SyntheticSweep{});
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  const LoadTorqueEstimate& load = id.friction.load;
  ASSERT_EQ(load.source, LoadTorqueEstimate::Source::estimated) << load.decision;
  EXPECT_NEAR(load.load_torque_Nm.value, plant.load_torque_Nm,
              kCoulombTolerance * plant.positive.coulomb_Nm)
      << load.decision;
  expect_direction_within_targets(id.friction.positive, plant.positive);
  expect_direction_within_targets(id.friction.negative, plant.negative);
}

TEST(SyntheticPlantConstantLoad, KeepsTheOffsetInTheCoulombLevelsWhenTheEstimateIsSwitchedOff) {
  const auto capture = testing::simulate_synthetic_sweep(vertical_plant(), SyntheticSweep{});
  IdentifyOptions options;
  options.friction.load_torque = LoadTorqueMode::none;
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet, options);
  EXPECT_EQ(id.friction.load.source, LoadTorqueEstimate::Source::none);
  EXPECT_GT(id.friction.load.offset_ratio, 1.0);
  EXPECT_NE(id.friction.load.decision.find("not estimated"), std::string::npos);
  // The negative direction would need a negative Coulomb level: held at its bound and warned.
  bool warned = false;
  for (const auto& w : id.summary.warnings) warned |= w.find("constant load torque?") != w.npos;
  EXPECT_TRUE(warned);
}

TEST(SyntheticPlantConstantLoad, SubtractsAGivenLoadTorqueBeforeEveryFit) {
  const SyntheticPlant plant = vertical_plant();
  const auto capture = testing::simulate_synthetic_sweep(plant, SyntheticSweep{});
  IdentifyOptions options;
  options.signals.load_torque_Nm = plant.load_torque_Nm;
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet, options);
  EXPECT_EQ(id.friction.load.source, LoadTorqueEstimate::Source::given);
  EXPECT_EQ(id.friction.load.load_torque_Nm.value, plant.load_torque_Nm);
  EXPECT_LT(id.friction.load.offset_ratio, 0.05);
  expect_direction_within_targets(id.friction.positive, plant.positive);
  expect_direction_within_targets(id.friction.negative, plant.negative);
}

TEST(LoadTorqueOffset, PairsPlateausOfEqualSpeedInterpolatingTheNegativeDirection) {
  // T(v) = 0.3 + sgn(v)·(0.5 + 0.01|v|): offset 0.3, friction 0.5 + 0.01|v|.
  std::vector<Plateau> plateaus;
  const auto add = [&](double v) {
    Plateau p;
    p.direction = v > 0 ? 1 : -1;
    p.velocity_rad_per_s = v;
    p.torque_Nm = 0.3 + (v > 0 ? 1.0 : -1.0) * (0.5 + 0.01 * std::abs(v));
    plateaus.push_back(p);
  };
  for (double v : {1.0, 2.0, 5.0, 10.0, 40.0}) add(v);  // matched at 2, 5, 10, 40 only:
  for (double v : {-1.5, -4.0, -10.0, -60.0}) add(v);   // 1 is below the negative range
  const LoadTorqueEstimate e = load_torque_offset(plateaus);
  EXPECT_EQ(e.matched_pairs, 4);
  EXPECT_NEAR(e.offset_Nm, 0.3, 1e-12);
  EXPECT_NEAR(e.offset_ratio, 0.3 / (0.5 + 0.01 * (2.0 + 5.0 + 10.0 + 40.0) / 4.0), 1e-12);
  EXPECT_TRUE(std::isnan(load_torque_offset({plateaus.front()}).offset_ratio));
}

TEST(SyntheticPlantEdgeCases, ReportsSigma0AndSigma1AsNotIdentifiedWithoutPresliding) {
  SyntheticSweep sweep;
  sweep.presliding = false;
  const auto capture = testing::simulate_synthetic_sweep(SyntheticPlant{}, sweep);
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  EXPECT_TRUE(id.segmentation.presliding.empty()) << id.segmentation.report();
  EXPECT_FALSE(id.presliding.identified);
  EXPECT_FALSE(id.summary.presliding_identified);
  const ProfileFriction p = id.profile_friction(1);
  EXPECT_TRUE(std::isnan(p.value.sigma0_Nm_per_rad));
  EXPECT_TRUE(std::isnan(p.value.sigma1_Nms_per_rad));
  EXPECT_TRUE(std::isinf(p.std.sigma0_Nm_per_rad));
  EXPECT_TRUE(std::isinf(p.std.sigma1_Nms_per_rad));
  EXPECT_NE(id.summary.brief_report().find("σ0, σ1 not identified"), std::string::npos);
  // The rest is unaffected.
  EXPECT_TRUE(id.inertia.identified);
  EXPECT_LT(relative_error(p.value.coulomb_Nm, SyntheticPlant{}.positive.coulomb_Nm),
            kCoulombTolerance);
}

TEST(SyntheticPlantEdgeCases, IdentifiesTheOneDirectionASweepHoldsPlateausFor) {
  SyntheticSweep sweep;
  sweep.negative_direction = false;
  const SyntheticPlant plant;
  const auto capture = testing::simulate_synthetic_sweep(plant, sweep);
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  expect_direction_within_targets(id.friction.positive, plant.positive);
  EXPECT_FALSE(id.friction.negative.identified);
  EXPECT_NE(id.friction.negative.reason.find("plateaus"), std::string::npos);
  // The profile's negative direction borrows the positive one; the fits that need both say so.
  EXPECT_EQ(id.profile_friction(-1).value.coulomb_Nm, id.friction.positive.coulomb_Nm.value);
  ASSERT_TRUE(id.inertia.identified) << id.inertia.reason;
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, plant.equivalent_inertia_kgm2()),
            kInertiaTolerance);
  ASSERT_TRUE(id.presliding.identified) << id.presliding.reason;
  EXPECT_FALSE(id.presliding.warnings.empty());
}

TEST(SyntheticPlantEdgeCases, DiscardsRampsWhoseCurrentCommandSaturates) {
  SyntheticPlant plant;
  plant.current_limit_A = 5.5;  // the 1500 rad/s² ramps need about 6.9 A
  SyntheticSweep sweep;
  sweep.record_nominal_current = true;
  const auto capture = testing::simulate_synthetic_sweep(plant, sweep);
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  const SweepSegmentation& s = id.segmentation;
  ASSERT_TRUE(s.saturation_current_A.has_value()) << s.report();
  EXPECT_NEAR(*s.saturation_current_A, 5.5, 1e-9);
  EXPECT_TRUE(any_discarded_with(s, SegmentKind::kRamp, "saturated")) << s.report();
  for (const Ramp& r : s.ramps) EXPECT_LT(std::abs(r.acceleration_rad_per_s2), 1200.0);
  // The plateau ramps at 800 rad/s² stay within the limit and still give J_e.
  ASSERT_TRUE(id.inertia.identified) << id.inertia.reason;
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, plant.equivalent_inertia_kgm2()),
            kInertiaTolerance);
}

TEST(SyntheticPlantEdgeCases, DetectsACurrentClippedByTheAdcWithoutTheCommand) {
  SyntheticPlant plant;
  plant.current_full_scale_A = 5.0;  // measurement clips; the drive itself is not limited
  const auto capture = testing::simulate_synthetic_sweep(plant, SyntheticSweep{});
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  const SweepSegmentation& s = id.segmentation;
  ASSERT_TRUE(s.saturation_current_A.has_value()) << s.report();
  EXPECT_NEAR(*s.saturation_current_A, 5.0, 1e-9);
  EXPECT_TRUE(any_discarded_with(s, SegmentKind::kRamp, "saturated (at 5 A)")) << s.report();
  ASSERT_TRUE(id.inertia.identified);
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, plant.equivalent_inertia_kgm2()),
            kInertiaTolerance);
}

TEST(SyntheticPlantEdgeCases, RejectsRunsThatAreNotUsableSweepsNamingTheProblem) {
  auto capture = testing::simulate_synthetic_sweep(SyntheticPlant{}, SyntheticSweep{});
  capture::Run run = capture.run;
  run.datasets.erase("velocity");
  try {
    identify_sweep(run, capture.datasheet);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), "run 'synthetic_sweep'");
  }
  run = capture.run;
  run.datasets["current"].unit = "mA";
  EXPECT_THROW(identify_sweep(run, capture.datasheet), InputError);
  run = capture.run;
  run.kind = capture::RunKind::kImpulse;
  EXPECT_THROW(identify_sweep(run, capture.datasheet), InputError);
  run = capture.run;
  run.datasets["position"].values.pop_back();
  EXPECT_THROW(identify_sweep(run, capture.datasheet), InputError);
  IdentifyOptions o;
  o.segmentation.smoothing_window_s = -1.0;
  try {
    identify_sweep(capture.run, capture.datasheet, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "SegmentationOptions.smoothing_window_s");
  }
}

TEST(SyntheticPlantEdgeCases, IdentifiesWithoutAPositionDataset) {
  auto capture = testing::simulate_synthetic_sweep(SyntheticPlant{}, SyntheticSweep{});
  capture.run.datasets.erase("position");
  const SweepIdentification id = identify_sweep(capture.run, capture.datasheet);
  EXPECT_FALSE(id.segmentation.angle_from_position);
  // The integrated velocity cannot resolve bristle deflections: said, not guessed.
  EXPECT_FALSE(id.presliding.identified);
  EXPECT_NE(id.presliding.reason.find("no position dataset"), std::string::npos);
  const SyntheticPlant plant;
  ASSERT_TRUE(id.inertia.identified);
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, plant.equivalent_inertia_kgm2()),
            kInertiaTolerance);
  ASSERT_TRUE(id.friction.positive.identified);
  EXPECT_LT(relative_error(id.friction.positive.coulomb_Nm.value, plant.positive.coulomb_Nm),
            kCoulombTolerance);
}

}  // namespace
}  // namespace drivecal::identify
