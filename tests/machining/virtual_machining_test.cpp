// The virtual machining model on the shipped programs against hand-built and closed-form
// references: the seed paper's Fig. 3 slot against cutting::MillingForceModel::revolution on a
// hand-built full-slot engagement, slot entry and exit geometry, air moves, removed volume and
// MRR against the swept volume, and the process file's indexing by block and path length.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "drivecal/cutting/milling_force.hpp"
#include "drivecal/process/process_locator.hpp"
#include "drivecal/process/process_reader.hpp"
#include "drivecal/process/process_writer.hpp"
#include "machining_fixture.hpp"

namespace drivecal::machining {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDefaultRes_m = kDefaultResolution_m;
constexpr double kCoarseRes_m = 0.5e-3;

// Fig. 3 slot geometry (datasets/parts/fig3_slot_1000rpm.nc): D20 along +X at Y30, Z-4,
// stock X0..X120.
constexpr double kR_m = 10e-3;
constexpr double kDepth_m = 4e-3;
constexpr double kStockEndX_m = 120e-3;
constexpr double kFeed_m_per_s = 800e-3 / 60.0;
constexpr double kFeedPerTooth_m = 0.2e-3;
constexpr double kRpm = 1000.0;

std::size_t block_index_of(const process::ProcessData& d, long number) {
  for (const auto& b : d.blocks) {
    if (b.block_number == number) return b.block_index;
  }
  ADD_FAILURE() << "no block N" << number;
  return 0;
}

// The reference: a full slot of depth 4 mm in the slices the engagement query uses (16 equal
// slices from the tip), material in front of the tool (θ from −90° to +90°, feed +X).
cutting::RevolutionForces full_slot_reference(const cutting::Tool& tool,
                                              const cutting::Material& material) {
  cutting::Engagement e;
  const int n = MachiningOptions{}.axial_slices;
  e.slice_count = static_cast<std::size_t>(n);
  for (int s = 0; s < n; ++s) {
    auto& slice = e.slices[static_cast<std::size_t>(s)];
    slice.dz_m = kDepth_m / n;
    slice.z_m = (s + 0.5) * slice.dz_m;
    slice.intervals[0] = {1.5 * kPi, 2.5 * kPi};
    slice.interval_count = 1;
  }
  e.axial_depth_m = kDepth_m;
  e.radial_depth_m = 2.0 * kR_m;
  e.entry_angle_rad = 0.0;
  e.exit_angle_rad = kPi;
  const cutting::MillingForceModel model(tool, material.coefficients);
  return model.revolution(e, Eigen::Vector2d(kFeedPerTooth_m, 0.0), kRpm * 2.0 * kPi / 60.0,
                          MachiningOptions{}.samples_per_tooth, 0.0);
}

TEST(VirtualMachining, Fig3SlotMeanForcesMatchTheForceModelOnAFullSlot) {
  const auto& r = testing::simulated("fig3_slot_1000rpm.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  const auto& tool = testing::shipped_tools().find(1, "test");
  const auto ref = full_slot_reference(tool, testing::shipped_materials().find("Al7075-T6", "t"));
  const std::size_t slot = block_index_of(r.data, 60);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double torque = 0.0, power = 0.0, resultant = 0.0, ft = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double x = st.position_m[i].x();
    if (st.block_index[i] != slot || x < 20e-3 || x > 90e-3) continue;
    sum += st.mean_force_N[i];
    torque += st.mean_torque_Nm[i];
    power += st.mean_power_W[i];
    resultant += st.mean_resultant_N[i];
    ft += st.feed_per_tooth_m[i];
    ++n;
  }
  ASSERT_GT(n, 500);
  const Eigen::Vector3d f = sum / n;
  const Eigen::Vector3d f_ref = -ref.mean_force_N;  // on the workpiece
  EXPECT_NEAR(ft / n, kFeedPerTooth_m, 1e-3 * kFeedPerTooth_m);
  EXPECT_LT((f - f_ref).norm(), 0.02 * f_ref.norm())
      << "sim " << f.transpose() << " ref " << f_ref.transpose();
  EXPECT_NEAR(torque / n, ref.mean_torque_Nm, 0.02 * ref.mean_torque_Nm);
  EXPECT_NEAR(power / n, ref.mean_power_W, 0.02 * ref.mean_power_W);
  EXPECT_NEAR(resultant / n, ref.mean_resultant_N, 0.02 * ref.mean_resultant_N);
  EXPECT_GT(ref.mean_torque_Nm, 1.0);  // a real cut: D20, 4 mm, 0.2 mm/tooth in Al7075
  std::printf(
      "[ info     ] Fig. 3 slot: |F| %.1f N (ref %.1f N, deviation %.2f %%), torque %.3f N·m "
      "(ref %.3f, %+.2f %%)\n",
      f.norm(), f_ref.norm(), 100.0 * (f - f_ref).norm() / f_ref.norm(), torque / n,
      ref.mean_torque_Nm, 100.0 * (torque / n / ref.mean_torque_Nm - 1.0));
}

TEST(VirtualMachining, Fig3SlotEngagementIsAFullSlotOfFourMillimetres) {
  const auto& r = testing::simulated("fig3_slot_1000rpm.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  const std::size_t slot = block_index_of(r.data, 60);
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double x = st.position_m[i].x();
    if (st.block_index[i] != slot || x < 5e-3 || x > 105e-3) continue;
    ASSERT_TRUE(st.engaged[i]) << "x " << x;
    EXPECT_NEAR(st.axial_depth_m[i], kDepth_m, kDefaultRes_m) << "x " << x;
    EXPECT_NEAR(st.radial_depth_m[i], 2.0 * kR_m, 2.0 * kDefaultRes_m) << "x " << x;
    EXPECT_NEAR(st.entry_angle_rad[i], 0.0, 0.05) << "x " << x;
    EXPECT_NEAR(st.exit_angle_rad[i], kPi, 0.05) << "x " << x;
    EXPECT_NEAR(st.max_chip_thickness_m[i], kFeedPerTooth_m, 1e-3 * kFeedPerTooth_m);
  }
}

TEST(VirtualMachining, SlotEntryEngagementGrowsFromZeroOverOneToolRadius) {
  const auto& r = testing::simulated("fig3_slot_1000rpm.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  const std::size_t slot = block_index_of(r.data, 60);
  const double res = kDefaultRes_m;
  // Chord of the edge circle at the stock face x = 0 for the tool centre at c (−R ≤ c ≤ 0).
  const auto chord = [](double c) {
    const double cc = std::clamp(c, -kR_m, 0.0);
    return 2.0 * std::sqrt(std::max(0.0, kR_m * kR_m - cc * cc));
  };
  double previous_torque = 0.0;
  int checked = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double c = st.position_m[i].x();
    if (st.block_index[i] != slot || c > 5e-3) continue;
    if (c < -kR_m - res) {
      EXPECT_FALSE(st.engaged[i]) << "c " << c;
      EXPECT_EQ(st.mean_torque_Nm[i], 0.0) << "c " << c;
      continue;
    }
    if (c > -kR_m + res && c < -res) {
      ++checked;
      EXPECT_TRUE(st.engaged[i]) << "c " << c;
      EXPECT_GE(st.radial_depth_m[i], chord(c - res) - res) << "c " << c;
      EXPECT_LE(st.radial_depth_m[i], chord(c + res) + res) << "c " << c;
    }
    if (c > res) {
      EXPECT_NEAR(st.radial_depth_m[i], 2.0 * kR_m, 2.0 * res) << "c " << c;
    }
    // The load only grows while the tool enters.
    EXPECT_GE(st.mean_torque_Nm[i], previous_torque - 0.01 * std::max(previous_torque, 0.1))
        << "c " << c;
    previous_torque = st.mean_torque_Nm[i];
  }
  // One radius at 800 mm/min is 0.75 s: 150 states.
  EXPECT_GT(checked, 100);
}

TEST(VirtualMachining, SlotExitLoadFallsToZeroOverOneToolRadius) {
  const auto& r = testing::simulated("fig3_slot_1000rpm.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  const std::size_t slot = block_index_of(r.data, 60);
  const double res = kDefaultRes_m;
  double full_torque = 0.0;
  double previous_torque = 1e9;
  int falling = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double c = st.position_m[i].x();
    if (st.block_index[i] != slot || c < 100e-3) continue;
    if (c < kStockEndX_m - kR_m - res) {
      full_torque = std::max(full_torque, st.mean_torque_Nm[i]);
      continue;
    }
    if (c > kStockEndX_m + res) {
      EXPECT_FALSE(st.engaged[i]) << "c " << c;
      EXPECT_EQ(st.mean_torque_Nm[i], 0.0) << "c " << c;
      EXPECT_EQ(st.mean_force_N[i].norm(), 0.0) << "c " << c;
      continue;
    }
    if (c < kStockEndX_m - res) ++falling;
    EXPECT_LE(st.mean_torque_Nm[i], previous_torque + 0.01 * full_torque) << "c " << c;
    previous_torque = st.mean_torque_Nm[i];
  }
  EXPECT_GT(full_torque, 1.0);
  EXPECT_GT(falling, 100);
}

TEST(VirtualMachining, RemovedVolumeAndRemovalRateMatchTheSweptSlot) {
  const auto& r = testing::simulated("fig3_slot_1000rpm.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  // The slot runs through the stock: width 2R, depth 4 mm, length 120 mm.
  const double swept_m3 = 2.0 * kR_m * kDepth_m * kStockEndX_m;
  EXPECT_NEAR(r.summary.removed_volume_m3, swept_m3, 0.01 * swept_m3);
  double integral_m3 = 0.0;
  for (std::size_t i = 0; i < st.size(); ++i) integral_m3 += st.mrr_m3_per_s[i];
  integral_m3 *= r.data.header.state_period_s;
  EXPECT_NEAR(integral_m3, r.summary.removed_volume_m3, 0.01 * swept_m3);
  // Steady slot: MRR = a_e · a_p · v, averaged over a stretch (cells are removed in steps).
  const std::size_t slot = block_index_of(r.data, 60);
  double mrr = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double x = st.position_m[i].x();
    if (st.block_index[i] == slot && x > 20e-3 && x < 90e-3) {
      mrr += st.mrr_m3_per_s[i];
      ++n;
    }
  }
  const double expected = 2.0 * kR_m * kDepth_m * kFeed_m_per_s;
  EXPECT_NEAR(mrr / n, expected, 0.02 * expected);
}

TEST(VirtualMachining, AirMovesHaveZeroForce) {
  for (const char* file : {"immersion_steps.nc", "corners_depth_steps.nc"}) {
    SCOPED_TRACE(file);
    const auto& r = testing::simulated(file, kCoarseRes_m);
    const auto& st = r.data.states;
    int air = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      const auto& b = r.data.blocks[st.block_index[i]];
      const bool rapid = b.motion == process::MotionKind::kRapid;
      // corners_depth_steps.nc N230/N240: G1 moves in air above the stock.
      const bool air_feed = std::string(file) == "corners_depth_steps.nc" &&
                            (b.block_number == 230 || b.block_number == 240);
      // Above the stock top (the air part of the retracts and approaches).
      const bool above = st.position_m[i].z() >= r.data.header.stock.max_m.z();
      if (!rapid && !air_feed && !above) continue;
      ++air;
      EXPECT_EQ(st.mean_force_N[i].norm(), 0.0) << "state " << i << " N" << b.block_number;
      EXPECT_EQ(st.mean_torque_Nm[i], 0.0) << "state " << i;
      EXPECT_EQ(st.mrr_m3_per_s[i], 0.0) << "state " << i;
    }
    EXPECT_GT(air, 100);
  }
}

