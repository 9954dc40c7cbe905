// The motion rule of the hit judgement (docs/frf.md, "Hits on a moving axis"): synthetic records
// of the two-mode system with a motor velocity series. A hit during a steady traverse is accepted,
// one whose window holds a reversal or a stop is rejected, a hit at standstill is accepted with a
// warning, and a record without velocity is judged as before.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "drivecal/core/error.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "synthetic.hpp"

namespace drivecal::frf {
namespace {

using test::ModalSystem;
using test::RecordSpec;

constexpr double kFs = 10000.0;
constexpr double kTraverse_rad_per_s = -10.47;  // F1000 on a 10 mm lead, toward negative

RecordSpec spec_with_hits() {
  RecordSpec spec;
  spec.sample_rate_hz = kFs;
  spec.duration_s = 13.5;
  spec.pulses = test::regular_hits(8, 0.8, 1.5, 0.1, 7);
  spec.output_noise_std_Nm = 0.0005;
  spec.seed = 7;
  return spec;
}

// A velocity series: `profile(t)` plus encoder-like noise of 0.03 rad/s (fixed seed).
template <class Profile>
std::vector<double> velocity_series(std::size_t samples, Profile profile) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<double> v(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    v[i] = profile(static_cast<double>(i) / kFs) + noise(rng);
  }
  return v;
}

// Linear from a at t0 to b at t1, constant outside.
double ramp(double t, double t0, double t1, double a, double b) {
  if (t <= t0) return a;
  if (t >= t1) return b;
  return a + (b - a) * (t - t0) / (t1 - t0);
}

TEST(MotionRule, AcceptsEveryHitOfASteadyTraverseAndKeepsTheFrf) {
  const ModalSystem sys(test::two_modes(), kFs);
  auto rec = test::make_record(sys, spec_with_hits());
  const FrfResult without = estimate_frf(rec.record);
  rec.record.motor_velocity_rad_per_s =
      velocity_series(rec.record.hammer_force_N.size(), [](double) { return kTraverse_rad_per_s; });
  const FrfResult r = estimate_frf(rec.record);
  ASSERT_EQ(r.hits.size(), 8u);
  for (const auto& h : r.hits) {
    EXPECT_TRUE(h.accepted) << h.describe();
    ASSERT_TRUE(h.pre_hit_velocity_rad_per_s);
    EXPECT_NEAR(*h.pre_hit_velocity_rad_per_s, kTraverse_rad_per_s, 0.02);
    EXPECT_FALSE(h.at_standstill);
    EXPECT_TRUE(h.detail.empty()) << h.detail;
  }
  for (const auto& w : r.warnings)
    EXPECT_THAT(w, ::testing::Not(::testing::HasSubstr("standstill")));
  EXPECT_THAT(r.brief_report(), ::testing::HasSubstr("8 accepted hits while moving"));
  // The velocity only judges the hits: the spectra are those without it.
  ASSERT_EQ(r.frf.h1.size(), without.frf.h1.size());
  for (std::size_t k = 0; k < r.frf.h1.size(); ++k) EXPECT_EQ(r.frf.h1[k], without.frf.h1[k]);
}

TEST(MotionRule, RejectsAHitWhoseWindowHoldsAReversalOrAStop) {
  const ModalSystem sys(test::two_modes(), kFs);
  const RecordSpec spec = spec_with_hits();
  auto rec = test::make_record(sys, spec);
  const double t3 = spec.pulses[2].t_s;  // reverses 0.3 s after hit 3 and stays reversed
  const double t6 = spec.pulses[5].t_s;  // stops 0.25 s after hit 6, moves again before hit 7
  rec.record.motor_velocity_rad_per_s =
      velocity_series(rec.record.hammer_force_N.size(), [&](double t) {
        double v = ramp(t, t3 + 0.25, t3 + 0.35, kTraverse_rad_per_s, -kTraverse_rad_per_s);
        if (t > t6) v = ramp(t, t6 + 0.2, t6 + 0.3, v, 0.0);
        if (t > t6 + 1.0) v = ramp(t, t6 + 1.0, t6 + 1.2, 0.0, -kTraverse_rad_per_s);
        return v;
      });
  const HitAnalysis a = analyse_hits(rec.record);
  ASSERT_EQ(a.hits.size(), 8u);
  ASSERT_GT(a.window_length_s, 0.4);  // both events lie inside the window
  for (std::size_t k = 0; k < a.hits.size(); ++k) {
    const bool bad = k == 2 || k == 5;
    EXPECT_EQ(a.hits[k].accepted, !bad) << a.hits[k].describe();
    EXPECT_EQ(a.hits[k].reason, bad ? HitRejection::kMotionReversal : HitRejection::kNone)
        << a.hits[k].describe();
  }
  EXPECT_EQ(a.accepted, 6u);
  EXPECT_THAT(a.hits[2].describe(),
              ::testing::HasSubstr("rejected: axis reversed or stopped during the hit"));
  EXPECT_THAT(a.hits[2].detail, ::testing::HasSubstr("reversed to"));
  EXPECT_THAT(a.hits[2].detail, ::testing::HasSubstr("-10.47 rad/s"));
  EXPECT_THAT(a.hits[5].detail, ::testing::HasSubstr("down to"));
  // Hits after the reversal move the other way and are fine.
  ASSERT_TRUE(a.hits[3].pre_hit_velocity_rad_per_s);
  EXPECT_NEAR(*a.hits[3].pre_hit_velocity_rad_per_s, -kTraverse_rad_per_s, 0.02);
  // The FRF comes from the six others.
  EXPECT_EQ(estimate_frf(rec.record).frf.averages, 6u);
}

TEST(MotionRule, AReversalAfterTheWindowDoesNotMatter) {
  const ModalSystem sys(test::two_modes(), kFs);
  const RecordSpec spec = spec_with_hits();
  auto rec = test::make_record(sys, spec);
  FrfOptions options;
  options.window_length_s = 0.4;
  const double t3 = spec.pulses[2].t_s;  // reverses 0.6 s after hit 3: outside its window
  rec.record.motor_velocity_rad_per_s =
      velocity_series(rec.record.hammer_force_N.size(), [&](double t) {
        return ramp(t, t3 + 0.6, t3 + 0.7, kTraverse_rad_per_s, -kTraverse_rad_per_s);
      });
  const HitAnalysis a = analyse_hits(rec.record, options);
  EXPECT_EQ(a.accepted, 8u);
  options.window_length_s = 0.8;
  const HitAnalysis longer = analyse_hits(rec.record, options);
  EXPECT_EQ(longer.hits[2].reason, HitRejection::kMotionReversal) << longer.hits[2].describe();
}

TEST(MotionRule, AcceptsHitsAtStandstillWithAWarning) {
  const ModalSystem sys(test::two_modes(), kFs);
  auto rec = test::make_record(sys, spec_with_hits());
  // At standstill the encoder velocity is noise (and the blow's own small response).
  rec.record.motor_velocity_rad_per_s =
      velocity_series(rec.record.hammer_force_N.size(), [](double) { return 0.0; });
  const FrfResult r = estimate_frf(rec.record);
  EXPECT_EQ(r.frf.averages, 8u);
  for (const auto& h : r.hits) {
    EXPECT_TRUE(h.accepted);
    EXPECT_TRUE(h.at_standstill);
    ASSERT_TRUE(h.pre_hit_velocity_rad_per_s);
    EXPECT_LT(std::abs(*h.pre_hit_velocity_rad_per_s), 0.05);
    EXPECT_EQ(h.detail, "axis at standstill");
    EXPECT_THAT(h.describe(), ::testing::EndsWith("accepted (axis at standstill)"));
  }
  std::size_t standstill_warnings = 0;
  for (const auto& w : r.warnings) {
    if (w.find("standstill") == std::string::npos) continue;
    ++standstill_warnings;
    EXPECT_THAT(w, ::testing::StartsWith("8 hits at standstill: pre-sliding friction"));
    EXPECT_THAT(w, ::testing::HasSubstr("traverse the axis slowly during the hits"));
  }
  EXPECT_EQ(standstill_warnings, 1u) << r.brief_report();
  EXPECT_THAT(r.brief_report(), ::testing::HasSubstr("all 8 accepted hits at standstill"));
}

TEST(MotionRule, OneHitAtStandstillAmongMovingOnesIsCountedAlone) {
  const ModalSystem sys(test::two_modes(), kFs);
  const RecordSpec spec = spec_with_hits();
  auto rec = test::make_record(sys, spec);
  const double t5 = spec.pulses[4].t_s;  // the axis waits around hit 5
  rec.record.motor_velocity_rad_per_s =
      velocity_series(rec.record.hammer_force_N.size(), [&](double t) {
        if (t > t5 - 0.5 && t < t5 + 1.0) return 0.0;
        return kTraverse_rad_per_s;
      });
  const FrfResult r = estimate_frf(rec.record);
  EXPECT_EQ(r.frf.averages, 8u);  // standing still throughout the window is no reversal
  EXPECT_TRUE(r.hits[4].at_standstill);
  EXPECT_FALSE(r.hits[3].at_standstill);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.rfind("1 hit at standstill:", 0) == 0;
  EXPECT_TRUE(warned) << r.brief_report();
}

TEST(MotionRule, MeasuresTheOutputNoiseOnlyWhereTheAxisMovesSteadily) {
  const ModalSystem sys(test::two_modes(), kFs);
  RecordSpec spec = spec_with_hits();
  const double sigma = 0.002;
  spec.output_noise_std_Nm = sigma;
  auto rec = test::make_record(sys, spec);
  // The traverse starts 0.6 s before the first hit: 20 ms of acceleration (J·dΩ/dt = 2 N·m),
  // then sliding friction of −0.6 N·m, and the structure rings (10 σ at 40 Hz, decaying with
  // 80 ms). None of it is measurement noise.
  const double t_start = spec.pulses[0].t_s - 0.6;
  for (std::size_t i = 0; i < rec.record.motor_torque_Nm.size(); ++i) {
    const double t = static_cast<double>(i) / kFs;
    if (t >= t_start && t < t_start + 0.02) rec.record.motor_torque_Nm[i] -= 2.0;
    if (t >= t_start) {
      rec.record.motor_torque_Nm[i] -=
          0.6 + 10.0 * sigma * std::exp(-(t - t_start) / 0.08) *
                    std::sin(2 * std::numbers::pi * 40.0 * (t - t_start));
    }
  }
  const FrfResult blind = estimate_frf(rec.record);
  EXPECT_GT(blind.output_noise_std_Nm, 50.0 * sigma);  // the start counted as noise
  rec.record.motor_velocity_rad_per_s = velocity_series(
      rec.record.hammer_force_N.size(),
      [&](double t) { return ramp(t, t_start, t_start + 0.02, 0.0, kTraverse_rad_per_s); });
  const FrfResult r = estimate_frf(rec.record);
  EXPECT_NEAR(r.output_noise_std_Nm, sigma, 0.1 * sigma);
  EXPECT_NEAR(r.frf.output_noise_psd, 2 * sigma * sigma / kFs, 0.15 * 2 * sigma * sigma / kFs);
  const HitAnalysis a = analyse_hits(rec.record);
  // The record runs from the end of the ramp and the settling time on.
  EXPECT_GE(static_cast<double>(a.noise_record_begin) / kFs, t_start + 0.02 + 0.245);
  EXPECT_LT(static_cast<double>(a.noise_record_begin) / kFs, t_start + 0.02 + 0.26);
  EXPECT_GT(a.noise_record_end, a.noise_record_begin + 1500);
  EXPECT_EQ(r.frf.averages, 8u);
}

TEST(MotionRule, WithoutAVelocitySeriesHitsAreJudgedAsBefore) {
  const ModalSystem sys(test::two_modes(), kFs);
  const auto rec = test::make_record(sys, spec_with_hits());
  ASSERT_TRUE(rec.record.motor_velocity_rad_per_s.empty());
  const FrfResult r = estimate_frf(rec.record);
  EXPECT_EQ(r.frf.averages, 8u);
  for (const auto& h : r.hits) {
    EXPECT_FALSE(h.pre_hit_velocity_rad_per_s);
    EXPECT_FALSE(h.at_standstill);
    EXPECT_EQ(h.describe().substr(h.describe().size() - 8), "accepted");
  }
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("standstill"), std::string::npos) << w;
  EXPECT_EQ(r.brief_report().find("axis motion"), std::string::npos);
}

