// BreakageDetector (docs/detection.md, "Breakage detector"): synthetic cuts from known per-tooth
// loads through an estimate-like lag, bandwidth and noise, against a virtual model with nominal
// coefficients (10 % off the true cutting ones, 10 % off the edge ones) and no runout.
#include "drivecal/detect/breakage_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "detect/synthetic_cut.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::detect {
namespace {
using testing::CutOptions;
using testing::EventLog;
using testing::SyntheticCut;
constexpr double kMm = 1e-3;

struct Combo {
  double rpm;
  int flutes;
};
const Combo kCombos[] = {{1000, 2}, {1000, 3}, {1000, 4}, {2000, 2}, {2000, 3}, {2000, 4}};

// A steady 4 mm slot with a lead-in in air and a gradual entry (at least 0.5 s of it).
std::vector<testing::Segment> steady_slot(double length_m) {
  length_m = std::max(length_m, 8 * kMm);
  const testing::Segment a = testing::air(1 * kMm, 10);
  const testing::Segment s = testing::slot(length_m, 4 * kMm, 30);
  return {a, testing::transition(1 * kMm, a, s, 20), s, testing::air(1 * kMm, 40)};
}

EventLog run_breakage(SyntheticCut& cut, BreakageDetector& d, int* skipped_air = nullptr,
                      int* skipped_changing = nullptr, bool rearm = false) {
  EventLog log;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
    const DetectorOutput& o = d.push(s);
    if (o.window_complete && skipped_air && o.skip == SkipReason::kAir) ++*skipped_air;
    if (o.window_complete && skipped_changing && o.skip == SkipReason::kVirtualChanging) {
      ++*skipped_changing;
    }
    if (o.has_event) {
      log.entries.push_back({static_cast<int>(o.event.type), o.event.t_s, o.event.tooth,
                             o.event.value, o.event.block_number});
      if (rearm) d.rearm();
    }
  });
  return log;
}

// The nominal time at which the steady slot of steady_slot() is reached plus `revs` revolutions.
double time_in_slot(const SyntheticCut& cut, double revs) {
  return cut.nominal_time_at(2 * kMm) + 0.1 + revs * cut.revolution_s();
}

struct Latency {
  double worst_from_event_rev = 0.0;
  double worst_from_missed_pass_rev = 0.0;
};

void check_breakage(bool use_torque, bool use_resultant, Latency* summary,
                    double lookahead_s = 0.010, double from_pass_limit_rev = 1.0) {
  for (const Combo& c : kCombos) {
    for (double phase : {0.0, 0.31, 0.77}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.seed = 7 + static_cast<std::uint32_t>(phase * 100);
      o.broken_tooth = 1 % c.flutes;
      o.lookahead_s = lookahead_s;
      SyntheticCut probe(steady_slot(4 * kMm), o);
      o.breakage_t_s = time_in_slot(probe, 5.0 + phase);
      SyntheticCut cut(steady_slot(4 * kMm), o);
      BreakageDetectorOptions bo;
      bo.use_torque = use_torque;
      bo.use_resultant = use_resultant;
      BreakageDetector d(bo);
      const EventLog log = run_breakage(cut, d);
      const auto t = log.first_time(static_cast<int>(EventType::kToothBreakage));
      ASSERT_TRUE(t.has_value()) << c.rpm << " rpm, " << c.flutes << " flutes, phase " << phase;
      EXPECT_EQ(log.count(static_cast<int>(EventType::kToothBreakage)), 1);
      EXPECT_EQ(log.count(static_cast<int>(EventType::kTipLoss)), 0);
      EXPECT_EQ(log.count(static_cast<int>(EventType::kOverload)), 0);
      EXPECT_EQ(log.entries.front().type, static_cast<int>(EventType::kToothBreakage));
      const double rev = cut.revolution_s();
      const double from_event = (*t - *o.breakage_t_s) / rev;
      const double from_pass = (*t - *cut.first_missed_pass_s()) / rev;
      EXPECT_GT(from_event, 0.0);
      // The broken tooth's first missed pass is up to one revolution after the event; from
      // that pass on the detection takes less than one revolution.
      EXPECT_LT(from_pass, from_pass_limit_rev)
          << c.rpm << " rpm, " << c.flutes << " flutes, phase " << phase;
      summary->worst_from_event_rev = std::max(summary->worst_from_event_rev, from_event);
      summary->worst_from_missed_pass_rev =
          std::max(summary->worst_from_missed_pass_rev, from_pass);
    }
  }
}