TEST(VirtualMachining, HalfImmersionDownAndUpMillingGiveTheModelsForces) {
  // immersion_steps.nc N100: a_e = 6 mm (half of D12) with the material on the −Y side (down
  // milling), N140 on the +Y side (up milling): against revolution() on hand-built half-circle
  // engagements (feed +X, material from θ = −90° to 0°, resp. 0° to 90°).
  const auto& r = testing::simulated("immersion_steps.nc", kDefaultRes_m);
  const auto& st = r.data.states;
  const auto& tool = testing::shipped_tools().find(4, "test");
  const auto& material = testing::shipped_materials().find("Al7075-T6", "test");
  const cutting::MillingForceModel model(tool, material.coefficients);
  for (const auto& [number, begin, end] :
       {std::tuple{100L, 1.5 * kPi, 2.0 * kPi}, std::tuple{140L, 0.0, 0.5 * kPi}}) {
    SCOPED_TRACE(number);
    cutting::Engagement e;
    const int n = MachiningOptions{}.axial_slices;
    e.slice_count = static_cast<std::size_t>(n);
    for (int s = 0; s < n; ++s) {
      auto& slice = e.slices[static_cast<std::size_t>(s)];
      slice.dz_m = 5e-3 / n;
      slice.z_m = (s + 0.5) * slice.dz_m;
      slice.intervals[0] = {begin, end};
      slice.interval_count = 1;
    }
    e.axial_depth_m = 5e-3;
    e.radial_depth_m = 6e-3;
    const auto ref = model.revolution(e, Eigen::Vector2d(0.1e-3, 0.0), 3000.0 * 2.0 * kPi / 60.0,
                                      MachiningOptions{}.samples_per_tooth, 0.0);
    const std::size_t bi = block_index_of(r.data, number);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double torque = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double x = st.position_m[i].x();
      if (st.block_index[i] != bi || x < 20e-3 || x > 80e-3) continue;
      sum += st.mean_force_N[i];
      torque += st.mean_torque_Nm[i];
      ++count;
    }
    ASSERT_GT(count, 500);
    const Eigen::Vector3d f_ref = -ref.mean_force_N;
    EXPECT_LT((sum / count - f_ref).norm(), 0.03 * f_ref.norm())
        << (sum / count).transpose() << " ref " << f_ref.transpose();
    EXPECT_NEAR(torque / count, ref.mean_torque_Nm, 0.03 * ref.mean_torque_Nm);
    std::printf("[ info     ] N%ld: |F| deviation %.2f %%, torque %+.2f %%\n", number,
                100.0 * (sum / count - f_ref).norm() / f_ref.norm(),
                100.0 * (torque / count / ref.mean_torque_Nm - 1.0));
  }
}

