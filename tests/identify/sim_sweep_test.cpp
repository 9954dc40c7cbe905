// Identification of a virtual-tnc-like capture: drivecal::sim::Machine (the default machine's X
// axis) runs lib/acquire's sweep program and the scope signals are sampled at 1 kHz and 10 kHz.
// Ground truth from the machine definition:
//   - J_e: the motor-side inertias of the rigid chain, J_1 + J_2 + m_t·p²/η (the sim applies the
//     nut force to the screw through 1/η, so the table reflects with 1/η; the definition's
//     equivalent_inertia_kgm2() leaves η out and is 2 % lower);
//   - the static map: the definition's friction (symmetric on X);
//   - σ0: the bristles sit on the screw behind the coupling, so the motor encoder sees them in
//     series with the torsional stiffness: σ0·k_c/(σ0 + k_c) is what a motor-side model can
//     identify (the runtime's model runs on the motor side too); the target is on σ0 itself.
#include <gtest/gtest.h>

#include <cmath>

#include "drivecal/identify/sweep_identification.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "sim_sweep_capture.hpp"

namespace drivecal::identify {
namespace {

constexpr double kInertiaTolerance = 0.02;
constexpr double kCoulombTolerance = 0.03;
constexpr double kStaticTolerance = 0.05;
constexpr double kViscousTolerance = 0.05;
constexpr double kStribeckTolerance = 0.15;
constexpr double kSigma0Tolerance = 0.30;
constexpr double kSigma1Tolerance = 0.50;

double relative_error(double value, double truth) { return std::abs(value / truth - 1.0); }

void expect_within_targets(const SweepIdentification& id, const sim::AxisDefinition& axis) {
  const double inertia = testing::true_equivalent_inertia_kgm2(axis);
  ASSERT_TRUE(id.inertia.identified) << id.inertia.reason;
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, inertia), kInertiaTolerance)
      << id.report();
  for (const DirectionFrictionFit* f : {&id.friction.positive, &id.friction.negative}) {
    const physics::LuGreParameters& t =
        f->direction > 0 ? axis.friction.positive : axis.friction.negative;
    ASSERT_TRUE(f->identified) << f->reason;
    EXPECT_LT(relative_error(f->coulomb_Nm.value, t.coulomb_Nm), kCoulombTolerance);
    EXPECT_LT(relative_error(f->static_Nm.value, t.static_Nm), kStaticTolerance);
    EXPECT_LT(relative_error(f->viscous_Nms_per_rad.value, t.viscous_Nms_per_rad),
              kViscousTolerance);
    EXPECT_LT(relative_error(f->stribeck_velocity_rad_s.value, t.stribeck_velocity_rad_s),
              kStribeckTolerance);
  }
  const physics::LuGreParameters& t = axis.friction.positive;
  ASSERT_TRUE(id.presliding.identified) << id.presliding.reason;
  EXPECT_LT(relative_error(id.presliding.sigma0_Nm_per_rad.value, t.sigma0_Nm_per_rad),
            kSigma0Tolerance)
      << id.presliding.report();
  const double series = t.sigma0_Nm_per_rad * axis.coupling.torsional_stiffness_Nm_per_rad /
                        (t.sigma0_Nm_per_rad + axis.coupling.torsional_stiffness_Nm_per_rad);
  EXPECT_LT(relative_error(id.presliding.sigma0_Nm_per_rad.value, series), 0.15);
  const Estimate& s1 = id.presliding.sigma1_Nms_per_rad;
  EXPECT_TRUE(relative_error(s1.value, t.sigma1_Nms_per_rad) < kSigma1Tolerance ||
              std::abs(s1.value - t.sigma1_Nms_per_rad) <= 2.0 * s1.std)
      << id.presliding.report();
}