TEST(BreakageDetector, DetectsOneBrokenToothWithinOneRevolutionOnTorqueAndForce) {
  Latency l;
  check_breakage(true, true, &l);
  std::printf(
      "[ breakage, both channels ] worst latency %.2f rev from the missed pass, %.2f rev "
      "from the event\n",
      l.worst_from_missed_pass_rev, l.worst_from_event_rev);
}

TEST(BreakageDetector, DetectsOneBrokenToothFromTheResultantForceAlone) {
  Latency l;
  check_breakage(false, true, &l);
  std::printf(
      "[ breakage, resultant ] worst latency %.2f rev from the missed pass, %.2f rev "
      "from the event\n",
      l.worst_from_missed_pass_rev, l.worst_from_event_rev);
}

TEST(BreakageDetector, DetectsOneBrokenToothFromTheSpindleTorqueAlone) {
  Latency l;
  check_breakage(true, false, &l);
  std::printf(
      "[ breakage, torque ] worst latency %.2f rev from the missed pass, %.2f rev "
      "from the event\n",
      l.worst_from_missed_pass_rev, l.worst_from_event_rev);
}

TEST(BreakageDetector, DetectsABrokenToothInHalfAndTenPercentImmersionWithTenMicronRunout) {
  const double half_st = std::numbers::pi / 2.0;
  const double tenth_st = std::numbers::pi - std::acos(1.0 - 2.0 * 0.1);
  double worst = 0.0;
  for (const Combo& c : kCombos) {
    for (double st : {half_st, tenth_st}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.runout_m = 10e-6;
      o.seed = 17;
      o.broken_tooth = 0;
      const testing::Segment a = testing::air(1 * kMm, 10);
      const testing::Segment k = testing::cut(8 * kMm, 4 * kMm, st, std::numbers::pi, 30);
      const std::vector<testing::Segment> path = {a, testing::transition(1 * kMm, a, k, 20), k,
                                                  testing::air(1 * kMm, 40)};
      SyntheticCut probe(path, o);
      o.breakage_t_s = time_in_slot(probe, 7.4);
      SyntheticCut cut(path, o);
      BreakageDetector d;
      const EventLog log = run_breakage(cut, d);
      ASSERT_EQ(log.entries.size(), 1u) << c.rpm << " rpm " << c.flutes << " flutes, st " << st;
      EXPECT_EQ(log.entries[0].type, static_cast<int>(EventType::kToothBreakage));
      const double from_pass =
          (log.entries[0].t_s - *cut.first_missed_pass_s()) / cut.revolution_s();
      EXPECT_LT(from_pass, 1.0) << c.rpm << " rpm " << c.flutes << " flutes, st " << st;
      worst = std::max(worst, from_pass);
    }
  }
  std::printf(
      "[ breakage, 50 %% and 10 %% immersion, 10 um runout ] worst latency %.2f rev from "
      "the missed pass\n",
      worst);
}

