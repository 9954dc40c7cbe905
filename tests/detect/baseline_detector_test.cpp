// BaselineDetector (docs/detection.md, "Baseline"): the same breakages are caught without the
// virtual model, and the comparison the issue asks for: how many false alarms the virtual
// reference removes over a program with engagement changes and no breakage.
#include "drivecal/detect/baseline_detector.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "detect/synthetic_cut.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/detect/breakage_detector.hpp"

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

std::vector<testing::Segment> steady_slot() {
  const testing::Segment a = testing::air(1 * kMm, 10);
  const testing::Segment s = testing::slot(8 * kMm, 4 * kMm, 30);
  return {a, testing::transition(1 * kMm, a, s, 20), s, testing::air(1 * kMm, 40)};
}

double time_in_slot(const SyntheticCut& cut, double revs) {
  return cut.nominal_time_at(2 * kMm) + 0.1 + revs * cut.revolution_s();
}

// Collects a detector's events; after each one the detector is re-armed three revolutions later
// (an operator acknowledging it), so that each alarm episode counts once.
template <class Detector>
struct Recorder {
  Detector& d;
  double rearm_after_s;
  EventLog log;
  double rearm_at_s = -1.0;
  void push(const DetectorSample& s) {
    if (rearm_at_s >= 0.0 && s.t_s >= rearm_at_s) {
      d.rearm();
      rearm_at_s = -1.0;
    }
    const DetectorOutput& o = d.push(s);
    if (o.has_event) {
      log.entries.push_back({static_cast<int>(o.event.type), o.event.t_s, o.event.tooth,
                             o.event.value, o.event.block_number});
      rearm_at_s = s.t_s + rearm_after_s;
    }
  }
};

template <class Detector>
EventLog run(SyntheticCut& cut, Detector& d) {
  Recorder<Detector> r{d, 3.0 * cut.revolution_s(), {}};
  cut.run([&](const DetectorSample& s, const testing::SampleTruth&) { r.push(s); });
  return r.log;
}

TEST(BaselineDetector, CatchesTheSameBrokenTeethAndLostTips) {
  double worst_breakage = 0.0, worst_tip = 0.0;
  int caught = 0, cases = 0;
  for (const Combo& c : kCombos) {
    for (double phase : {0.0, 0.31, 0.77}) {
      for (bool tip : {false, true}) {
        CutOptions o;
        o.rpm = c.rpm;
        o.flutes = c.flutes;
        o.seed = 21;
        o.broken_tooth = 1 % c.flutes;
        SyntheticCut probe(steady_slot(), o);
        const double t_event = time_in_slot(probe, 5.0 + phase);
        if (tip) {
          o.tip_loss_t_s = t_event;
        } else {
          o.breakage_t_s = t_event;
        }
        SyntheticCut cut(steady_slot(), o);
        BaselineDetector d;
        const EventLog log = run(cut, d);
        ++cases;
        ASSERT_FALSE(log.entries.empty()) << c.rpm << " rpm " << c.flutes << " flutes tip " << tip;
        const auto& first = log.entries.front();
        EXPECT_GT(first.t_s, t_event) << "no alarm before the event in a steady slot";
        // A lost tip may first look like a broken tooth (the period it happens in is short);
        // the tip loss follows.
        const EventType want = tip ? EventType::kTipLoss : EventType::kToothBreakage;
        const bool found = log.count(static_cast<int>(want)) > 0;
        EXPECT_TRUE(found);
        if (!tip) {
          EXPECT_EQ(first.type, static_cast<int>(want));
        }
        const double lat = (first.t_s - t_event) / cut.revolution_s();
        EXPECT_LT(lat, 2.0) << c.rpm << " rpm " << c.flutes << " flutes tip " << tip;
        if (found) ++caught;
        (tip ? worst_tip : worst_breakage) = std::max(tip ? worst_tip : worst_breakage, lat);
      }
    }
  }
  EXPECT_EQ(caught, cases);
  std::printf(
      "[ baseline ] caught %d of %d; worst latency from the event: breakage %.2f rev, "
      "tip loss %.2f rev\n",
      caught, cases, worst_breakage, worst_tip);
}

TEST(BaselineDetector, FalseAlarmsOnEngagementChangesWhereTheVirtualReferenceDoesNot) {
  int baseline_total = 0, virtual_total = 0, runs = 0;
  std::map<std::int64_t, int> by_block;
  for (const Combo& c : kCombos) {
    for (double runout_um : {5.0, 10.0}) {
      CutOptions o;
      o.rpm = c.rpm;
      o.flutes = c.flutes;
      o.seed = 3;
      o.runout_m = runout_um * 1e-6;
      o.override = testing::engagement_steps_override(o);
      SyntheticCut cut(testing::engagement_steps_program(), o);
      BaselineDetector baseline;
      BreakageDetector with_model;
      Recorder<BaselineDetector> rb{baseline, 3.0 * cut.revolution_s(), {}};
      Recorder<BreakageDetector> rv{with_model, 3.0 * cut.revolution_s(), {}};
      cut.run([&](const DetectorSample& s, const testing::SampleTruth&) {
        rb.push(s);
        rv.push(s);
      });
      const EventLog& b = rb.log;
      const EventLog& v = rv.log;
      for (const auto& e : b.entries) ++by_block[e.block];
      std::printf(
          "  %4.0f rpm %d flutes runout %2.0f um: baseline %zu false alarms "
          "(%d breakage, %d tip loss), virtual reference %zu\n",
          c.rpm, c.flutes, runout_um, b.entries.size(),
          b.count(static_cast<int>(EventType::kToothBreakage)),
          b.count(static_cast<int>(EventType::kTipLoss)), v.entries.size());
      EXPECT_EQ(v.entries.size(), 0u);
      baseline_total += static_cast<int>(b.entries.size());
      virtual_total += static_cast<int>(v.entries.size());
      ++runs;
    }
  }
  std::string blocks;
  for (const auto& [block, count] : by_block) {
    blocks += " N" + std::to_string(block) + ":" + std::to_string(count);
  }
  std::printf(
      "[ comparison ] %d runs without breakage: baseline %d false alarm episodes, "
      "virtual reference %d; baseline alarms by block:%s\n",
      runs, baseline_total, virtual_total, blocks.c_str());
  EXPECT_GT(baseline_total, runs) << "the baseline false-alarms on the engagement changes";
}

TEST(BaselineDetectorOptions, RejectsANonPositiveInMaterialLevelNamingTheField) {
  BaselineDetectorOptions o;
  o.min_resultant_N = 0.0;
  try {
    BaselineDetector d(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "baseline.min_resultant_N");
  }
}

}  // namespace
}  // namespace drivecal::detect
