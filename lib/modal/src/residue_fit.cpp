#include "drivecal/modal/residue_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::modal {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Relative threshold of the QR's rank decision: below it two basis functions are the same pole.
constexpr double kRankThreshold = 1e-12;
}  // namespace

void ResidueOptions::validate() const {
  if (!std::isfinite(static_gain)) {
    throw InputError("modal fit options: must be finite", "ResidueOptions.static_gain");
  }
  if (!(residue_prior_std > 0)) {
    throw InputError("modal fit options: must be > 0 (infinity: no prior)",
                     "ResidueOptions.residue_prior_std");
  }
  if (!(direct_term_prior_std > 0)) {
    throw InputError("modal fit options: must be > 0 (infinity: no prior)",
                     "ResidueOptions.direct_term_prior_std");
  }
}

ResidueFitResult fit_residues(const WeightedFrf& data, const ModalModel& poles,
                              const ResidueOptions& options) {
  options.validate();
  ModalModel model = poles;
  for (Mode& m : model.modes) m.residue = m.residue_s = 0;
  for (Mode& m : model.damped_pairs) m.residue = m.residue_s = 0;
  for (RealPole& p : model.real_poles) p.residue = 0;
  model.direct_term = 0;
  model.validate();

  const bool constrained = options.constrain_static_gain;
  const double g0 = options.static_gain;
  const std::size_t pairs = model.modes.size() + model.damped_pairs.size();
  const std::size_t reals = model.real_poles.size();
  const std::size_t columns = 2 * pairs + reals + (constrained ? 0 : 1);
  const std::size_t lines = data.size();
  if (2 * lines <= columns) {
    throw InputError("residue fit: " + std::to_string(columns) + " unknowns for " +
                         std::to_string(lines) + " FRF lines",
                     "fit_residues.poles", "fit fewer terms or widen the band");
  }
  const auto pair_at = [&](std::size_t k) -> const Mode& {
    return k < model.modes.size() ? model.modes[k] : model.damped_pairs[k - model.modes.size()];
  };

  // Rows: real and imaginary part of w_f (G(s_f) − H_f) in the normalised basis of term_model.hpp
  // (α = a ω², β = b ω, r = c p). With G(0) = g₀ imposed, D = g₀ − Σ a − Σ c:
  //   G = g₀ + Σ a (φ − 1) + Σ b ψ + Σ c (χ − 1),  φ = 1/(σ² + 2ζσ + 1), ψ = σ φ, χ = 1/(1 + s/p).
  // Prior rows (λ > 0): λ·x for every unknown, and λ·D = λ(g₀ − Σ a − Σ c) when D is eliminated.
  const double lambda = data.residue_prior_weight;
  const double lambda_d = data.direct_term_prior_weight;
  const std::size_t prior_rows = lambda > 0 ? columns + (constrained ? 1 : 0) : 0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * lines + prior_rows, columns);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * lines + prior_rows);
  const double sigma_w = data.window_decay_rate_per_s;
  for (std::size_t f = 0; f < lines; ++f) {
    const std::complex<double> s(sigma_w, kTwoPi * data.frequency_hz[f]);
    const double w = data.weight[f];
    std::size_t col = 0;
    const auto put = [&](std::complex<double> basis) {
      a(2 * f, col) = w * basis.real();
      a(2 * f + 1, col) = w * basis.imag();
      ++col;
    };
    for (std::size_t k = 0; k < pairs; ++k) {
      const Mode& m = pair_at(k);
      const std::complex<double> sn = s / m.omega_rad_per_s();
      const std::complex<double> phi = 1.0 / (sn * sn + 2.0 * m.damping_ratio * sn + 1.0);
      put(constrained ? phi - 1.0 : phi);
      put(sn * phi);
    }
    for (std::size_t j = 0; j < reals; ++j) {
      const std::complex<double> chi = 1.0 / (1.0 + s / model.real_poles[j].rate_rad_per_s());
      put(constrained ? chi - 1.0 : chi);
    }
    if (!constrained) put(1.0);
    const std::complex<double> target = constrained ? data.h[f] - g0 : data.h[f];
    y(2 * f) = w * target.real();
    y(2 * f + 1) = w * target.imag();
  }
  const auto data_rows = static_cast<Eigen::Index>(2 * lines);
  if (prior_rows > 0) {
    for (std::size_t c = 0; c < columns; ++c) {
      a(data_rows + static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)) = lambda;
    }
    if (constrained) {
      // Columns a (pairs: every other column from 0) and c (real poles) enter D with −1.
      const Eigen::Index row = data_rows + static_cast<Eigen::Index>(columns);
      for (std::size_t k = 0; k < pairs; ++k) {
        a(row, static_cast<Eigen::Index>(2 * k)) = -lambda_d;
      }
      for (std::size_t j = 0; j < reals; ++j) {
        a(row, static_cast<Eigen::Index>(2 * pairs + j)) = -lambda_d;
      }
      y(row) = -lambda_d * g0;
    } else {
      a(data_rows + static_cast<Eigen::Index>(columns) - 1,
        static_cast<Eigen::Index>(columns) - 1) = lambda_d;  // the free D is the last column
    }
  }
  // Column scaling keeps the QR's rank decision meaningful.
  Eigen::VectorXd scale = a.topRows(data_rows).colwise().norm().transpose();
  for (Eigen::Index c = 0; c < scale.size(); ++c) {
    if (!(scale(c) > 0)) {
      throw InputError("residue fit: a term has no weight in the band", "fit_residues.poles");
    }
    a.col(c) /= scale(c);
  }
  Eigen::VectorXd x;  // empty when nothing is free (G = g₀)
  if (columns > 0) {
    const auto dependent = [] {
      throw InputError("residue fit: the poles give dependent terms (two poles too close?)",
                       "fit_residues.poles", "merge near-duplicate poles");
    };
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a.topRows(data_rows));
    qr.setThreshold(kRankThreshold);
    if (qr.rank() < static_cast<Eigen::Index>(columns)) dependent();
    if (prior_rows > 0) {
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> full(a);
      x = (full.solve(y).array() / scale.array()).matrix();
    } else {
      x = (qr.solve(y).array() / scale.array()).matrix();
    }
  }

  std::size_t col = 0;
  double sum_static = 0;
  const auto set_pair = [&](Mode& m) {
    const double w = m.omega_rad_per_s();
    m.residue = x(col) * w * w;
    m.residue_s = x(col + 1) * w;
    sum_static += x(col);
    col += 2;
  };
  for (Mode& m : model.modes) set_pair(m);
  for (Mode& m : model.damped_pairs) set_pair(m);
  for (RealPole& p : model.real_poles) {
    p.residue = x(col) * p.rate_rad_per_s();
    sum_static += x(col);
    ++col;
  }
  model.direct_term = constrained ? g0 - sum_static : x(col);

  ResidueFitResult result;
  result.model = std::move(model);
  result.cost = weighted_cost(data, result.model);
  return result;
}

double prior_cost(const WeightedFrf& data, const ModalModel& model) {
  const double lambda = data.residue_prior_weight;
  if (!(lambda > 0)) return 0.0;
  const double d = data.direct_term_prior_weight * model.direct_term;
  double sum = 0.0;
  const auto add_pair = [&](const Mode& m) {
    const double w = m.omega_rad_per_s();
    sum += std::pow(m.residue / (w * w), 2) + std::pow(m.residue_s / w, 2);
  };
  for (const Mode& m : model.modes) add_pair(m);
  for (const Mode& m : model.damped_pairs) add_pair(m);
  for (const RealPole& p : model.real_poles) sum += std::pow(p.residue / p.rate_rad_per_s(), 2);
  return 0.5 * (lambda * lambda * sum + d * d);
}

double weighted_cost(const WeightedFrf& data, const ModalModel& model) {
  double cost = 0;
  for (std::size_t f = 0; f < data.size(); ++f) {
    const std::complex<double> s(data.window_decay_rate_per_s, kTwoPi * data.frequency_hz[f]);
    cost += std::norm(data.weight[f] * (model.evaluate_s(s) - data.h[f]));
  }
  return 0.5 * cost + prior_cost(data, model);
}

}  // namespace drivecal::modal