TEST(BreakageDetector, DetectsAToothBreakingAtAnAxialStepOnceTheModelIsSteadyAgain) {
  // virtual-tnc scripts breakage at the start of a block, which is often where the engagement
  // changes: the revolutions across the step are not judged, the ones after it are.
  double worst = 0.0;
  for (const Combo& c : kCombos) {
    CutOptions o;
    o.rpm = c.rpm;
    o.flutes = c.flutes;
    o.seed = 19;
    const testing::Segment a = testing::air(1 * kMm, 10);
    const testing::Segment s4 = testing::slot(4 * kMm, 4 * kMm, 30);
    const testing::Segment s6 = testing::slot(6 * kMm, 6 * kMm, 50);
    const std::vector<testing::Segment> path = {a,  testing::transition(1 * kMm, a, s4, 20),
                                                s4, testing::transition(0.1 * kMm, s4, s6, 40),
                                                s6, testing::air(1 * kMm, 60)};
    SyntheticCut probe(path, o);
    o.breakage_t_s = probe.nominal_time_at(5 * kMm);  // the start of the step
    SyntheticCut cut(path, o);
    BreakageDetector d;
    const EventLog log = run_breakage(cut, d);
    ASSERT_EQ(log.entries.size(), 1u) << c.rpm << " rpm " << c.flutes << " flutes";
    EXPECT_EQ(log.entries[0].type, static_cast<int>(EventType::kToothBreakage));
    const double lat = (log.entries[0].t_s - *o.breakage_t_s) / cut.revolution_s();
    EXPECT_LT(lat, 3.5) << c.rpm << " rpm " << c.flutes << " flutes";
    worst = std::max(worst, lat);
  }
  std::printf("[ breakage at an axial step ] worst latency %.2f rev from the event\n", worst);
}

TEST(BreakageDetector, WithoutTheLookaheadWaitsForTheNextToothAndStillDetects) {
  Latency l;
  check_breakage(true, true, &l, 0.0, 1.5);
  std::printf(
      "[ breakage, no lookahead ] worst latency %.2f rev from the missed pass, %.2f rev "
      "from the event\n",
      l.worst_from_missed_pass_rev, l.worst_from_event_rev);
}

// The caller holds the judgements over the break (a motion transient, chatter): once the hold
// ends, the revolutions one and two back are themselves after the break and repeat the broken
// pattern, so only the reference pattern of the last repeating revolution before it (D6) can
// tell. Without the lookahead, so that the fast path (one empty period) does not decide.
TEST(BreakageDetector, DetectsABreakThatHappenedWhileTheJudgementsWereHeld) {
  double worst = 0.0;
  for (const Combo& c : {Combo{1000, 3}, Combo{1000, 4}, Combo{2000, 2}, Combo{2000, 4}}) {
    for (double phase : {0.0, 0.4}) {
      for (const double max_age_s : {1.0, 0.0}) {
        CutOptions o;
        o.rpm = c.rpm;
        o.flutes = c.flutes;
        o.seed = 23;
        o.broken_tooth = 1;
        o.lookahead_s = 0.0;
        SyntheticCut probe(steady_slot(4 * kMm), o);
        const double rev = probe.revolution_s();
        o.breakage_t_s = time_in_slot(probe, 5.0 + phase);
        const double hold_from_s = *o.breakage_t_s - 0.5 * rev;
        const double hold_to_s = *o.breakage_t_s + 3.0 * rev;
        SyntheticCut cut(steady_slot(4 * kMm), o);
        BreakageDetectorOptions bo;
        bo.reference_max_age_s = max_age_s;
        BreakageDetector d(bo);
        std::optional<double> detected_s;
        cut.run([&](const DetectorSample& sample, const testing::SampleTruth&) {
          DetectorSample held = sample;
          held.hold = sample.t_s >= hold_from_s && sample.t_s <= hold_to_s;
          const DetectorOutput& out = d.push(held);
          if (out.has_event && !detected_s) {
            EXPECT_EQ(out.event.type, EventType::kToothBreakage);
            detected_s = out.event.t_s;
          }
        });
        if (max_age_s == 0.0) {
          // The history alone: the break is never seen (the defect (D6) mends).
          EXPECT_FALSE(detected_s.has_value()) << c.rpm << " rpm, " << c.flutes << " flutes";
          continue;
        }
        ASSERT_TRUE(detected_s.has_value()) << c.rpm << " rpm, " << c.flutes << " flutes";
        // The first revolution judged after the hold: the period the hold ends in, the guard
        // period and one revolution.
        const double after_hold_rev = (*detected_s - hold_to_s) / rev;
        EXPECT_LE(after_hold_rev, 1.0 + 2.0 / c.flutes) << c.rpm << " rpm, " << c.flutes;
        worst = std::max(worst, after_hold_rev);
      }
    }
  }
  std::printf("[ breakage during a hold ] worst latency %.2f rev after the hold\n", worst);
}

