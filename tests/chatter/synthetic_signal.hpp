#pragma once
// Synthetic milling signals for the detector tests: tooth-passing harmonics k·N·n and weaker
// spindle harmonics k·n (runout) with fixed random phases, white noise, and optionally a
// non-harmonic (chatter) component whose amplitude grows exponentially from onset to a cap.

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace drivecal::chatter::testing {

struct SyntheticCut {
  double sample_rate_hz = 10000.0;
  double rpm = 1000.0;
  int flutes = 2;
  int tooth_harmonics = 40;        // orders 1 … this
  double tooth_amplitude = 100.0;  // order k has tooth_amplitude / k
  double spindle_amplitude = 5.0;  // runout: order k of the spindle has this / k
  double noise_std = 1.0;
  double chatter_hz = 0.0;  // 0: none
  double chatter_onset_s = 1e9;
  double chatter_end_s = 1e9;
  double chatter_initial = 0.01;      // amplitude at onset
  double chatter_growth_per_s = 8.0;  // σ of a·e^{σ(t − onset)}
  double chatter_cap = 10.0;
  unsigned seed = 7;
};

class SyntheticSignal {
 public:
  explicit SyntheticSignal(const SyntheticCut& cut) : cut_(cut), rng_(cut.seed), noise_(0.0, 1.0) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
    const int spindle_orders = cut.tooth_harmonics * cut.flutes;
    for (int k = 1; k <= spindle_orders; ++k) phases_.push_back(phase(rng_));
  }
  double spindle_rad_per_s() const { return cut_.rpm * 2.0 * std::numbers::pi / 60.0; }
  // Sample i (t = i / fs).
  double at(long i) {
    const double t = static_cast<double>(i) / cut_.sample_rate_hz;
    const double fs_hz = cut_.rpm / 60.0;
    double x = 0.0;
    const int orders = static_cast<int>(phases_.size());
    for (int k = 1; k <= orders; ++k) {
      const double arg = 2.0 * std::numbers::pi * k * fs_hz * t + phases_[k - 1];
      if (k % cut_.flutes == 0) {
        x += cut_.tooth_amplitude / (k / cut_.flutes) * std::cos(arg);
      } else {
        x += cut_.spindle_amplitude / k * std::cos(arg);
      }
    }
    x += cut_.noise_std * noise_(rng_);
    if (cut_.chatter_hz > 0.0 && t >= cut_.chatter_onset_s && t < cut_.chatter_end_s) {
      const double a = std::min(
          cut_.chatter_cap,
          cut_.chatter_initial * std::exp(cut_.chatter_growth_per_s * (t - cut_.chatter_onset_s)));
      x += a * std::sin(2.0 * std::numbers::pi * cut_.chatter_hz * t);
    }
    return x;
  }
  // Time at which the chatter amplitude first reaches `level`.
  double chatter_reaches_s(double level) const {
    return cut_.chatter_onset_s +
           std::log(level / cut_.chatter_initial) / cut_.chatter_growth_per_s;
  }

 private:
  SyntheticCut cut_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::vector<double> phases_;
};

}  // namespace drivecal::chatter::testing
