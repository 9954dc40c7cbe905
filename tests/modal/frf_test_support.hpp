#pragma once
// Analytic test FRFs for the modal fit, built independently of drivecal::modal's model code:
// a rational G(s) = K Π(s − z_i) / Π(s − p_i) given by its zeros and poles, its modal form by
// partial fractions (the ground truth), and a generator of FrfData with a measured-like noise and
// coherence model.

#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include "drivecal/frf/frf_data.hpp"
#include "drivecal/modal/modal_model.hpp"

namespace drivecal::modal::test {

// A rational transfer function by zeros and poles (conjugates added for complex ones), gain K
// chosen for a given G(0).
class PoleZeroSystem {
 public:
  // A pole pair of natural frequency f and damping ζ < 1, a real pole at −2πf.
  void add_pole_pair(double frequency_hz, double damping_ratio);
  void add_real_pole(double frequency_hz);
  void add_zero_pair(double frequency_hz, double damping_ratio);
  void add_real_zero(double frequency_hz);  // zero at −2πf
  void set_static_gain(double g0);          // K such that G(0) = g0

  std::complex<double> evaluate_s(std::complex<double> s) const;
  // Partial fractions: pairs with ζ < max_mode_damping into modes, the other pairs into
  // damped_pairs, real poles into real_poles; D = lim G(s→∞) (0 unless as many zeros as poles).
  ModalModel to_modal(double max_mode_damping = 0.3) const;

 private:
  double gain_ = 1.0;
  std::vector<std::complex<double>> zeros_, poles_;
};

struct NoiseModel {
  double output_noise_psd = 0;   // S_nn; 0: noise-free, γ² = 1
  double input_corner_hz = 300;  // S_xx(f) = 1/(1 + (f/f_c)⁴), the hammer's roll-off
  std::size_t averages = 10;
  std::uint64_t seed = 1;
};

// FrfData on the lines f_min, f_min + Δf, …, ≤ f_max of G(j2πf + 1/τ) (the exponential window's
// shift; τ = 0: none) with H1 = G + e, e complex normal of variance S_nn/(n S_xx), and
// γ² = |G|² S_xx / (|G|² S_xx + S_nn). h2 = H1/γ².
frf::FrfData make_frf(const std::function<std::complex<double>(std::complex<double>)>& g,
                      double f_min_hz, double f_max_hz, double df_hz, const NoiseModel& noise = {},
                      double window_tau_s = 0);

// The seed paper's X axis in miniature (../shared/seed-paper.txt): modes 40, 64, 175 Hz (ζ 6–8 %)
// with anti-resonances between them, a weak 4th mode at 110 Hz, a servo part (a heavily damped
// pair at 22 Hz and a real pole at 60 Hz), G(0) = 1.
PoleZeroSystem seed_paper_system();

// The mode of `model` nearest to `frequency_hz` (nullptr: the model has none).
const Mode* nearest_mode(const ModalModel& model, double frequency_hz);

}  // namespace drivecal::modal::test