TEST(BreakageDetector, RaisesNoAlarmWhenTheReferenceIsMisalignedByTheDelayUncertainty) {
  // The estimate's lag differs from the delay the monitor aligns with by ±1.3 ms (the spread of
  // the compensated estimate's lag, docs/estimation.md), on top of the 5 ms state grid.
  for (const Combo& c : {Combo{1000, 4}, Combo{2000, 4}, Combo{2000, 2}}) {
    for (double delay_s : {0.0047, 0.0073}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.seed = 13;
      o.delay_s = delay_s;
      o.assumed_delay_s = 0.006;
      o.override = testing::engagement_steps_override(o);
      SyntheticCut cut(testing::engagement_steps_program(), o);
      BreakageDetector d;
      const EventLog log = run_breakage(cut, d, nullptr, nullptr, true);
      EXPECT_EQ(log.entries.size(), 0u)
          << c.rpm << " rpm, " << c.flutes << " flutes, delay " << delay_s;
    }
  }
}

TEST(BreakageDetector, DetectsTipLossWithinOneRevolution) {
  double worst = 0.0, worst_first = 0.0;
  for (const Combo& c : kCombos) {
    for (double phase : {0.0, 0.45}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.seed = 11;
      SyntheticCut probe(steady_slot(4 * kMm), o);
      o.tip_loss_t_s = time_in_slot(probe, 5.0 + phase);
      SyntheticCut cut(steady_slot(4 * kMm), o);
      BreakageDetector d;
      const EventLog log = run_breakage(cut, d);
      // The first empty period raises a tooth breakage (the lookahead says the cut goes on), the
      // second one the tip loss.
      const auto t = log.first_time(static_cast<int>(EventType::kTipLoss));
      ASSERT_TRUE(t.has_value()) << c.rpm << " rpm, " << c.flutes << " flutes";
      ASSERT_GE(log.entries.size(), 1u);
      EXPECT_LE(log.entries.size(), 2u);
      const double first = (log.entries.front().t_s - *o.tip_loss_t_s) / cut.revolution_s();
      const double lat = (*t - *o.tip_loss_t_s) / cut.revolution_s();
      EXPECT_LT(first, 1.0) << c.rpm << " rpm, " << c.flutes << " flutes, phase " << phase;
      EXPECT_LT(lat, 1.0 + 1.0 / c.flutes + 0.25)
          << c.rpm << " rpm, " << c.flutes << " flutes, phase " << phase;
      worst_first = std::max(worst_first, first);
      worst = std::max(worst, lat);
    }
  }
  std::printf(
      "[ tip loss ] worst latency of the first event %.2f rev, of the tip_loss event "
      "%.2f rev from the loss\n",
      worst_first, worst);
}

TEST(BreakageDetector, RaisesNoAlarmOverEngagementStepsEntriesExitsAirAndOverrideChanges) {
  int total_air = 0, total_changing = 0;
  for (const Combo& c : kCombos) {
    for (double runout_um : {5.0, 10.0}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.seed = 3;
      o.runout_m = runout_um * 1e-6;
      o.override = testing::engagement_steps_override(o);
      SyntheticCut cut(testing::engagement_steps_program(), o);
      BreakageDetector d;
      int air = 0, changing = 0;
      const EventLog log = run_breakage(cut, d, &air, &changing, true);
      EXPECT_EQ(log.entries.size(), 0u) << c.rpm << " rpm, " << c.flutes << " flutes";
      for (const auto& e : log.entries) {
        std::printf("  false alarm: %s at %.3f s block %lld value %.2f\n",
                    to_string(static_cast<EventType>(e.type)), e.t_s,
                    static_cast<long long>(e.block), e.value);
      }
      EXPECT_GT(d.output().judged_windows, d.output().windows / 3) << "it judged most of the cut";
      EXPECT_GT(air, 0);
      EXPECT_GT(changing, 0);
      total_air += air;
      total_changing += changing;
    }
  }
  std::printf("[ no-breakage program ] windows skipped: %d air, %d virtual changing\n", total_air,
              total_changing);
}

