#include "term_model.hpp"

#include <algorithm>
#include <numbers>

namespace drivecal::modal::detail {

namespace {
// 1/z without the C99 Annex G special-value handling of std::complex division (z is never 0 or
// infinite here: every denominator has a positive real part or a non-zero imaginary part).
inline std::complex<double> reciprocal(std::complex<double> z) {
  const double n = z.real() * z.real() + z.imag() * z.imag();
  return {z.real() / n, -z.imag() / n};
}
}  // namespace

std::complex<double> evaluate_terms(const Layout& layout, const double* x, double sigma,
                                    double omega, double static_gain,
                                    std::complex<double>* jacobian) {
  const std::complex<double> s(sigma, omega);
  const double d_eliminated = layout.free_direct_term ? 0.0 : -1.0;
  std::complex<double> g = 0.0;
  double sum_static = 0;
  for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
    const std::size_t o = layout.pair_offset(k);
    const double w = x[o], zeta = x[o + 1], a = x[o + 2], b = x[o + 3];
    const std::complex<double> sn = s * (1.0 / w);
    const std::complex<double> q = sn * sn + 2.0 * zeta * sn + 1.0;
    const std::complex<double> n = a + b * sn;
    const std::complex<double> inv_q = reciprocal(q);
    const std::complex<double> t = n * inv_q;
    g += t;
    sum_static += a;
    if (jacobian != nullptr) {
      const std::complex<double> d_sn = (b - t * (2.0 * sn + 2.0 * zeta)) * inv_q;
      jacobian[o] = -(sn * (1.0 / w)) * d_sn;
      jacobian[o + 1] = -2.0 * sn * t * inv_q;
      jacobian[o + 2] = inv_q + d_eliminated;
      jacobian[o + 3] = sn * inv_q;
    }
  }
  for (std::size_t j = 0; j < layout.reals; ++j) {
    const std::size_t o = layout.real_offset(j);
    const double p = x[o], c = x[o + 1];
    const std::complex<double> inv = reciprocal(1.0 + s * (1.0 / p));
    g += c * inv;
    sum_static += c;
    if (jacobian != nullptr) {
      jacobian[o] = c * (s * (1.0 / (p * p))) * inv * inv;
      jacobian[o + 1] = inv + d_eliminated;
    }
  }
  if (layout.free_direct_term) {
    g += x[layout.direct_offset()];
    if (jacobian != nullptr) jacobian[layout.direct_offset()] = 1.0;
  } else {
    g += static_gain - sum_static;
  }
  return g;
}

std::vector<PriorRow> prior_rows(const Layout& layout, double lambda, double lambda_direct,
                                 double static_gain) {
  std::vector<PriorRow> rows;
  if (!(lambda > 0)) return rows;
  const auto single = [&](std::size_t i, double weight) { rows.push_back({{{i, weight}}, 0.0}); };
  for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
    single(layout.pair_offset(k) + 2, lambda);
    single(layout.pair_offset(k) + 3, lambda);
  }
  for (std::size_t j = 0; j < layout.reals; ++j) single(layout.real_offset(j) + 1, lambda);
  if (layout.free_direct_term) {
    single(layout.direct_offset(), lambda_direct);
  } else {
    PriorRow d;
    for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
      d.terms.push_back({layout.pair_offset(k) + 2, -lambda_direct});
    }
    for (std::size_t j = 0; j < layout.reals; ++j) {
      d.terms.push_back({layout.real_offset(j) + 1, -lambda_direct});
    }
    d.target = -lambda_direct * static_gain;
    rows.push_back(std::move(d));
  }
  return rows;
}

double damped_pair_min_frequency_hz(const WeightedFrf& data, const RefinementOptions& options,
                                    double max_mode_damping) {
  const double zeta_min = std::min(options.min_pair_damping, max_mode_damping);
  return std::max(data.band_min_hz / options.term_band_factor_low,
                  data.window_decay_rate_per_s / (zeta_min * 2.0 * std::numbers::pi));
}

Layout layout_of(const ModalModel& model, bool free_direct_term) {
  Layout layout;
  layout.modes = model.modes.size();
  layout.pairs = model.damped_pairs.size();
  layout.reals = model.real_poles.size();
  layout.free_direct_term = free_direct_term;
  return layout;
}

std::vector<double> to_parameters(const ModalModel& model, const Layout& layout) {
  std::vector<double> x(layout.size(), 0.0);
  const auto put_pair = [&](std::size_t k, const Mode& m) {
    const double w = m.omega_rad_per_s();
    double* q = x.data() + layout.pair_offset(k);
    q[0] = w;
    q[1] = m.damping_ratio;
    q[2] = m.residue / (w * w);
    q[3] = m.residue_s / w;
  };
  for (std::size_t k = 0; k < layout.modes; ++k) put_pair(k, model.modes[k]);
  for (std::size_t k = 0; k < layout.pairs; ++k) put_pair(layout.modes + k, model.damped_pairs[k]);
  for (std::size_t j = 0; j < layout.reals; ++j) {
    const double p = model.real_poles[j].rate_rad_per_s();
    x[layout.real_offset(j)] = p;
    x[layout.real_offset(j) + 1] = model.real_poles[j].residue / p;
  }
  if (layout.free_direct_term) x[layout.direct_offset()] = model.direct_term;
  return x;
}

ModalModel from_parameters(const std::vector<double>& x, const Layout& layout, double static_gain) {
  ModalModel model;
  double sum_static = 0;
  const auto get_pair = [&](std::size_t k) {
    const double* q = x.data() + layout.pair_offset(k);
    Mode m;
    m.frequency_hz = q[0] / (2.0 * std::numbers::pi);
    m.damping_ratio = q[1];
    m.residue = q[2] * q[0] * q[0];
    m.residue_s = q[3] * q[0];
    sum_static += q[2];
    return m;
  };
  for (std::size_t k = 0; k < layout.modes; ++k) model.modes.push_back(get_pair(k));
  for (std::size_t k = 0; k < layout.pairs; ++k) {
    model.damped_pairs.push_back(get_pair(layout.modes + k));
  }
  for (std::size_t j = 0; j < layout.reals; ++j) {
    const double p = x[layout.real_offset(j)];
    const double c = x[layout.real_offset(j) + 1];
    model.real_poles.push_back(RealPole{p / (2.0 * std::numbers::pi), c * p});
    sum_static += c;
  }
  model.direct_term =
      layout.free_direct_term ? x[layout.direct_offset()] : static_gain - sum_static;
  return model;
}

}  // namespace drivecal::modal::detail
