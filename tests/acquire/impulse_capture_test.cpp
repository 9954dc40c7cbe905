// End to end: `run_capture` of impulse runs against a local virtual-tnc (started by the job, on a
// clock four times faster than real time). On a traverse the hits land on the constant feed only
// and the FRF of the record matches the simulated drive's analytic FRF; at standstill the old
// rhythm still works, and the FRF shows why it is not the default.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <thread>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "virtual_tnc_process.hpp"

namespace drivecal::acquire {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRealtimeFactor = "4";

class ImpulseCapture : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("DRIVECAL_VIRTUAL_TNC", VIRTUAL_TNC_EXECUTABLE, 1);
    dir_ = fs::path(DRIVECAL_BINARY_DIR) / "acquire" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    target_.local_arguments = {"--realtime-factor", kRealtimeFactor};
    job_.kind = capture::RunKind::kImpulse;
    job_.axis = "X";
    job_.output_file = (dir_ / "x.h5").string();
  }

  fs::path dir_;
  ControlTarget target_;
  CaptureJob job_;
};

double mean(const std::vector<double>& v, std::size_t begin, std::size_t end) {
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += v[i];
  return sum / static_cast<double>(end - begin);
}

// |H1| against |G| of the simulated drive over [f_lo, f_hi]. The random error of |H1| over n
// averages is ε = √(1 − γ²)/(|γ|·√(2n)) (Bendat & Piersol): a line agrees when it is within
// 10 % + 3ε; on the lines with γ² ≥ 0.9 the error itself is small.
struct Agreement {
  std::size_t lines = 0;
  double fraction_agreeing = 0.0;  // within 10 % + 3ε
  std::size_t coherent_lines = 0;  // γ² ≥ 0.9
  double coherent_within_10_percent = 0.0;
  double coherent_median_error = 1.0;
};

Agreement against_truth(const frf::FrfData& frf, double f_lo, double f_hi) {
  const sim::MachineDefinition truth = sim::default_machine();
  Agreement a;
  std::size_t agreeing = 0, within = 0;
  std::vector<double> errors;
  for (std::size_t k = 0; k < frf.frequency_hz.size(); ++k) {
    const double f = frf.frequency_hz[k];
    if (f < f_lo || f > f_hi) continue;
    const double g = std::abs(sim::disturbance_frf(truth, 0, f));
    const double e = std::abs(std::abs(frf.h1[k]) - g) / g;
    const double g2 = std::max(frf.coherence[k], 1e-6);
    const double eps = std::sqrt((1.0 - g2) / (g2 * 2.0 * static_cast<double>(frf.averages)));
    ++a.lines;
    agreeing += e <= 0.1 + 3.0 * eps ? 1 : 0;
    if (g2 < 0.9) continue;
    errors.push_back(e);
    within += e <= 0.1 ? 1 : 0;
  }
  if (a.lines == 0) return a;
  a.fraction_agreeing = static_cast<double>(agreeing) / static_cast<double>(a.lines);
  a.coherent_lines = errors.size();
  if (errors.empty()) return a;
  a.coherent_within_10_percent = static_cast<double>(within) / static_cast<double>(errors.size());
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  a.coherent_median_error = errors[errors.size() / 2];
  return a;
}

std::string truth_table(const frf::FrfData& frf) {
  const sim::MachineDefinition truth = sim::default_machine();
  std::ostringstream out;
  char line[160];
  for (double target : {5.0, 10.0, 20.0, 30.0, 40.0, 64.0, 100.0, 150.0, 175.0, 250.0}) {
    std::size_t k = 0;
    while (k + 1 < frf.frequency_hz.size() && frf.frequency_hz[k] < target) ++k;
    const double f = frf.frequency_hz[k];
    const double g = std::abs(sim::disturbance_frf(truth, 0, f));
    std::snprintf(line, sizeof line, "  f %7.2f Hz  |H1| %.4f  |G| %.4f  ratio %.3f  coh %.4f\n", f,
                  std::abs(frf.h1[k]), g, std::abs(frf.h1[k]) / g, frf.coherence[k]);
    out << line;
  }
  return out.str();
}

