// ChatterDetector on synthetic milling signals (synthetic_signal.hpp): harmonics and noise give
// no event; a growing non-harmonic line is found at its frequency within a bounded delay; the
// event ends after it; mode bands, the judge flag and speed changes gate the decision.

#include "drivecal/chatter/chatter_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "synthetic_signal.hpp"

namespace drivecal::chatter {
namespace {

using testing::SyntheticCut;
using testing::SyntheticSignal;

struct Outcome {
  std::vector<ChatterEvent> events;  // finished (or still ongoing at the end)
  double max_indicator_judged = 0.0;
  int windows = 0;
};

Outcome run(const SyntheticCut& cut, const ChatterDetectorOptions& o, double duration_s,
            double judge_from_s = 0.0) {
  SyntheticSignal signal(cut);
  ChatterDetector det(o);
  Outcome out;
  const long n = static_cast<long>(duration_s * cut.sample_rate_hz);
  for (long i = 0; i < n; ++i) {
    ChatterSample s;
    s.t_s = static_cast<double>(i) / cut.sample_rate_hz;
    s.value[0] = signal.at(i);
    s.spindle_speed_rad_per_s = signal.spindle_rad_per_s();
    s.flutes = cut.flutes;
    s.judge = s.t_s >= judge_from_s;
    if (det.push(s)) {
      ++out.windows;
      if (det.last_window().judged) {
        out.max_indicator_judged = std::max(out.max_indicator_judged, det.last_window().indicator);
      }
    }
    if (det.event_ended()) out.events.push_back(det.event());
  }
  if (det.in_chatter()) out.events.push_back(det.event());
  return out;
}

ChatterDetectorOptions options() {
  ChatterDetectorOptions o;  // the defaults: N_w = 4096 (0.41 s, 2.44 Hz bins), hop 25 ms
  o.band_low_hz = 200.0;
  o.band_high_hz = 2000.0;
  return o;
}

TEST(ChatterDetector, HarmonicsAndNoiseGiveNoEvent) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    for (const int flutes : {2, 3, 4}) {
      SyntheticCut cut;
      cut.seed = seed;
      cut.flutes = flutes;
      const Outcome out = run(cut, options(), 10.0);
      EXPECT_GT(out.windows, 300);
      EXPECT_TRUE(out.events.empty())
          << "seed " << seed << " flutes " << flutes << " at " << out.events.front().start_t_s
          << " s, f " << out.events.front().dominant_frequency_hz;
      EXPECT_LT(out.max_indicator_judged, 0.5) << "seed " << seed << " flutes " << flutes;
    }
  }
}

TEST(ChatterDetector, NoiseAloneInAirGivesNoEvent) {
  SyntheticCut cut;
  cut.tooth_amplitude = 0.0;
  cut.spindle_amplitude = 0.0;
  const Outcome out = run(cut, options(), 10.0);
  EXPECT_TRUE(out.events.empty());
  EXPECT_LT(out.max_indicator_judged, 0.6);
}

TEST(ChatterDetector, FindsAGrowingNonHarmonicLineAtItsFrequencyWithinABoundedDelay) {
  SyntheticCut cut;
  // Between the tooth harmonics 22·33.3 = 733 and 23·33.3 = 767 Hz, 7 Hz above the spindle
  // harmonic 45·16.7 = 750 Hz.
  cut.chatter_hz = 757.0;
  cut.chatter_onset_s = 2.0;
  cut.chatter_end_s = 4.0;
  const ChatterDetectorOptions o = options();
  const Outcome out = run(cut, o, 6.0);
  ASSERT_EQ(out.events.size(), 1u);
  const ChatterEvent& e = out.events.front();
  EXPECT_NEAR(e.dominant_frequency_hz, cut.chatter_hz, 0.5 * o.bin_hz());
  // Bounded delay: confirmed at most one window length plus the confirming hops after the line
  // reaches the level of the threshold (forced_ratio_on × the forced power within
  // forced_band_ratio of it; the noise term is far smaller), and never before onset.
  double forced_power = 0.0;
  const double f_tooth = cut.rpm / 60.0 * cut.flutes;
  for (int k = 1; k <= cut.tooth_harmonics; ++k) {
    const double f = k * f_tooth;
    if (f >= cut.chatter_hz / o.forced_band_ratio && f <= cut.chatter_hz * o.forced_band_ratio) {
      forced_power += 0.5 * std::pow(cut.tooth_amplitude / k, 2);
    }
  }
  const double threshold_amplitude = std::sqrt(2.0 * o.forced_ratio_on * forced_power);
  SyntheticSignal signal(cut);
  const double visible_s = signal.chatter_reaches_s(threshold_amplitude);
  ASSERT_LT(threshold_amplitude, cut.chatter_cap);
  ASSERT_GT(visible_s, cut.chatter_onset_s);
  const double window_s = o.window_samples / o.sample_rate_hz;
  const double hops_s = o.confirm_windows * o.hop_samples / o.sample_rate_hz;
  EXPECT_GT(e.detected_t_s, cut.chatter_onset_s);
  EXPECT_LT(e.detected_t_s, visible_s + window_s + hops_s)
      << "visible at " << visible_s << " s, detected " << e.detected_t_s << " s";
  EXPECT_GT(e.start_t_s, cut.chatter_onset_s - 0.5 * window_s);
  // Ends within a window and the releasing hops after the line stops.
  EXPECT_FALSE(e.ongoing);
  EXPECT_GT(e.end_t_s, cut.chatter_end_s - 0.5 * window_s);
  EXPECT_LT(e.end_t_s, cut.chatter_end_s + 0.5 * window_s + hops_s);
  EXPECT_GT(e.peak_indicator, 3.0);
}

