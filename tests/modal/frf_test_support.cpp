#include "frf_test_support.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace drivecal::modal::test {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::complex<double> upper_root(double frequency_hz, double damping_ratio) {
  const double w = kTwoPi * frequency_hz;
  return {-damping_ratio * w, w * std::sqrt(1.0 - damping_ratio * damping_ratio)};
}
}  // namespace

const Mode* nearest_mode(const ModalModel& model, double frequency_hz) {
  const Mode* best = nullptr;
  for (const Mode& m : model.modes) {
    if (best == nullptr ||
        std::abs(m.frequency_hz - frequency_hz) < std::abs(best->frequency_hz - frequency_hz)) {
      best = &m;
    }
  }
  return best;
}

void PoleZeroSystem::add_pole_pair(double frequency_hz, double damping_ratio) {
  const std::complex<double> p = upper_root(frequency_hz, damping_ratio);
  poles_.push_back(p);
  poles_.push_back(std::conj(p));
}
void PoleZeroSystem::add_real_pole(double frequency_hz) {
  poles_.push_back(-kTwoPi * frequency_hz);
}
void PoleZeroSystem::add_zero_pair(double frequency_hz, double damping_ratio) {
  const std::complex<double> z = upper_root(frequency_hz, damping_ratio);
  zeros_.push_back(z);
  zeros_.push_back(std::conj(z));
}
void PoleZeroSystem::add_real_zero(double frequency_hz) {
  zeros_.push_back(-kTwoPi * frequency_hz);
}

void PoleZeroSystem::set_static_gain(double g0) {
  gain_ = 1.0;
  gain_ = g0 / evaluate_s(0.0).real();
}

std::complex<double> PoleZeroSystem::evaluate_s(std::complex<double> s) const {
  std::complex<double> g = gain_;
  for (const auto& z : zeros_) g *= s - z;
  for (const auto& p : poles_) g /= s - p;
  return g;
}

ModalModel PoleZeroSystem::to_modal(double max_mode_damping) const {
  ModalModel model;
  // R_i = K Π(p_i − z) / Π_{j≠i}(p_i − p_j).
  for (std::size_t i = 0; i < poles_.size(); ++i) {
    const std::complex<double> p = poles_[i];
    if (p.imag() < 0) continue;
    std::complex<double> r = gain_;
    for (const auto& z : zeros_) r *= p - z;
    for (std::size_t j = 0; j < poles_.size(); ++j) {
      if (j != i) r /= p - poles_[j];
    }
    if (p.imag() == 0) {
      model.real_poles.push_back({-p.real() / kTwoPi, r.real()});
      continue;
    }
    // R/(s − p) + R*/(s − p*) = (2 Re R · s − 2 Re(R p*)) / (s² − 2 Re p · s + |p|²).
    Mode m;
    m.frequency_hz = std::abs(p) / kTwoPi;
    m.damping_ratio = -p.real() / std::abs(p);
    m.residue = -2.0 * (r * std::conj(p)).real();
    m.residue_s = 2.0 * r.real();
    (m.damping_ratio < max_mode_damping ? model.modes : model.damped_pairs).push_back(m);
  }
  model.direct_term = zeros_.size() == poles_.size() ? gain_ : 0.0;
  return model;
}

frf::FrfData make_frf(const std::function<std::complex<double>(std::complex<double>)>& g,
                      double f_min_hz, double f_max_hz, double df_hz, const NoiseModel& noise,
                      double window_tau_s) {
  frf::FrfData data;
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double shift = window_tau_s > 0 ? 1.0 / window_tau_s : 0.0;
  for (double f = f_min_hz; f <= f_max_hz + 1e-9; f += df_hz) {
    const std::complex<double> h = g(std::complex<double>(shift, kTwoPi * f));
    double coherence = 1.0;
    std::complex<double> e = 0.0;
    if (noise.output_noise_psd > 0) {
      const double sxx = 1.0 / (1.0 + std::pow(f / noise.input_corner_hz, 4));
      const double variance = noise.output_noise_psd / (static_cast<double>(noise.averages) * sxx);
      e = std::complex<double>(normal(rng), normal(rng)) * std::sqrt(variance / 2.0);
      coherence = std::norm(h) * sxx / (std::norm(h) * sxx + noise.output_noise_psd);
    }
    data.frequency_hz.push_back(f);
    data.h1.push_back(h + e);
    data.h2.push_back((h + e) / coherence);
    data.coherence.push_back(coherence);
  }
  data.exponential_window_tau_s = window_tau_s;
  data.averages = noise.averages;
  data.output_noise_psd = noise.output_noise_psd;
  return data;
}

PoleZeroSystem seed_paper_system() {
  PoleZeroSystem g;
  g.add_pole_pair(22.0, 0.95);  // servo
  g.add_real_pole(60.0);        // servo
  g.add_pole_pair(40.0, 0.06);
  g.add_pole_pair(64.0, 0.065);
  g.add_pole_pair(110.0, 0.04);  // weak: the zero pair at 109 Hz nearly cancels it
  g.add_pole_pair(175.0, 0.08);
  g.add_zero_pair(50.0, 0.03);  // anti-resonance between 40 and 64 Hz
  g.add_zero_pair(109.0, 0.04);
  g.add_zero_pair(60.0, 0.3);
  g.add_real_zero(25.0);
  g.add_real_zero(35.0);
  g.add_real_zero(100.0);
  g.set_static_gain(1.0);
  return g;
}

}  // namespace drivecal::modal::test