TEST(SimSweepIdentification, MeetsTheTargetsOnTheDefaultXAxisSampledAt1kHz) {
  const sim::MachineDefinition machine = sim::default_machine();
  testing::SimSweepOptions o;
  o.sample_rate_hz = 1000.0;
  const testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  const SweepIdentification id = identify_sweep(sweep.run, sweep.datasheet);
  EXPECT_EQ(id.segmentation.presliding.size(), 1u) << id.segmentation.report();
  EXPECT_GE(id.segmentation.plateaus.size(), 2u * 12u);
  expect_within_targets(id, machine.axes[0]);
}

TEST(SimSweepIdentification, SeparatesTheNetWeightOfTheVerticalZAxisFromItsFriction) {
  // Z carries 880 N net weight and asymmetric friction (0.9 / 0.8 N·m). The sweep determines
  // T_L + T_C+ and T_L − T_C− (docs/friction-identification.md, "Constant load torque"); those,
  // J_e and σ0 are held to the targets, T_L itself to the convention's a/2 = 0.05 N·m.
  const sim::MachineDefinition machine = sim::default_machine();
  const sim::AxisDefinition& z = machine.axes[2];
  ASSERT_GT(z.table.constant_force_N, 0.0);
  testing::SimSweepOptions o;
  o.axis = 2;
  o.sample_rate_hz = 1000.0;
  testing::use_scope_resolution(o);
  const testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  const SweepIdentification id = identify_sweep(sweep.run, sweep.datasheet);
  const LoadTorqueEstimate& load = id.friction.load;
  ASSERT_EQ(load.source, LoadTorqueEstimate::Source::estimated) << load.decision;
  const double true_load_Nm =
      physics::torque_from_force_Nm(z.table.constant_force_N, z.screw.lead_mm, z.screw.efficiency);
  const double asymmetry_Nm = z.friction.positive.coulomb_Nm - z.friction.negative.coulomb_Nm;
  EXPECT_NEAR(load.load_torque_Nm.value, true_load_Nm + 0.5 * asymmetry_Nm,
              kCoulombTolerance * z.friction.negative.coulomb_Nm)
      << load.decision;
  ASSERT_TRUE(id.friction.positive.identified && id.friction.negative.identified);
  const double up = load.load_torque_Nm.value + id.friction.positive.coulomb_Nm.value;
  const double down = load.load_torque_Nm.value - id.friction.negative.coulomb_Nm.value;
  EXPECT_LT(relative_error(up, true_load_Nm + z.friction.positive.coulomb_Nm), kCoulombTolerance);
  EXPECT_LT(relative_error(down, true_load_Nm - z.friction.negative.coulomb_Nm), kCoulombTolerance);
  ASSERT_TRUE(id.inertia.identified) << id.inertia.reason;
  EXPECT_LT(relative_error(id.inertia.inertia_kgm2.value, testing::true_equivalent_inertia_kgm2(z)),
            kInertiaTolerance)
      << id.report();
  ASSERT_TRUE(id.presliding.identified) << id.presliding.reason;
  EXPECT_LT(
      relative_error(id.presliding.sigma0_Nm_per_rad.value, z.friction.positive.sigma0_Nm_per_rad),
      kSigma0Tolerance)
      << id.presliding.report();
}

TEST(SimSweepIdentification, MeetsTheTargetsOnAShortenedSweepSampledAt10kHz) {
  const sim::MachineDefinition machine = sim::default_machine();
  testing::SimSweepOptions o;
  o.sample_rate_hz = 10000.0;
  o.program.speed_count = 9;
  o.program.plateau_s = 0.4;
  o.program.presliding_amplitudes_mm = {0.002, 0.005, 0.020};
  o.program.presliding_cycles = 2;
  o.program.ramp_cycles = 2;
  const testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  const SweepIdentification id = identify_sweep(sweep.run, sweep.datasheet);
  expect_within_targets(id, machine.axes[0]);
}