// 2000 rev/min, four flutes: at 213.2 Hz the band [f/1.25, 1.25 f] holds only the weak runout
// lines 6n and 7n, while the 2nd tooth harmonic (266.7 Hz, amplitude 50) lies just outside it.
// A steady line 1/200 of that harmonic's power is forced vibration (afc_steps.nc's raster line on
// virtual-tnc): no event. The same line at a third of the bracketing harmonics' power is found.
TEST(ChatterDetector, ALineWeakAgainstTheBracketingToothHarmonicsIsNoChatter) {
  for (const double amplitude : {3.5, 50.0}) {
    SCOPED_TRACE(amplitude);
    SyntheticCut cut;
    cut.flutes = 4;
    cut.rpm = 2000.0;
    cut.chatter_hz = 213.2;
    cut.chatter_onset_s = 0.0;
    cut.chatter_initial = amplitude;
    cut.chatter_cap = amplitude;
    cut.chatter_growth_per_s = 0.0;
    const Outcome out = run(cut, options(), 3.0);
    if (amplitude < 10.0) {
      EXPECT_TRUE(out.events.empty());
      EXPECT_LT(out.max_indicator_judged, 0.1);
    } else {
      ASSERT_EQ(out.events.size(), 1u);
      EXPECT_NEAR(out.events.front().dominant_frequency_hz, cut.chatter_hz, 1.0);
    }
  }
}

TEST(ChatterDetector, AChatterLineBetweenSpindleHarmonicsOfAFourFluteToolIsFound) {
  SyntheticCut cut;
  cut.flutes = 4;
  cut.rpm = 3000.0;  // n = 50 Hz, tooth 200 Hz
  cut.chatter_hz = 1127.0;
  cut.chatter_onset_s = 1.0;
  const Outcome out = run(cut, options(), 3.0);
  for (const auto& e : out.events) {
    std::printf("event %.3f-%.3f f %.1f ind %.2f\n", e.start_t_s, e.end_t_s,
                e.dominant_frequency_hz, e.peak_indicator);
  }
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_NEAR(out.events.front().dominant_frequency_hz, cut.chatter_hz, 2.0);
  EXPECT_TRUE(out.events.front().ongoing);
}

TEST(ChatterDetector, ModeBandsRestrictTheSearch) {
  SyntheticCut cut;
  cut.chatter_hz = 1510.0;
  cut.chatter_onset_s = 1.0;
  ChatterDetectorOptions o = options();
  o.mode_bands = {{650.0, 900.0}};
  EXPECT_TRUE(run(cut, o, 3.0).events.empty());
  o.mode_bands = {{650.0, 900.0}, {1400.0, 1600.0}};
  const Outcome out = run(cut, o, 3.0);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_NEAR(out.events.front().dominant_frequency_hz, cut.chatter_hz, 2.0);
}

TEST(ChatterDetector, UnjudgedSamplesStartNoEvent) {
  SyntheticCut cut;
  cut.chatter_hz = 757.0;
  cut.chatter_onset_s = 0.5;
  cut.chatter_end_s = 2.5;
  // Judged only from 3 s on: the chatter was over by then (plus one window).
  EXPECT_TRUE(run(cut, options(), 5.0, 3.0).events.empty());
  EXPECT_EQ(run(cut, options(), 5.0, 0.0).events.size(), 1u);
}

