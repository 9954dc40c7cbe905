// FeedController against the plant of afc_plant.hpp: engagement steps in axial and radial
// depth, air moves between; targets of issue 5 §5 (overshoot ≤ 10 %, steady error ≤ 5 %) and the
// comparisons with feedback-only control and constant programmed feed.
#include "drivecal/afc/feed_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "afc_plant.hpp"
#include "allocation_counter.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::afc {
namespace {

using test::Driver;
using test::Plant;
using test::PlantOptions;
using test::RunResult;
using test::Segment;

constexpr double kReference_N = 400.0;
constexpr double kOvershootTarget = 0.10;    // issue 5 §5
constexpr double kSteadyErrorTarget = 0.05;  // issue 5 §5
// Steady error: from the middle of a segment to the lookahead before the next step (the
// controller lowers the override ahead of a step up by up to its horizon, docs/afc.md).
constexpr double kSettledFraction = 0.5;
constexpr double kBeforeNextStep_s = 0.35;  // nominal, > horizon_s(1.5) of the defaults

ToolLimits test_limits() {
  ToolLimits l;
  l.tool = 3;
  l.reference_kind = ReferenceKind::kAbsolute;
  l.reference = kReference_N;
  l.min_override = 0.5;
  l.max_override = 1.5;
  l.air_override = 1.5;
  l.entry_override = 1.0;
  l.entry_time_s = 0.2;
  return l;
}

// a_p·φ per segment and the override (P1) needs for the reference with the TRUE coefficients:
// o = (L_ref / x − c_e K_e) / (c_c K_c f_t); x in {1.5, 2.5, 1.5, 0 (air), 2.25, 0.9, 2.0}.
std::vector<Segment> steps_program() {
  return {
      {0.4, 0.0, 0.0, 0.0},   // 0 air
      {2.0, 3.0, 0.5, 0.3},   // 1 entry (immersion grows over a radius), a_p 3, a_e/D 0.5
      {2.0, 5.0, 0.5, 0.05},  // 2 axial step up 3 → 5 mm
      {2.0, 3.0, 0.5, 0.05},  // 3 axial step down
      {0.5, 0.0, 0.0, 0.0},   // 4 air move
      {2.0, 3.0, 0.75, 0.3},  // 5 re-entry at a_e/D 0.75
      {2.0, 3.0, 0.3, 0.05},  // 6 radial step down (underload: max override)
      {2.0, 4.0, 0.5, 0.05},  // 7 axial AND radial step up
      {0.4, 0.0, 0.0, 0.3},   // 8 exit into air
  };
}

double required_true_override(const PlantOptions& p, double x) {
  return (kReference_N / x - p.true_edge_factor * p.Ke_N_per_mm) /
         (p.true_cutting_factor * p.Kc_N_per_mm2 * p.feed_per_tooth_mm);
}

struct SegmentStats {
  double peak = 0.0;          // largest true load in the segment
  double settled_mean = 0.0;  // mean true load over its last half
  bool engaged = false;
};

std::vector<SegmentStats> segment_stats(const Plant& plant, const RunResult& r) {
  std::vector<SegmentStats> stats(plant.segments().size());
  std::vector<double> sum(stats.size(), 0.0);
  std::vector<int> count(stats.size(), 0);
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    const std::size_t i = plant.segment_at(r.nominal_s[k]);
    stats[i].peak = std::max(stats[i].peak, r.true_load[k]);
    const double start = plant.segment_start_s(i);
    const double dur = plant.segments()[i].duration_s;
    if (r.nominal_s[k] >= start + (1.0 - kSettledFraction) * dur &&
        r.nominal_s[k] <= start + dur - kBeforeNextStep_s) {
      sum[i] += r.true_load[k];
      ++count[i];
    }
  }
  for (std::size_t i = 0; i < stats.size(); ++i) {
    stats[i].settled_mean = count[i] > 0 ? sum[i] / count[i] : 0.0;
    stats[i].engaged = plant.segments()[i].axial_end_mm * plant.segments()[i].immersion_end > 0;
  }
  return stats;
}

class FeedControllerOnPlant : public ::testing::Test {
 protected:
  PlantOptions options_;
  Plant plant_{steps_program(), options_};
};

