// WearTracker (docs/detection.md, "Wear"): the measured/virtual load ratio per tool, its trend
// and the per-tool wear limit, on synthetic cuts whose true coefficients grow with the cutting
// time (flank wear: edge forces grow faster than the cutting forces, as in virtual-tnc).
#include "drivecal/detect/wear_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "detect/synthetic_cut.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::detect {
namespace {
using testing::CutOptions;
using testing::SyntheticCut;
constexpr double kMm = 1e-3;

std::vector<testing::Segment> long_slot(double length_m) {
  const testing::Segment a = testing::air(1 * kMm, 10);
  const testing::Segment s = testing::slot(length_m, 4 * kMm, 30);
  return {a, testing::transition(1 * kMm, a, s, 20), s, testing::air(1 * kMm, 40)};
}

struct Truth {
  double crossing_t_s = -1.0;  // when the true ratio (true/virtual mean torque+resultant) crosses
  double slope_per_s = 0.0;    // of the true ratio over the cut (least squares)
};

TEST(WearTracker, RaisesTheWearLimitOnceWhenTheTrueRatioCrossesIt) {
  CutOptions o;
  o.rpm = 2000;
  o.flutes = 4;
  o.true_factor_cutting = 1.0;
  o.true_factor_edge = 1.0;
  o.wear_cutting_per_s = 0.01;  // +1 % per second of cutting
  o.wear_edge_per_s = 0.05;
  SyntheticCut cut(long_slot(250 * kMm), o);  // ≈ 19 s of cutting
  WearTrackerOptions wo;
  wo.limits = {{3, 1.25}};
  wo.ratio_time_constant_s = 1.0;
  wo.slope_time_constant_s = 30.0;
  WearTracker wear(wo);
  int events = 0;
  double event_t = -1.0;
  // Ground truth: the true loads' ratio to the virtual ones, per 0.1 s.
  double sum_t = 0, sum_r = 0, sum_vt = 0, sum_vr = 0, t0 = -1;
  Truth truth;
  double sw = 0, st = 0, sq = 0, stt = 0, stq = 0;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth& tr) {
    const WearOutput& w = wear.push(s);
    if (w.has_event) {
      ++events;
      event_t = s.t_s;
      EXPECT_EQ(w.event.type, EventType::kWearLimit);
      EXPECT_EQ(w.event.tool, 3);
      EXPECT_DOUBLE_EQ(w.event.threshold, 1.25);
    }
    if (!tr.engaged || !s.reference.engaged) return;
    if (t0 < 0) t0 = s.t_s;
    sum_t += tr.true_torque_Nm;
    sum_r += tr.true_resultant_N;
    sum_vt += s.reference.mean_torque_Nm;
    sum_vr += s.reference.mean_resultant_N;
    if (s.t_s - t0 >= 0.1) {
      const double q = 0.5 * (sum_t / sum_vt + sum_r / sum_vr);
      const double tc = s.t_s;
      if (truth.crossing_t_s < 0 && q >= 1.25) truth.crossing_t_s = tc;
      sw += 1;
      st += tc;
      sq += q;
      stt += tc * tc;
      stq += tc * q;
      sum_t = sum_r = sum_vt = sum_vr = 0;
      t0 = s.t_s;
    }
  });
  truth.slope_per_s = (sw * stq - st * sq) / (sw * stt - st * st);
  ASSERT_GT(truth.crossing_t_s, 0.0);
  EXPECT_EQ(events, 1);
  const ToolWearState* st3 = wear.tool_state(3);
  ASSERT_NE(st3, nullptr);
  EXPECT_TRUE(st3->limit_reached);
  // The event follows the true crossing by about the averaging time constant.
  EXPECT_GT(event_t, truth.crossing_t_s - 0.5);
  EXPECT_LT(event_t, truth.crossing_t_s + 2.5 * wo.ratio_time_constant_s);
  // The trend: the weighted line's slope against the truth's.
  EXPECT_NEAR(st3->slope_per_s, truth.slope_per_s, 0.15 * truth.slope_per_s);
  std::printf(
      "[ wear ] true ratio crosses 1.25 at %.2f s, event at %.2f s; slope %.4f/s "
      "(true %.4f/s), ratio %.3f after %.1f s of cutting\n",
      truth.crossing_t_s, event_t, st3->slope_per_s, truth.slope_per_s, st3->ratio_ewma,
      st3->cut_time_s);
}