TEST_F(ImpulseCapture, OnATraverseEveryHitLandsOnTheConstantFeedAndTheFrfIsTheDrives) {
  job_.hits = 12;
  job_.hit_interval_s = 1.2;
  job_.impulse_tail_s = 1.5;                         // the whole window after the last hit
  ASSERT_EQ(job_.traverse_feed_mm_per_min, 1000.0);  // the default
  std::ostringstream log;
  const CaptureSummary summary = run_capture(target_, job_, log);
  ASSERT_TRUE(summary.complete) << summary.stop_reason << "\n" << log.str();
  EXPECT_NE(log.str().find("Traverse program TNC:\\nc_prog\\IMPULSEX.I"), std::string::npos)
      << log.str();
  EXPECT_NE(log.str().find("stopped TNC:\\nc_prog\\IMPULSEX.I"), std::string::npos) << log.str();
  EXPECT_EQ(summary.traverse_feed_mm_per_min, 1000.0);
  EXPECT_EQ(summary.hits_off_plateau, 0u) << log.str();
  EXPECT_EQ(summary.hits.size(), 12u) << log.str();

  const capture::Capture capture = capture::read_capture(job_.output_file);
  ASSERT_EQ(capture.runs.size(), 1u);
  const capture::Run& run = capture.runs[0];
  EXPECT_EQ(run.attributes.at("traverse_feed_mm_per_min"), capture::AttributeValue{1000.0});
  EXPECT_EQ(run.attributes.at("program"),
            capture::AttributeValue{std::string("TNC:\\nc_prog\\IMPULSEX.I")});
  ASSERT_TRUE(run.has_dataset(capture::kPosition));
  const auto& velocity = run.dataset(capture::kVelocity).values;
  const auto& position = run.dataset(capture::kPosition).values;
  const double fs = run.sample_rate_hz;
  const capture::AxisParameters& axis = capture.axes.at("X");
  const double omega = 2.0 * std::numbers::pi * 1000.0 / 60.0 / axis.screw_lead_mm;

  // Every hit on the plateau: 0.2 s before it within 3 % of the traverse speed, and for the
  // window after it (1.2 s) never reversing or slowing below half the speed, far from the ends.
  for (const HitSummary& hit : summary.hits) {
    const auto at = static_cast<std::size_t>(hit.t_s * fs);
    ASSERT_GT(at, static_cast<std::size_t>(0.2 * fs));
    ASSERT_LT(at + static_cast<std::size_t>(1.2 * fs), velocity.size()) << hit.t_s;
    const double before = mean(velocity, at - static_cast<std::size_t>(0.2 * fs), at);
    EXPECT_NEAR(std::abs(before), omega, 0.03 * omega) << "hit at " << hit.t_s << " s";
    const double sign = before > 0 ? 1.0 : -1.0;
    double slowest = HUGE_VAL;
    for (std::size_t i = at; i < at + static_cast<std::size_t>(1.2 * fs); i += 10) {
      slowest = std::min(slowest, sign * mean(velocity, i, i + 10));  // 1 ms means
    }
    EXPECT_GT(slowest, 0.5 * omega) << "hit at " << hit.t_s << " s";
    // Travel left before the reversal ahead (the program reverses at ±295 mm): the window's.
    const double ahead_mm = sign > 0 ? 295.0 - position[at] : position[at] + 295.0;
    EXPECT_GE(ahead_mm, 1.2 * 1000.0 / 60.0) << "hit at " << hit.t_s << " s, x " << position[at];
    ASSERT_TRUE(hit.pre_hit_velocity_rad_per_s);
    EXPECT_NEAR(*hit.pre_hit_velocity_rad_per_s, before, 0.03 * omega);
  }

  // The FRF over 1 s windows without exponential window (its pole shift would bias |H1| at the
  // 40 Hz mode by 20 %) against the analytic FRF of the simulated drive.
  frf::FrfOptions options;
  options.window_length_s = 1.0;
  options.exponential_final_value = 1.0;
  const frf::FrfResult r = frf::estimate_frf(run, axis, options);
  std::size_t motion_rejections = 0;
  for (const auto& h : r.hits) {
    motion_rejections += h.reason == frf::HitRejection::kMotionReversal ? 1 : 0;
    EXPECT_FALSE(h.at_standstill) << h.describe();
  }
  EXPECT_EQ(motion_rejections, 0u) << r.brief_report();
  EXPECT_EQ(r.hits.size(), 12u) << r.brief_report();
  EXPECT_GE(r.frf.averages, 10u) << r.brief_report();  // a random double hit or overload aside
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("standstill"), std::string::npos) << w;
  const Agreement a = against_truth(r.frf, 5.0, 150.0);
  std::cout << r.brief_report() << truth_table(r.frf) << "5-150 Hz: " << a.lines << " lines, "
            << 100.0 * a.fraction_agreeing << " % within 10 % + 3ε; " << a.coherent_lines
            << " with γ² ≥ 0.9, " << 100.0 * a.coherent_within_10_percent
            << " % of them within 10 %, median error " << 100.0 * a.coherent_median_error << " %\n";
  EXPECT_GE(a.lines, 200u);
  EXPECT_GE(a.fraction_agreeing, 0.95);
  EXPECT_GE(a.coherent_lines, 100u);
  EXPECT_GE(a.coherent_within_10_percent, 0.85);
  EXPECT_LT(a.coherent_median_error, 0.05);
  if (HasFailure()) std::cout << log.str();
}