TEST_F(FeedControllerOnPlant, HoldsTheReferenceThroughAxialAndRadialStepsWithinTheTargets) {
  FeedController controller;
  controller.select_tool(test_limits(), kReference_N);
  const RunResult r = plant_.run(&controller, Driver::kController);
  const auto stats = segment_stats(plant_, r);
  for (std::size_t i = 0; i < stats.size(); ++i) {
    if (!stats[i].engaged) continue;
    const double x = plant_.segments()[i].axial_end_mm * plant_.segments()[i].immersion_end;
    const double o = required_true_override(options_, x);
    const double overshoot = stats[i].peak / kReference_N - 1.0;
    std::printf("segment %zu: a_p*phi %.2f mm, needs o %.2f, peak %+.1f %%, settled %+.1f %%\n", i,
                x, o, 100.0 * overshoot, 100.0 * (stats[i].settled_mean / kReference_N - 1.0));
    EXPECT_LE(overshoot, kOvershootTarget) << "segment " << i;
    if (o >= 0.5 && o <= 1.5) {
      EXPECT_NEAR(stats[i].settled_mean / kReference_N, 1.0, kSteadyErrorTarget) << "segment " << i;
    } else {
      // Underload: the controller runs at the maximum override.
      EXPECT_LT(stats[i].settled_mean, kReference_N) << "segment " << i;
    }
  }
  EXPECT_TRUE(r.reactions.empty());
  // The ratio estimate lands between the true edge and cutting factors.
  EXPECT_GT(controller.ratio(), options_.true_cutting_factor - 0.02);
  EXPECT_LT(controller.ratio(), options_.true_edge_factor + 0.02);
}

TEST_F(FeedControllerOnPlant, BeatsFeedbackOnlyAndConstantFeedOnOvershoot) {
  FeedController afc;
  afc.select_tool(test_limits(), kReference_N);
  const RunResult with_model = plant_.run(&afc, Driver::kController);

  FeedControllerOptions fb_options;
  fb_options.strategy = ControlStrategy::kFeedbackOnly;
  FeedController feedback(fb_options);
  feedback.select_tool(test_limits(), kReference_N);
  const RunResult feedback_only = plant_.run(&feedback, Driver::kController);

  const RunResult constant = plant_.run(nullptr, Driver::kConstantFeed);

  const auto s_model = segment_stats(plant_, with_model);
  const auto s_fb = segment_stats(plant_, feedback_only);
  const auto s_const = segment_stats(plant_, constant);
  double worst_model = -1.0, worst_fb = -1.0, worst_const = -1.0;
  for (std::size_t i = 0; i < s_model.size(); ++i) {
    if (!s_model[i].engaged) continue;
    worst_model = std::max(worst_model, s_model[i].peak / kReference_N - 1.0);
    worst_fb = std::max(worst_fb, s_fb[i].peak / kReference_N - 1.0);
    worst_const = std::max(worst_const, s_const[i].peak / kReference_N - 1.0);
  }
  // Here the programmed feed overloads most cuts, so holding the reference costs time.
  const double saved = 1.0 - with_model.machining_time_s / constant.machining_time_s;
  const double saved_fb = 1.0 - feedback_only.machining_time_s / constant.machining_time_s;
  std::printf(
      "worst overshoot: feedforward+feedback %+.1f %%, feedback only %+.1f %%, constant feed "
      "%+.1f %%\nmachining time: %.2f s (afc), %.2f s (feedback only), %.2f s (constant); "
      "saved %.1f %% / %.1f %%\n",
      100.0 * worst_model, 100.0 * worst_fb, 100.0 * worst_const, with_model.machining_time_s,
      feedback_only.machining_time_s, constant.machining_time_s, 100.0 * saved, 100.0 * saved_fb);
  RecordProperty("worst_overshoot_afc_percent", std::to_string(100.0 * worst_model));
  RecordProperty("worst_overshoot_feedback_only_percent", std::to_string(100.0 * worst_fb));
  EXPECT_LE(worst_model, kOvershootTarget);
  EXPECT_GT(worst_fb, 2.0 * kOvershootTarget);  // without the lookahead the steps overshoot
  EXPECT_GT(worst_const, kOvershootTarget);     // the programmed feed overloads the tool
}