TEST(MotionRule, RejectsAVelocitySeriesOfAnotherLengthOrWithNaN) {
  const ModalSystem sys(test::two_modes(), kFs);
  auto rec = test::make_record(sys, spec_with_hits());
  rec.record.motor_velocity_rad_per_s.assign(rec.record.hammer_force_N.size() - 1, 0.0);
  try {
    analyse_hits(rec.record);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.where(), ::testing::HasSubstr("motor_velocity_rad_per_s"));
  }
  rec.record.motor_velocity_rad_per_s.assign(rec.record.hammer_force_N.size(), 0.0);
  rec.record.motor_velocity_rad_per_s[100] = std::nan("");
  EXPECT_THROW(analyse_hits(rec.record), InputError);
}

TEST(MotionRule, OptionsAreValidatedByName) {
  const auto field_of = [](const FrfOptions& o) {
    try {
      o.validate();
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("valid");
  };
  FrfOptions o;
  o.moving_velocity_rad_per_s = 0.0;
  EXPECT_EQ(field_of(o), "FrfOptions.moving_velocity_rad_per_s");
  o = {};
  o.min_speed_fraction = 1.0;
  EXPECT_EQ(field_of(o), "FrfOptions.min_speed_fraction");
  o = {};
  o.motion_smoothing_s = -0.1;
  EXPECT_EQ(field_of(o), "FrfOptions.motion_smoothing_s");
  o = {};
  o.noise_settle_s = -1.0;
  EXPECT_EQ(field_of(o), "FrfOptions.noise_settle_s");
}

TEST(MotionRule, ImpulseRecordTakesTheRunsVelocity) {
  capture::Run run;
  run.name = "impulse_X_1";
  run.kind = capture::RunKind::kImpulse;
  run.axis = "X";
  run.sample_rate_hz = kFs;
  run.samples = 3;
  run.datasets = {{"current", {"A", {0.1, 0.2, 0.3}}},
                  {"hammer_force", {"N", {0.0, 5.0, 0.0}}},
                  {"velocity", {"rad/s", {-10.0, -10.5, -10.2}}}};
  const capture::AxisParameters axis{1.2, 10.0, 0.9};
  ImpulseRecord r = impulse_record(run, axis);
  EXPECT_EQ(r.motor_velocity_rad_per_s, (std::vector<double>{-10.0, -10.5, -10.2}));
  run.datasets.erase("velocity");
  r = impulse_record(run, axis);
  EXPECT_TRUE(r.motor_velocity_rad_per_s.empty());
}

}  // namespace
}  // namespace drivecal::frf