TEST_F(ImpulseCapture, AtStandstillTheHitsComeInTheOperatorsRhythmAndAreFlagged) {
  job_.hits = 4;
  job_.hit_interval_s = 1.0;
  job_.impulse_tail_s = 1.0;
  job_.traverse_feed_mm_per_min = 0.0;
  std::ostringstream log;
  const CaptureSummary summary = run_capture(target_, job_, log);
  ASSERT_TRUE(summary.complete) << summary.stop_reason << "\n" << log.str();
  EXPECT_EQ(log.str().find("Traverse program"), std::string::npos) << log.str();
  EXPECT_EQ(summary.hits.size(), 4u) << log.str();
  const capture::Capture capture = capture::read_capture(job_.output_file);
  const capture::Run& run = capture.runs[0];
  EXPECT_EQ(run.attributes.at("traverse_feed_mm_per_min"), capture::AttributeValue{0.0});
  EXPECT_EQ(run.attributes.count("program"), 0u);
  for (const HitSummary& hit : summary.hits) {
    ASSERT_TRUE(hit.pre_hit_velocity_rad_per_s);
    EXPECT_LT(std::abs(*hit.pre_hit_velocity_rad_per_s), 0.05);
  }
  frf::FrfOptions options;
  options.exponential_final_value = 1.0;
  const frf::FrfResult r = frf::estimate_frf(run, capture.axes.at("X"), options);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("hits at standstill") != w.npos;
  EXPECT_TRUE(warned) << r.brief_report();
  for (const auto& h : r.hits) {
    if (h.accepted) {
      EXPECT_TRUE(h.at_standstill);
    }
  }
  // Pre-sliding friction carries much of the blow: |H1| far below the drive's FRF under 100 Hz.
  const sim::MachineDefinition truth = sim::default_machine();
  std::vector<double> ratios;
  for (std::size_t k = 0; k < r.frf.frequency_hz.size(); ++k) {
    const double f = r.frf.frequency_hz[k];
    if (f < 5.0 || f > 100.0) continue;
    ratios.push_back(std::abs(r.frf.h1[k]) / std::abs(sim::disturbance_frf(truth, 0, f)));
  }
  ASSERT_FALSE(ratios.empty());
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double median_ratio = ratios[ratios.size() / 2];
  std::cout << truth_table(r.frf) << "standstill, 5-100 Hz: median |H1|/|G| " << median_ratio
            << "\n";
  EXPECT_LT(median_ratio, 0.5);
  if (HasFailure()) std::cout << log.str();
}

TEST_F(ImpulseCapture, APersonAtTheMachineIsToldWhereToHitAndHitsNearAReversalDoNotCount) {
  // A control without simulated operator: virtual-tnc started by the test, which plays the person
  // at the machine (starts the program, hits every 0.7 s without looking). A short travel (±25 mm
  // between the reversals, 3 s per pass) puts some of those hits close to a reversal.
  drivecal::testing::VirtualTncOptions tnc_options;
  tnc_options.extra_args = {"--realtime-factor", kRealtimeFactor};
  tnc_options.stderr_path = dir_ / "virtual-tnc.log";
  drivecal::testing::VirtualTncProcess tnc(tnc_options);
  target_.host = tnc.host();
  target_.port = tnc.lsv2_port();
  job_.hits = 5;
  job_.hit_interval_s = 0.7;
  job_.impulse_tail_s = 1.5;
  job_.travel_min_mm = -30.0;
  job_.travel_max_mm = 30.0;
  std::ostringstream log;
  CaptureSummary summary;
  std::string failure;
  std::thread capture([&] {
    try {
      summary = run_capture(target_, job_, log);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  });
  // The person: waits for the program to be there, starts it and hits.
  std::string reply;
  for (int attempt = 0; attempt < 200; ++attempt) {
    reply = tnc.operator_command("select TNC:\\nc_prog\\IMPULSEX.I");
    if (reply.rfind("ok", 0) == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(reply.rfind("ok", 0), 0u) << reply;
  EXPECT_EQ(tnc.operator_command("start").rfind("ok", 0), 0u);
  EXPECT_EQ(tnc.operator_command("hammer X count=30 interval_s=0.7").rfind("ok", 0), 0u);
  capture.join();
  ASSERT_TRUE(failure.empty()) << failure << "\n" << log.str();
  ASSERT_TRUE(summary.complete) << summary.stop_reason << "\n" << log.str();
  EXPECT_FALSE(summary.local_control);
  EXPECT_NE(log.str().find("hit the table while it traverses at constant feed, not near the "
                           "reversals; hits near a reversal are rejected automatically"),
            std::string::npos)
      << log.str();
  EXPECT_NE(log.str().find("not counted, hit again"), std::string::npos) << log.str();
  EXPECT_GE(summary.hits_off_plateau, 1u) << log.str();
  EXPECT_GE(summary.hits.size(), 5u + summary.hits_off_plateau) << log.str();

  // The FRF estimation throws out what the capture did not count where the window holds the
  // reversal, and keeps the hits on the constant feed.
  const capture::Capture capture_file = capture::read_capture(job_.output_file);
  const frf::FrfResult r =
      frf::estimate_frf(capture_file.runs[0], capture_file.axes.at("X"), frf::FrfOptions{});
  std::size_t reversals = 0;
  for (const auto& h : r.hits) {
    reversals += h.reason == frf::HitRejection::kMotionReversal ? 1 : 0;
  }
  EXPECT_GE(reversals, 1u) << r.brief_report();
  EXPECT_GE(r.frf.averages, 3u) << r.brief_report();
  if (HasFailure()) std::cout << log.str() << r.brief_report();
}

}  // namespace
}  // namespace drivecal::acquire
