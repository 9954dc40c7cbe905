// sim::drive_truth: the true drive parameters in the profile's terms (virtual-tnc --print-truth).
// Its inertia is checked against identification in tests/identify (sim_sweep_test: J_e within
// 2 % from a simulated sweep); here the mapping from the definition and the JSON.

#include "drivecal/sim/drive_truth.hpp"

#include <gtest/gtest.h>

namespace drivecal::sim {
namespace {

TEST(DriveTruth, GivesEveryFeedAxisWithTheTableMassSeenThroughTheScrewsEfficiency) {
  MachineDefinition m = default_machine();
  const auto truth = drive_truth(m);
  ASSERT_EQ(truth.size(), m.axes.size());
  const AxisDefinition x = m.axes[0];  // a copy: m changes below
  EXPECT_EQ(truth[0].axis, x.name);
  EXPECT_DOUBLE_EQ(truth[0].friction_positive.coulomb_Nm, x.friction.positive.coulomb_Nm);
  EXPECT_DOUBLE_EQ(truth[0].friction_negative.static_Nm, x.friction.negative.static_Nm);
  // A heavier table adds m·(l/2π)²/η to J_e.
  const double before = truth[0].equivalent_inertia_kgm2;
  m.axes[0].table.mass_kg += 100.0;
  const double p = x.screw.lead_mm * 1e-3 / (2.0 * 3.141592653589793);
  EXPECT_NEAR(drive_truth(m)[0].equivalent_inertia_kgm2 - before,
              100.0 * p * p / x.screw.efficiency, 1e-12);
  EXPECT_GT(before, x.equivalent_inertia_kgm2());  // η < 1: more than the lossless figure
}

TEST(DriveTruth, WritesTheProfilesFieldNamesPerAxis) {
  const auto j = to_json(drive_truth(default_machine()));
  EXPECT_EQ(j.at("format"), "virtual-tnc-truth");
  for (const char* axis : {"X", "Y", "Z"}) {
    const auto& a = j.at("axes").at(axis);
    EXPECT_GT(a.at("inertia_kgm2").get<double>(), 0.0) << axis;
    for (const char* field : {"coulomb_Nm", "static_Nm", "stribeck_velocity_rad_s",
                              "viscous_Nms_per_rad", "sigma0_Nm_per_rad", "sigma1_Nms_per_rad"}) {
      EXPECT_TRUE(a.at("friction").contains(field)) << axis << " " << field;
      EXPECT_TRUE(a.at("friction_negative").contains(field)) << axis << " " << field;
    }
  }
}

TEST(DriveTruth, ComparesAProfileRowByRowAndNamesTheAxesItLacks) {
  const auto truth = drive_truth(default_machine());
  profile::Profile p;
  profile::AxisProfile x;
  x.inertia_kgm2 = 1.01 * truth[0].equivalent_inertia_kgm2;
  x.friction = truth[0].friction_positive;
  x.friction.coulomb_Nm *= 0.98;
  p.axes["X"] = x;
  const std::string table = compare_with_profile(truth, p);
  EXPECT_NE(table.find("J_e kg·m²"), std::string::npos) << table;
  EXPECT_NE(table.find("+1.0 %"), std::string::npos) << table;
  EXPECT_NE(table.find("-2.0 %"), std::string::npos) << table;
  EXPECT_NE(table.find("axis Y: not in the profile"), std::string::npos) << table;
  EXPECT_NE(table.find("axis Z: not in the profile"), std::string::npos) << table;
}

}  // namespace
}  // namespace drivecal::sim