TEST(WearTracker, KeepsToolsApartWithTheirOwnLimits) {
  WearTrackerOptions wo;
  wo.limits = {{3, 1.08}, {5, 1.5}};
  wo.ratio_time_constant_s = 0.5;
  WearTracker wear(wo);
  int events3 = 0, events5 = 0;
  for (int tool : {3, 5, 7}) {
    CutOptions o;
    o.tool = tool;
    o.rpm = 2000;
    o.flutes = 3;
    o.true_factor_cutting = 1.12;  // ratio ≈ 1.1 without wear
    o.true_factor_edge = 1.12;
    SyntheticCut cut(long_slot(60 * kMm), o);
    cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
      const WearOutput& w = wear.push(s);
      if (w.has_event) (w.event.tool == 3 ? events3 : events5)++;
    });
  }
  EXPECT_EQ(events3, 1);  // 1.12 > 1.08
  EXPECT_EQ(events5, 0);  // below 1.5; tool 7 below the default 1.3
  ASSERT_EQ(wear.tools().size(), 3u);
  for (const ToolWearState& t : wear.tools()) {
    EXPECT_NEAR(t.ratio_ewma, 1.12, 0.04) << "tool " << t.tool;
    EXPECT_GT(t.cut_time_s, 3.0);
  }
  EXPECT_DOUBLE_EQ(wear.tool_state(7)->limit_ratio, 1.3);
}

TEST(WearTracker, MeasuresWearFromTheFirstCutWhenAskedToInsteadOfTheModel) {
  // The model is 25 % off (its coefficients): against the model the ratio starts at 1.25, but
  // relative to the first cut only the wear counts.
  CutOptions o;
  o.rpm = 2000;
  o.flutes = 2;
  o.true_factor_cutting = 1.25;
  o.true_factor_edge = 1.25;
  SyntheticCut cut(long_slot(60 * kMm), o);
  WearTrackerOptions wo;
  wo.relative_to_first_cut = true;
  wo.first_cut_s = 1.0;
  wo.default_limit_ratio = 1.2;
  WearTracker wear(wo);
  int events = 0;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
    events += wear.push(s).has_event;
  });
  EXPECT_EQ(events, 0);
  const ToolWearState* t = wear.tool_state(3);
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->first_cut_done);
  EXPECT_NEAR(t->first_cut_ratio, 1.25, 0.05);
  EXPECT_NEAR(t->tracked(), 1.0, 0.03);
}

TEST(WearTracker, LeavesALostTipOutOfTheTrend) {
  CutOptions o;
  o.rpm = 2000;
  o.flutes = 3;
  o.tip_loss_t_s = 2.0;
  SyntheticCut cut(long_slot(60 * kMm), o);
  WearTracker wear;
  double before = 0.0;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
    const WearOutput& w = wear.push(s);
    if (s.t_s < 2.0 && w.tool) before = w.tool->ratio_ewma;
  });
  const ToolWearState* t = wear.tool_state(3);
  ASSERT_NE(t, nullptr);
  // Only the revolutions the loss happened in (partly cut) enter; the empty ones do not.
  EXPECT_NEAR(t->ratio_ewma, before, 0.02);
  EXPECT_GT(before, 0.8);
}

TEST(WearTrackerOptions, RejectsATwiceListedToolNamingTheEntry) {
  WearTrackerOptions o;
  o.limits = {{3, 1.2}, {3, 1.4}};
  try {
    WearTracker w(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "wear.limits[1].tool");
  }
}

}  // namespace
}  // namespace drivecal::detect
