#include "drivecal/wizard/quality_gates.hpp"

#include <gtest/gtest.h>

#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

std::string all(const GateResult& g) {
  std::string s;
  for (const auto& p : g.problems) s += p + "\n";
  return s;
}

// A coherence of 0.95 everywhere except `dip` between lo and hi Hz, on 1 Hz lines to 500 Hz.
void coherence_with_dip(double lo, double hi, double dip, std::vector<double>& f,
                        std::vector<double>& c) {
  for (int k = 0; k <= 500; ++k) {
    f.push_back(k);
    c.push_back(k >= lo && k <= hi ? dip : 0.95);
  }
}

TEST(QualityGates, CoherenceDipIsFoundAndNamedWithAdvice) {
  std::vector<double> f, c;
  coherence_with_dip(150, 190, 0.5, f, c);
  GateOptions options;
  const auto check = check_coherence(f, c, 400.0, options);
  ASSERT_TRUE(check);
  EXPECT_DOUBLE_EQ(check->band_low_hz, 20.0);
  EXPECT_DOUBLE_EQ(check->band_high_hz, 275.0);
  EXPECT_DOUBLE_EQ(check->worst_low_hz, 150.0);
  EXPECT_DOUBLE_EQ(check->worst_high_hz, 190.0);
  EXPECT_NEAR(check->worst_mean, (41 * 0.5) / 41.0, 1e-12);
  acquire::CaptureSummary summary;
  summary.complete = true;
  for (int k = 0; k < 10; ++k) summary.hits.push_back({1.0 + k, 400, 5.0, true, false, false, ""});
  const GateResult gate = judge_impulse(summary, 10, check, options);
  EXPECT_FALSE(gate.passed);
  EXPECT_NE(all(gate).find("coherence below 0.8 between 150 and 190 Hz"), std::string::npos)
      << all(gate);
  EXPECT_NE(all(gate).find("hit harder, closer to the nut"), std::string::npos);
}

TEST(QualityGates, GoodImpulseTestPasses) {
  std::vector<double> f, c;
  coherence_with_dip(0, -1, 0, f, c);
  GateOptions options;
  const auto check = check_coherence(f, c, 250.0, options);
  ASSERT_TRUE(check);
  EXPECT_DOUBLE_EQ(check->band_high_hz, 250.0);  // limited by the FRF's range
  acquire::CaptureSummary summary;
  summary.complete = true;
  for (int k = 0; k < 6; ++k) summary.hits.push_back({1.0 + k, 400, 5.0, true, false, false, ""});
  summary.hits.push_back({9, 900, 5.0, false, true, false, "double hit (second pulse 3 ms)"});
  const GateResult gate = judge_impulse(summary, 7, check, options);
  EXPECT_TRUE(gate.passed) << all(gate);
  ASSERT_EQ(gate.notes.size(), 2u);
  EXPECT_NE(gate.notes[0].find("the hammer bounced"), std::string::npos);
}

TEST(QualityGates, TooFewAcceptedHitsFailWithTheReasonsAdvice) {
  acquire::CaptureSummary summary;
  summary.complete = true;
  summary.hits.push_back({1, 30, 5.0, false, false, false, "too weak (peak 30 N)"});
  summary.hits.push_back({3, 5000, 5.0, false, false, true, "overload (12 flat samples)"});
  summary.hits.push_back({5, 400, 5.0, true, false, false, ""});
  const GateResult gate = judge_impulse(summary, 10, std::nullopt, GateOptions{});
  EXPECT_FALSE(gate.passed);
  EXPECT_NE(all(gate).find("only 1 of 3 hits were accepted (5 needed)"), std::string::npos)
      << all(gate);
  EXPECT_NE(all(gate).find("hit harder"), std::string::npos);
  EXPECT_NE(all(gate).find("hit softer"), std::string::npos);
}

TEST(QualityGates, SweepGateNamesMissedPlateausLostBlocksAndInterruption) {
  acquire::CaptureSummary summary;
  summary.complete = true;
  summary.sample_rate_hz = 1000;
  summary.plateaus.push_back({+1, 10.0, 10.0, 0.2, 0.01, 800});
  summary.plateaus.push_back({-1, -20.0, 0.0, 0.0, 0.0, 3});
  GateResult gate = judge_sweep(summary, GateOptions{});
  EXPECT_FALSE(gate.passed);
  EXPECT_NE(all(gate).find("plateau at -20.00 rad/s was not held"), std::string::npos) << all(gate);
  summary.plateaus.pop_back();
  EXPECT_TRUE(judge_sweep(summary, GateOptions{}).passed);
  summary.lost_blocks = 4;
  summary.complete = false;
  summary.stop_reason = "interrupted by the user";
  gate = judge_sweep(summary, GateOptions{});
  EXPECT_NE(all(gate).find("4 scope blocks were lost"), std::string::npos);
  EXPECT_NE(all(gate).find("did not run to its end (interrupted by the user)"), std::string::npos);
}

TEST(QualityGates, BandwidthAgainstTheTargetUsesTheLowerFigure) {
  GateOptions options;
  EXPECT_TRUE(judge_bandwidth("X", 302, 300.0, options).passed);
  const GateResult low = judge_bandwidth("Y", 260, 231.0, options);
  EXPECT_FALSE(low.passed);
  EXPECT_NE(all(low).find("231 Hz on the measured FRF: below the 250 Hz target"), std::string::npos)
      << all(low);
  EXPECT_NE(all(low).find("Repeat the impulse test of Y"), std::string::npos);
}

TEST(QualityGates, HitAdviceCoversEveryRejectionReason) {
  for (const char* reason : {"overload", "double hit", "too weak", "pre-trigger too short",
                             "too close after the previous hit", "record too short after the hit",
                             "overlaps the next hit", "response not finite",
                             "axis reversed or stopped during the hit"}) {
    EXPECT_NE(hit_advice(reason), "hit again") << reason;
  }
}

TEST(QualityGates, OptionsAreValidated) {
  GateOptions o;
  o.coherence_threshold = 1.5;
  EXPECT_THROW(o.validate(), InputError);
}

}  // namespace
}  // namespace drivecal::wizard