// The usual programming: one feed for the whole program, chosen (with the nominal coefficients)
// so that the heaviest cut (a_p·φ = 2.5 mm) meets the reference at 100 %. The controller speeds
// up the lighter cuts and the air moves.
TEST(FeedControllerTimeSaving, SavesMachiningTimeOnAProgramFedForItsHeaviestCut) {
  PlantOptions options;
  options.feed_per_tooth_mm =
      (kReference_N / 2.5 - options.Ke_N_per_mm) / options.Kc_N_per_mm2;  // 0.04 mm
  const Plant plant(steps_program(), options);
  FeedController afc;
  afc.select_tool(test_limits(), kReference_N);
  const RunResult with_model = plant.run(&afc, Driver::kController);
  FeedControllerOptions fb_options;
  fb_options.strategy = ControlStrategy::kFeedbackOnly;
  FeedController feedback(fb_options);
  feedback.select_tool(test_limits(), kReference_N);
  const RunResult feedback_only = plant.run(&feedback, Driver::kController);
  const RunResult constant = plant.run(nullptr, Driver::kConstantFeed);
  const auto worst = [&](const RunResult& r) {
    double w = -1.0;
    for (const auto& s : segment_stats(plant, r)) {
      if (s.engaged) w = std::max(w, s.peak / kReference_N - 1.0);
    }
    return w;
  };
  const double saved = 1.0 - with_model.machining_time_s / constant.machining_time_s;
  const double saved_fb = 1.0 - feedback_only.machining_time_s / constant.machining_time_s;
  std::printf(
      "program fed for its heaviest cut (f_t %.3f mm): machining time %.2f s (afc), %.2f s "
      "(feedback only), %.2f s (constant feed); saved %.1f %% (afc), %.1f %% (feedback only); "
      "worst overshoot %+.1f %% (afc), %+.1f %% (feedback only), %+.1f %% (constant)\n",
      options.feed_per_tooth_mm, with_model.machining_time_s, feedback_only.machining_time_s,
      constant.machining_time_s, 100.0 * saved, 100.0 * saved_fb, 100.0 * worst(with_model),
      100.0 * worst(feedback_only), 100.0 * worst(constant));
  RecordProperty("machining_time_saved_percent", std::to_string(100.0 * saved));
  EXPECT_GT(saved, 0.05);
  EXPECT_LE(worst(with_model), kOvershootTarget);
}

TEST_F(FeedControllerOnPlant, RunsTheAirOverrideInAirAndCapsTheEntry) {
  FeedController controller;
  controller.select_tool(test_limits(), kReference_N);
  const RunResult r = plant_.run(&controller, Driver::kController);
  ASSERT_FALSE(r.mode.empty());
  EXPECT_EQ(r.mode.front(), ControlMode::kAir);
  EXPECT_NEAR(r.written.front(), 1.5, 1e-12);
  bool approach = false, entry = false;
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    const std::size_t step = k / 200;  // 0.1 s / 0.5 ms
    if (step >= r.mode.size()) break;
    if (r.mode[step] == ControlMode::kApproach || r.mode[step] == ControlMode::kEntry) {
      approach = approach || r.mode[step] == ControlMode::kApproach;
      entry = entry || r.mode[step] == ControlMode::kEntry;
      EXPECT_LE(r.written[k], 1.0 + 1e-12);  // entry_override
    }
  }
  EXPECT_TRUE(approach);
  EXPECT_TRUE(entry);
}

TEST_F(FeedControllerOnPlant, YieldsToTheOperatorAndNeverPushesAboveThePanel) {
  FeedController controller;
  controller.select_tool(test_limits(), kReference_N);
  // Segment 1 (t ≈ 0.5..2 s) needs o ≈ 1.23 effective; the operator turns the panel to 60 %.
  const auto panel = [](double t) { return t > 1.2 ? 0.6 : 1.0; };
  const RunResult r = plant_.run(&controller, Driver::kController, panel);
  bool yielded = false;
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    if (r.t_s[k] < 1.6) continue;
    EXPECT_LE(r.written[k], 1.0 + 1e-12) << "t " << r.t_s[k];
    EXPECT_LE(r.actual_override[k], 0.6 + 1e-6) << "t " << r.t_s[k];
    EXPECT_LE(r.true_load[k], kReference_N * (1.0 + kOvershootTarget)) << "t " << r.t_s[k];
    const std::size_t step = k / 200;
    if (step < r.mode.size()) yielded = yielded || r.mode[step] == ControlMode::kOperatorYield;
  }
  EXPECT_TRUE(yielded);
}