TEST(BreakageDetector, RaisesNoAlarmWhenTheReportedOverrideLagsTheActualFeed) {
  for (const Combo& c : kCombos) {
    CutOptions o;
    o.rpm = c.rpm;
    o.flutes = c.flutes;
    o.seed = 5;
    o.override = testing::engagement_steps_override(o);
    o.report_actual_override = false;  // the commanded value: the feed follows 20 ms later
    o.override_lag_s = 0.02;
    SyntheticCut cut(testing::engagement_steps_program(), o);
    BreakageDetector d;
    const EventLog log = run_breakage(cut, d, nullptr, nullptr, true);
    EXPECT_EQ(log.entries.size(), 0u) << c.rpm << " rpm, " << c.flutes << " flutes";
  }
}

TEST(BreakageDetector, LearnsTheIdleTorqueInAirAndStillDetects) {
  CutOptions o;
  o.rpm = 1000;
  o.flutes = 3;
  o.idle_torque_Nm = 0.8;  // about a fifth of the slot's torque
  o.seed = 9;
  SyntheticCut probe(steady_slot(4 * kMm), o);
  o.breakage_t_s = time_in_slot(probe, 6.2);
  SyntheticCut cut(steady_slot(4 * kMm), o);
  BreakageDetectorOptions bo;
  bo.use_resultant = false;
  BreakageDetector d(bo);
  const EventLog log = run_breakage(cut, d);
  EXPECT_NEAR(d.output().idle_torque_Nm, 0.8, 0.05);
  ASSERT_EQ(log.entries.size(), 1u);
  EXPECT_EQ(log.entries[0].type, static_cast<int>(EventType::kToothBreakage));
}

TEST(BreakageDetector, ReportsAnOverloadWhenTheLoadIsTwiceAndMoreTheVirtualOne) {
  CutOptions o;
  o.true_factor_cutting = 2.6;
  o.true_factor_edge = 2.6;
  SyntheticCut cut(steady_slot(3 * kMm), o);
  BreakageDetector d;
  const EventLog log = run_breakage(cut, d);
  ASSERT_EQ(log.entries.size(), 1u);
  EXPECT_EQ(log.entries[0].type, static_cast<int>(EventType::kOverload));
  EXPECT_GT(log.entries[0].value, 1.0);
}

TEST(BreakageDetector, NamesTheBrokenToothPeriodConsistentlyAcrossRevolutions) {
  // The same tooth breaking at different times is reported in the same tooth period.
  int tooth = -2;
  for (double phase : {0.0, 0.4, 1.7}) {
    CutOptions o;
    o.rpm = 2000;
    o.flutes = 4;
    o.broken_tooth = 2;
    SyntheticCut probe(steady_slot(6 * kMm), o);
    o.breakage_t_s = time_in_slot(probe, 5.0 + phase);
    SyntheticCut cut(steady_slot(6 * kMm), o);
    BreakageDetector d;
    const EventLog log = run_breakage(cut, d);
    ASSERT_EQ(log.entries.size(), 1u);
    if (tooth == -2) tooth = log.entries[0].tooth;
    EXPECT_EQ(log.entries[0].tooth, tooth);
    EXPECT_GE(log.entries[0].tooth, 0);
  }
}