TEST(ChatterDetector, ASpindleSpeedChangeIsNotJudged) {
  // The harmonics of a speed ramp smear over many bins; such windows are not judged.
  ChatterDetector det(options());
  const double fs = 10000.0;
  double phase = 0.0;
  int judged_during_ramp = 0;
  for (long i = 0; i < 40000; ++i) {
    const double t = static_cast<double>(i) / fs;
    const double rpm = t < 1.5 ? 1000.0 : std::min(1500.0, 1000.0 + 1000.0 * (t - 1.5));
    const double omega = rpm * 2.0 * std::numbers::pi / 60.0;
    phase += omega / fs;
    double x = 0.0;
    for (int k = 1; k <= 40; ++k) x += 100.0 / k * std::cos(2.0 * k * phase);
    ChatterSample s;
    s.t_s = t;
    s.value[0] = x;
    s.spindle_speed_rad_per_s = omega;
    s.flutes = 2;
    if (det.push(s) && t > 1.8 && t < 2.0) judged_during_ramp += det.last_window().judged;
    EXPECT_FALSE(det.event_started()) << "at " << t << " s";
  }
  EXPECT_EQ(judged_during_ramp, 0);
}

TEST(ChatterDetector, AStepInTheForcedVibrationStartsNoEvent) {
  // Load steps (an engagement change, a breakage) leak beside the harmonics while the step lies
  // inside the window; the level gate leaves those windows unjudged.
  for (const double factor : {2.0, 0.3}) {
    SyntheticCut cut;
    SyntheticSignal signal(cut);
    ChatterDetector det(options());
    int unjudged = 0;
    for (long i = 0; i < 40000; ++i) {
      ChatterSample s;
      s.t_s = i / 1e4;
      s.value[0] = (s.t_s < 2.0 ? 1.0 : factor) * signal.at(i);
      s.spindle_speed_rad_per_s = signal.spindle_rad_per_s();
      s.flutes = 2;
      if (det.push(s)) unjudged += !det.last_window().judged;
      EXPECT_FALSE(det.event_started()) << "factor " << factor << " at " << s.t_s << " s";
    }
    EXPECT_GT(unjudged, 5) << "factor " << factor;  // the windows around the step
  }
}

TEST(ChatterDetector, SumsThePowerOfSeveralChannels) {
  // The line in channel 1 only, channel 0 carries the forced signal: still found.
  SyntheticCut forced;
  SyntheticCut line = forced;
  line.seed = 11;
  line.chatter_hz = 815.0;
  line.chatter_onset_s = 1.0;
  SyntheticSignal a(forced);
  SyntheticSignal b(line);
  ChatterDetectorOptions o = options();
  o.channels = 2;
  ChatterDetector det(o);
  bool found = false;
  for (long i = 0; i < 30000; ++i) {
    ChatterSample s;
    s.t_s = static_cast<double>(i) / 1e4;
    s.value[0] = a.at(i);
    s.value[1] = b.at(i);
    s.spindle_speed_rad_per_s = a.spindle_rad_per_s();
    s.flutes = 2;
    det.push(s);
    if (det.event_started()) {
      found = true;
      EXPECT_GT(s.t_s, 1.0);
      EXPECT_NEAR(det.event().dominant_frequency_hz, 815.0, 2.0);
    }
  }
  EXPECT_TRUE(found);
}

TEST(ChatterDetector, PowerSpectrumIsParsevalScaled) {
  ChatterDetectorOptions o = options();
  ChatterDetector det(o);
  const double amplitude = 3.0;
  for (long i = 0; i < o.window_samples; ++i) {
    ChatterSample s;
    s.t_s = i / o.sample_rate_hz;
    s.value[0] = amplitude * std::sin(2.0 * std::numbers::pi * 1234.5 * s.t_s);
    det.push(s);
  }
  double total = 0.0;
  for (double p : det.power_spectrum()) total += p;
  EXPECT_NEAR(total, amplitude * amplitude / 2.0, 0.01 * amplitude * amplitude / 2.0);
  EXPECT_NEAR(det.last_window().dominant_frequency_hz, 1234.5, 0.1 * o.bin_hz());
  // The line's power from its peak bin (Hann kernel correction) is the sinusoid's A²/2.
  EXPECT_NEAR(det.last_window().chatter_power, amplitude * amplitude / 2.0,
              0.03 * amplitude * amplitude / 2.0);
}

TEST(ChatterDetector, ResetForgetsTheHistory) {
  SyntheticCut cut;
  cut.chatter_hz = 757.0;
  cut.chatter_onset_s = 0.0;
  cut.chatter_initial = 5.0;
  SyntheticSignal signal(cut);
  ChatterDetector det(options());
  for (long i = 0; i < 15000; ++i) {
    ChatterSample s;
    s.t_s = i / 1e4;
    s.value[0] = signal.at(i);
    s.spindle_speed_rad_per_s = signal.spindle_rad_per_s();
    s.flutes = 2;
    det.push(s);
  }
  ASSERT_TRUE(det.in_chatter());
  det.reset();
  EXPECT_FALSE(det.in_chatter());
  EXPECT_EQ(det.events(), 0);
  ChatterSample s;
  for (long i = 0; i < 100; ++i) EXPECT_FALSE(det.push(s));  // the window refills first
}

}  // namespace
}  // namespace drivecal::chatter