// A cut the tool cannot take at the minimum override: overload reaction after the delay; a cut
// far beyond it: the fixed floor stops at once.
TEST(FeedControllerReactions, RequestsTheOverloadReactionOnceAfterTheDelay) {
  PlantOptions options;
  // a_p·φ = 3.2 → needs o ≈ 0.30 (true) < min 0.5, above the 0.3 floor? (400/3.2 − 75)/165 = 0.30
  const Plant plant({{0.2, 0.0, 0.0, 0.0}, {4.0, 4.0, 0.75, 0.3}, {0.2, 0.0, 0.0, 0.1}}, options);
  ToolLimits limits = test_limits();
  limits.stop_floor_override = 0.2;
  FeedController controller;
  controller.select_tool(limits, kReference_N);
  const RunResult r = plant.run(&controller, Driver::kController);
  ASSERT_EQ(r.reactions.size(), 1u);
  EXPECT_EQ(r.reactions.front(), Reaction::kFeedHold);
  EXPECT_NE(std::find(r.mode.begin(), r.mode.end(), ControlMode::kOverload), r.mode.end());
  // It holds the minimum override meanwhile.
  EXPECT_NEAR(*std::min_element(r.written.begin(), r.written.end()), 0.5, 1e-12);
}

TEST(FeedControllerReactions, StopsAtOnceBelowTheFixedFloor) {
  PlantOptions options;
  // a_p·φ = 5 → (80 − 75)/165 ≈ 0.03 < floor 0.3.
  const Plant plant({{0.2, 0.0, 0.0, 0.0}, {2.0, 5.0, 1.0, 0.3}}, options);
  FeedController controller;
  controller.select_tool(test_limits(), kReference_N);
  const RunResult r = plant.run(&controller, Driver::kController);
  ASSERT_FALSE(r.reactions.empty());
  EXPECT_EQ(r.reactions.front(), Reaction::kNcStop);
}

TEST(FeedController, IsInactiveAndNeutralWithoutATool) {
  FeedController controller;
  ControlInput in;
  VirtualLoad v;
  in.upcoming = std::span<const VirtualLoad>(&v, 1);
  const ControlOutput out = controller.step(in);
  EXPECT_EQ(out.mode, ControlMode::kInactive);
  EXPECT_EQ(out.override, 1.0);
}

TEST(FeedController, RejectsASlowerPeriodThanTenHertzNamingTheField) {
  FeedControllerOptions options;
  options.period_s = 0.2;
  try {
    FeedController controller(options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("period_s"), std::string::npos) << e.what();
  }
}

TEST(FeedController, MakesThePeakGainFromTheMeanGainAndTheShape) {
  const VirtualLoad v = make_virtual_load(ControlledQuantity::kPeakResultantForce, 1.0, true, 300.0,
                                          200.0, 1.0e6, 5.0, 2.0e4, 1e-4);
  EXPECT_DOUBLE_EQ(v.load, 300.0);
  EXPECT_DOUBLE_EQ(v.gain_per_m, 1.5e6);
  const VirtualLoad t = make_virtual_load(ControlledQuantity::kSpindleTorque, 1.0, true, 300.0,
                                          200.0, 1.0e6, 5.0, 2.0e4, 1e-4);
  EXPECT_DOUBLE_EQ(t.load, 5.0);
  EXPECT_DOUBLE_EQ(t.gain_per_m, 2.0e4);
}