// virtual-tnc's scope records the position in integers of 0.1 µm (6.3e-5 rad at l = 10 mm),
// while the bristles deflect g/σ0 = 1.6e-4 rad: the pre-sliding creep (a count per ~20 ms) is a
// staircase. Before the level-crossing reconstruction, the fit of the smoothed staircase gave
// σ1 0.69 ± 0.32 at 1.67 kHz and 0.55 ± 0.17 at 10 kHz (truth 3), the failure seen on real
// virtual-tnc captures (σ1 0.89 ± 0.30 and 0.43 ± 0.26).
SweepIdentification identify_scope_record(double sample_rate_hz) {
  const sim::MachineDefinition machine = sim::default_machine();
  testing::SimSweepOptions o;
  o.sample_rate_hz = sample_rate_hz;
  o.program.speed_count = 8;
  testing::use_scope_resolution(o);
  const testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  return identify_sweep(sweep.run, sweep.datasheet);
}

TEST(SimSweepIdentification, MeetsTheTargetsOnAScopeRecordAt1667HzWithThePositionInTenthMicrons) {
  const sim::MachineDefinition machine = sim::default_machine();
  const SweepIdentification id = identify_scope_record(machine.step_rate_hz / 12.0);  // 600 µs
  EXPECT_TRUE(id.presliding.angle_from_level_crossings) << id.presliding.report();
  expect_within_targets(id, machine.axes[0]);
}

TEST(SimSweepIdentification, MeetsTheTargetsOnAScopeRecordAt10kHzWithThePositionInTenthMicrons) {
  const SweepIdentification id = identify_scope_record(10000.0);
  EXPECT_TRUE(id.presliding.angle_from_level_crossings) << id.presliding.report();
  expect_within_targets(id, sim::default_machine().axes[0]);
}

TEST(SimSweepIdentification, DitherModelFindsTheSeriesStiffnessOfBristlesAndCoupling) {
  // The sim's loop noise dithers the screw below the encoder resolution; with the dither fitted
  // the bristle stiffness comes out as its series connection with the coupling.
  const sim::MachineDefinition machine = sim::default_machine();
  testing::SimSweepOptions o;
  o.sample_rate_hz = 1000.0;
  o.program.speed_count = 8;
  o.program.ramp_cycles = 1;
  const testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  IdentifyOptions options;
  options.presliding.fit_dither = true;
  const SweepIdentification id = identify_sweep(sweep.run, sweep.datasheet, options);
  ASSERT_TRUE(id.presliding.identified) << id.presliding.reason;
  const sim::AxisDefinition& x = machine.axes[0];
  const double s0 = x.friction.positive.sigma0_Nm_per_rad;
  const double k = x.coupling.torsional_stiffness_Nm_per_rad;
  EXPECT_LT(relative_error(id.presliding.sigma0_Nm_per_rad.value, s0 * k / (s0 + k)), 0.05)
      << id.presliding.report();
  EXPECT_GT(id.presliding.dither_velocity_rad_per_s, 0.0);
}

TEST(SimSweepIdentification, IgnoresBlockNumbersAndTheirAbsence) {
  const sim::MachineDefinition machine = sim::default_machine();
  testing::SimSweepOptions o;
  o.sample_rate_hz = 1000.0;
  o.program.speed_count = 8;
  o.program.presliding_amplitudes_mm = {0.005, 0.02};
  testing::SimSweep sweep = testing::simulate_sweep(machine, o);
  const SweepIdentification with = identify_sweep(sweep.run, sweep.datasheet);
  sweep.run.datasets.erase("block_number");
  sweep.run.datasets.erase("nominal_current");
  const SweepIdentification without = identify_sweep(sweep.run, sweep.datasheet);
  EXPECT_EQ(with.segmentation.plateaus.size(), without.segmentation.plateaus.size());
  EXPECT_DOUBLE_EQ(with.inertia.inertia_kgm2.value, without.inertia.inertia_kgm2.value);
  EXPECT_DOUBLE_EQ(with.friction.positive.coulomb_Nm.value,
                   without.friction.positive.coulomb_Nm.value);
}

}  // namespace
}  // namespace drivecal::identify