TEST(VirtualMachining, ProcessFileReadsBackIndexedByBlockAndPathLength) {
  const auto& r = testing::simulated("immersion_steps.nc", kCoarseRes_m);
  testing::TempDir dir;
  const auto path = dir.path() / "immersion.h5";
  process::write_process(path, r.data);
  const process::ProcessData d = process::read_process(path);
  const auto& st = d.states;
  ASSERT_EQ(st.size(), r.data.states.size());
  ASSERT_EQ(d.blocks.size(), r.data.blocks.size());
  EXPECT_EQ(d.header.program_text, r.data.header.program_text);
  EXPECT_EQ(d.header.tool.id, 4);
  EXPECT_EQ(d.header.tool.flutes, 2);
  EXPECT_EQ(d.header.material.name, "Al7075-T6");
  for (std::size_t i = 0; i < st.size(); ++i) {
    EXPECT_EQ(st.mean_force_N[i], r.data.states.mean_force_N[i]);
    EXPECT_NEAR(st.t_nominal_s[i], static_cast<double>(i) * d.header.state_period_s, 1e-9);
  }
  const nc::Program program = testing::part("immersion_steps.nc").program;
  double total_duration = 0.0;
  for (const auto& b : d.blocks) {
    SCOPED_TRACE(b.block_number);
    const auto& pb = program.blocks[b.block_index];
    EXPECT_EQ(b.block_number, pb.block_number);
    EXPECT_EQ(b.source_line, pb.line);
    total_duration += b.duration_nominal_s;
    for (std::size_t i = b.first_state; i < b.first_state + b.state_count; ++i) {
      EXPECT_EQ(st.block_index[i], b.block_index);
      EXPECT_EQ(st.block_number[i], b.block_number);
      EXPECT_GE(st.s_in_block_m[i], 0.0);
      EXPECT_LE(st.s_in_block_m[i], b.length_m);
      EXPECT_NEAR(st.s_total_m[i], b.s_total_start_m + st.s_in_block_m[i], 1e-12);
      if (i > b.first_state) {
        EXPECT_GE(st.s_in_block_m[i], st.s_in_block_m[i - 1]);
      }
    }
    // A cutting move at 600 mm/min spans its whole length in states: from within one period of
    // its start to within one period of its end.
    if (b.motion == process::MotionKind::kLinear && b.length_m > 0.1) {
      ASSERT_GT(b.state_count, 100u);
      const double step_m = 0.6 / 60.0 * d.header.state_period_s;
      EXPECT_LE(st.s_in_block_m[b.first_state], step_m + 1e-9);
      EXPECT_GE(st.s_in_block_m[b.first_state + b.state_count - 1], b.length_m - step_m - 1e-9);
      EXPECT_NEAR(b.length_m, (pb.end_mm - pb.start_mm).norm() * 1e-3, 1e-9);
      EXPECT_NEAR(b.t_start_nominal_s, st.t_nominal_s[b.first_state], d.header.state_period_s);
    }
  }
  EXPECT_NEAR(total_duration, st.t_nominal_s.back(), 1e-9);
  // The runtime's locator finds the state of a live (block, path length) in that block.
  process::ProcessLocator locator(d);
  const std::size_t slot = block_index_of(d, 60);
  const auto loc = locator.locate(60, 50e-3);
  ASSERT_TRUE(loc.found());
  EXPECT_EQ(loc.block_index, slot);
  EXPECT_NEAR(st.s_in_block_m[loc.state_index], 50e-3, 0.6 / 60.0 * d.header.state_period_s);
}