// Engaged states 5 ms apart at 100 %: load L_v, sensitivity G·f_t, so (A2) needs
// o = (L_ref/k̂ − (L_v − G·f_t)) / (G·f_t).
std::vector<VirtualLoad> steady_states(double load, double sensitivity, int count) {
  std::vector<VirtualLoad> states(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    VirtualLoad& v = states[static_cast<std::size_t>(k)];
    v.t_nominal_s = 0.005 * k;
    v.engaged = true;
    v.load = load;
    v.feed_per_tooth_m = 1e-4;
    v.gain_per_m = sensitivity / v.feed_per_tooth_m;
  }
  return states;
}

TEST(FeedController, KeepsTheCornerMarginOnTheStatesAfterACorner) {
  // L_v 400 N, G·f_t 300 N: o = (400 − 100)/300 = 1 without the margin, (400/1.1 − 100)/300
  // = 0.879 where a state in the horizon is a corner.
  std::vector<VirtualLoad> states = steady_states(400.0, 300.0, 40);
  ToolLimits limits = test_limits();
  FeedController plain;
  plain.select_tool(limits, kReference_N);
  ControlInput in;
  in.upcoming = std::span<const VirtualLoad>(states.data(), states.size());
  EXPECT_NEAR(plain.step(in).feedforward_override, 1.0, 1e-12);
  states[20].corner = true;  // 0.1 s ahead, within the horizon
  FeedController cornered;
  cornered.select_tool(limits, kReference_N);
  EXPECT_NEAR(cornered.step(in).feedforward_override, (400.0 / 1.1 - 100.0) / 300.0, 1e-12);
  FeedControllerOptions off;
  off.corner_margin = 0.0;
  FeedController without(off);
  without.select_tool(limits, kReference_N);
  EXPECT_NEAR(without.step(in).feedforward_override, 1.0, 1e-12);
}

TEST(FeedController, LooksFurtherAheadWhenItIsSteppedLate) {
  // Light states (the reference needs more than the maximum override), one heavy state 0.3 s
  // ahead (nominal): beyond the horizon of a 0.1 s step (rate 1.2: 1.2·(0.05 + 4·0.02 + 0.1) =
  // 0.276 s), within that of a 0.2 s step (rate 1.3: 0.429 s).
  std::vector<VirtualLoad> states = steady_states(200.0, 150.0, 100);
  states[60].load = 800.0;  // needs (400 − 650)/150 < 0
  ToolLimits limits = test_limits();
  limits.entry_time_s = 0.0;
  ControlInput in;
  in.upcoming = std::span<const VirtualLoad>(states.data(), states.size());
  const auto second_step_feedforward = [&](double interval_s) {
    FeedController controller;
    controller.select_tool(limits, kReference_N);
    in.t_s = 1.0;
    const ControlOutput first = controller.step(in);
    EXPECT_NEAR(first.override, 1.1, 1e-12);  // rise-limited from the entry override
    in.t_s = 1.0 + interval_s;
    return controller.step(in).feedforward_override;
  };
  EXPECT_NEAR(second_step_feedforward(0.1), limits.max_override, 1e-12);
  EXPECT_NEAR(second_step_feedforward(0.2), 0.0, 1e-12);
}

TEST(FeedController, StepAllocatesNothing) {
  PlantOptions options;
  const Plant plant({{5.0, 3.0, 0.5, 0.3}}, options);
  FeedController controller;
  controller.select_tool(test_limits(), kReference_N);
  ControlInput in;
  in.upcoming = std::span<const VirtualLoad>(plant.table().data(), 200);
  in.has_measurement = true;
  in.measured_load = 380.0;
  in.measured_state = plant.table()[10];
  in.effective_override = 1.0;
  drivecal::test::g_allocations = 0;
  drivecal::test::g_count_allocations = true;
  double sum = 0.0;
  for (int k = 0; k < 10000; ++k) {
    in.t_s = 0.1 * k;
    sum += controller.step(in).override;
  }
  drivecal::test::g_count_allocations = false;
  EXPECT_EQ(drivecal::test::g_allocations.load(), 0);
  EXPECT_GT(sum, 0.0);
  // Positive control: the counter counts.
  drivecal::test::g_count_allocations = true;
  auto* p = new std::vector<double>(10);
  drivecal::test::g_count_allocations = false;
  delete p;
  EXPECT_GT(drivecal::test::g_allocations.load(), 0);
}

}  // namespace
}  // namespace drivecal::afc