TEST(BreakageDetector, SaysWhyAWindowWasNotJudged) {
  CutOptions o;
  SyntheticCut cut({testing::air(3 * kMm, 10)}, o);
  BreakageDetector d;
  int air = 0, other = 0;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
    const DetectorOutput& out = d.push(s);
    if (out.window_complete) {
      if (out.skip == SkipReason::kAir) ++air;
      if (out.judged) ++other;
    }
  });
  EXPECT_GT(air, 10);
  EXPECT_EQ(other, 0);
  EXPECT_STREQ(to_string(SkipReason::kVirtualChanging), "virtual_changing");
}

TEST(BreakageDetector, StartsOverForANewTool) {
  CutOptions o;
  o.flutes = 2;
  SyntheticCut cut(steady_slot(3 * kMm), o);
  BreakageDetector d;
  std::int64_t restarts_before = 0;
  int k = 0;
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
    DetectorSample x = s;
    if (++k > 20000) x.tool = 4;
    if (k == 20000) restarts_before = d.periods().restarts();
    d.push(x);
  });
  EXPECT_EQ(d.periods().restarts(), restarts_before + 1);
}

TEST(BreakageDetectorOptions, RejectsABadThresholdNamingTheField) {
  BreakageDetectorOptions o;
  o.tip_loss_threshold = -0.1;
  try {
    BreakageDetector d(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "breakage.tip_loss_threshold");
  }
  BreakageDetectorOptions none;
  none.use_torque = false;
  none.use_resultant = false;
  EXPECT_THROW(BreakageDetector{none}, InputError);
}

// A steady cut of 2.5 N·m (measured = virtual) with a 0.3 s pause of the judgements in the
// middle. Paused with `hold`, the periods are skipped as held and the idle torque is never
// learnt (the cut is no air); paused the old way, by clearing `engaged`, the learner takes the
// cutting torque for the idle level and the cut afterwards reads as a lost tip (the monitor's
// afc_steps.nc false alarm; positive control).
TEST(BreakageDetector, AHoldPausesTheJudgementsWithoutLearningTheCutAsIdleTorque) {
  for (const bool use_hold : {true, false}) {
    SCOPED_TRACE(use_hold ? "hold" : "engaged cleared");
    BreakageDetectorOptions o;
    o.use_resultant = false;
    BreakageDetector d(o);
    const double dt = 1e-4, omega = 200.0;
    int held = 0, judged_after = 0, tip_losses = 0;
    double max_idle = 0.0;
    for (int k = 0; k < 15000; ++k) {
      const double t = k * dt;
      DetectorSample s;
      s.t_s = t;
      s.tool = 1;
      s.flutes = 4;
      s.spindle_angle_rad = std::fmod(omega * t, 2.0 * std::numbers::pi);
      s.spindle_speed_rad_per_s = omega;
      s.torque_valid = true;
      s.torque_Nm = 2.5;
      s.reference.located = true;
      s.reference.engaged = true;
      s.reference.mean_torque_Nm = 2.5;
      const bool pause = t >= 0.5 && t < 0.8;
      if (pause && use_hold) s.hold = true;
      if (pause && !use_hold) s.reference.engaged = false;
      const DetectorOutput& out = d.push(s);
      max_idle = std::max(max_idle, out.idle_torque_Nm);
      if (out.has_event && out.event.type == EventType::kTipLoss) ++tip_losses;
      if (!out.window_complete) continue;
      if (out.skip == SkipReason::kHeld) ++held;
      if (t > 0.9 && out.judged) ++judged_after;
    }
    if (use_hold) {
      EXPECT_GT(held, 30);  // 0.3 s at 4 periods per 31 ms
      EXPECT_EQ(max_idle, 0.0);
      EXPECT_GT(judged_after, 50);
      EXPECT_EQ(tip_losses, 0);
      EXPECT_STREQ(to_string(SkipReason::kHeld), "held");
    } else {
      EXPECT_EQ(held, 0);
      EXPECT_GT(max_idle, 2.0);
      EXPECT_EQ(tip_losses, 1);
    }
  }
}

}  // namespace
}  // namespace drivecal::detect