TEST(VirtualMachining, CornersProgramShowsInterruptedCutAndDepthSteps) {
  const auto& r = testing::simulated("corners_depth_steps.nc", kCoarseRes_m);
  const auto& st = r.data.states;
  // Slot C (N220 along Y at X80, Z-3) crosses slot B (Y32..48, 6 mm deep): no load with the
  // tool centre in the middle of the crossing, load before and after.
  const std::size_t c = block_index_of(r.data, 220);
  bool before = false, after = false;
  int gap = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (st.block_index[i] != c) continue;
    const double y = st.position_m[i].y();
    if (y > 20e-3 && y < 22e-3) before = before || st.mean_torque_Nm[i] > 0.5;
    if (y > 37e-3 && y < 39.5e-3) {
      ++gap;
      EXPECT_EQ(st.mean_torque_Nm[i], 0.0) << "y " << y;
    }
    if (y > 60e-3 && y < 62e-3) after = after || st.mean_torque_Nm[i] > 0.5;
  }
  EXPECT_TRUE(before);
  EXPECT_GT(gap, 10);
  EXPECT_TRUE(after);
  // Slot B: axial depth 2, 4, 6 mm on the three levels.
  for (const auto& [number, depth] :
       {std::pair{140L, 2e-3}, std::pair{160L, 4e-3}, std::pair{180L, 6e-3}}) {
    const std::size_t bi = block_index_of(r.data, number);
    int n = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double x = st.position_m[i].x();
      if (st.block_index[i] != bi || !st.engaged[i] || x < 15e-3 || x > 90e-3) continue;
      if (number == 140 && x > 28e-3) continue;
      if (number == 160 && (x < 45e-3 || x > 58e-3)) continue;
      EXPECT_NEAR(st.axial_depth_m[i], depth, kCoarseRes_m) << "N" << number << " x " << x;
      ++n;
    }
    EXPECT_GT(n, 10) << "N" << number;
  }
}

}  // namespace
}  // namespace drivecal::machining
