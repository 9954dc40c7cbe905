#include "drivecal/modal/modal_refinement.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

#include "drivecal/core/error.hpp"
#include "term_model.hpp"

namespace drivecal::modal {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Starts are moved this far (relative) inside their bounds, as Ceres needs a feasible start.
constexpr double kInsideBound = 1e-6;
// Relative distance (of the bounds' span) at which the delay counts as on its bound.
constexpr double kBoundTolerance = 1e-3;
// Smallest reciprocal condition number the covariance's SVD keeps.
constexpr double kCovarianceMinReciprocalCondition = 1e-14;

[[noreturn]] void option_error(const std::string& field, const std::string& what) {
  throw InputError("modal fit options: " + what, "RefinementOptions." + field);
}

// Every FRF line's w (G(s_f) − H_f), real and imaginary part (docs/modal-fit.md, eq. R1), with
// the analytic Jacobian of term_model.hpp.
// With delay_scale ω_ref > 0 the block has one more parameter, u = Δτ_d·ω_ref (the delay change
// as a phase at ω_ref, of order one like ζ), and the data are h_f e^{s_f Δτ_d} (eq. D1).
class FrfCost final : public ceres::CostFunction {
 public:
  FrfCost(const WeightedFrf& data, const detail::Layout& layout, double static_gain,
          double delay_scale)
      : data_(data),
        layout_(layout),
        static_gain_(static_gain),
        delay_scale_(delay_scale),
        derivative_(layout.size()),
        prior_(detail::prior_rows(layout, data.residue_prior_weight, data.direct_term_prior_weight,
                                  static_gain)) {
    set_num_residuals(static_cast<int>(2 * data.size() + prior_.size()));
    mutable_parameter_block_sizes()->push_back(
        static_cast<std::int32_t>(layout.size() + (delay_scale > 0 ? 1 : 0)));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    const std::size_t n = layout_.size();
    const bool delay = delay_scale_ > 0;
    const std::size_t columns = n + (delay ? 1 : 0);
    const double delay_change_s = delay ? x[n] / delay_scale_ : 0.0;
    for (std::size_t f = 0; f < data_.size(); ++f) {
      const double omega = kTwoPi * data_.frequency_hz[f];
      const std::complex<double> g =
          detail::evaluate_terms(layout_, x, data_.window_decay_rate_per_s, omega, static_gain_,
                                 want_jacobian ? derivative_.data() : nullptr);
      const std::complex<double> s(data_.window_decay_rate_per_s, omega);
      const std::complex<double> h = delay ? data_.h[f] * std::exp(s * delay_change_s) : data_.h[f];
      const double w = data_.weight[f];
      residuals[2 * f] = w * (g.real() - h.real());
      residuals[2 * f + 1] = w * (g.imag() - h.imag());
      if (want_jacobian) {
        double* row_re = jacobians[0] + 2 * f * columns;
        double* row_im = row_re + columns;
        for (std::size_t i = 0; i < n; ++i) {
          row_re[i] = w * derivative_[i].real();
          row_im[i] = w * derivative_[i].imag();
        }
        if (delay) {  // ∂(G − h e^{sΔτ})/∂u = −s h e^{sΔτ} / ω_ref
          const std::complex<double> d = -s * h / delay_scale_;
          row_re[n] = w * d.real();
          row_im[n] = w * d.imag();
        }
      }
    }
    // The prior rows: linear in the parameters.
    for (std::size_t r = 0; r < prior_.size(); ++r) {
      const std::size_t row = 2 * data_.size() + r;
      double value = -prior_[r].target;
      for (const auto& [i, coefficient] : prior_[r].terms) value += coefficient * x[i];
      residuals[row] = value;
      if (want_jacobian) {
        double* j = jacobians[0] + row * columns;
        std::fill(j, j + columns, 0.0);
        for (const auto& [i, coefficient] : prior_[r].terms) j[i] = coefficient;
      }
    }
    return true;
  }

 private:
  const WeightedFrf& data_;
  detail::Layout layout_;
  double static_gain_;
  double delay_scale_;                                    // ω_ref of the delay parameter; 0: none
  mutable std::vector<std::complex<double>> derivative_;  // Ceres evaluates on one thread here
  std::vector<detail::PriorRow> prior_;
};

// Variable projection (Golub & Pereyra 1973, with Kaufman's 1975 Jacobian; docs/modal-fit.md
// §8): G is linear in a, b, c (and D), so for given poles θ = (ω, ζ per pair, p per
// real pole) the residues are the linear least-squares solution, and Ceres moves θ only. The
// residual is r(θ) = A c*(θ) − y; its Jacobian is P⊥ ∂(A c)/∂θ at c = c*, P⊥ = I − A A⁺ — the
// full model's θ-columns, projected off the columns of A. Fewer parameters, and every step has the
// best residues: far fewer iterations than the full problem and no residue-pole valleys.
// The channel delay (delay_scale ω_ref > 0) is one more nonlinear parameter, the last of θ, as in
// FrfCost: it multiplies every column of A (eq. D1), so it cannot be projected out; its column is
// P⊥ ∂r/∂u with ∂r/∂u = −w s_f h_f e^{s_f Δτ}/ω_ref.
class VarProCost final : public ceres::CostFunction {
 public:
  VarProCost(const WeightedFrf& data, const detail::Layout& layout, double static_gain,
             std::vector<double> x, double delay_scale)
      : data_(data),
        layout_(layout),
        static_gain_(static_gain),
        delay_scale_(delay_scale),
        x_(std::move(x)),
        derivative_(layout.size()),
        h_(data.size()) {
    for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
      const std::size_t o = layout.pair_offset(k);
      nonlinear_.insert(nonlinear_.end(), {o, o + 1});
      linear_.insert(linear_.end(), {o + 2, o + 3});
    }
    for (std::size_t j = 0; j < layout.reals; ++j) {
      nonlinear_.push_back(layout.real_offset(j));
      linear_.push_back(layout.real_offset(j) + 1);
    }
    if (layout.free_direct_term) linear_.push_back(layout.direct_offset());
    // The prior rows in the columns of the linear parameters (they involve no pole).
    for (const detail::PriorRow& row : detail::prior_rows(
             layout, data.residue_prior_weight, data.direct_term_prior_weight, static_gain)) {
      PriorRow r;
      r.target = row.target;
      for (const auto& [i, coefficient] : row.terms) {
        const auto at = std::find(linear_.begin(), linear_.end(), i);
        r.terms.push_back({static_cast<std::size_t>(at - linear_.begin()), coefficient});
      }
      prior_.push_back(std::move(r));
    }
    set_num_residuals(static_cast<int>(2 * data.size() + prior_.size()));
    mutable_parameter_block_sizes()->push_back(
        static_cast<std::int32_t>(nonlinear_.size() + (delay_scale > 0 ? 1 : 0)));
  }

  // The model's nonlinear parameters (indices into the full vector); θ has the delay's u after
  // them when it is fitted.
  const std::vector<std::size_t>& nonlinear() const noexcept { return nonlinear_; }
  // The full parameter vector of the last evaluation (the poles and their best residues).
  const std::vector<double>& parameters() const noexcept { return x_; }
  // The delay change Δτ_d of the last evaluation, s.
  double delay_change_s() const noexcept { return delay_change_s_; }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t lines = data_.size(), nm = nonlinear_.size(), nlin = linear_.size();
    const bool delay = delay_scale_ > 0;
    const std::size_t nl = nm + (delay ? 1 : 0);  // θ: the poles, then u of the delay
    const std::size_t rows = 2 * lines + prior_.size();
    for (std::size_t i = 0; i < nm; ++i) x_[nonlinear_[i]] = parameters[0][i];
    for (std::size_t i : linear_) x_[i] = 0.0;
    delay_change_s_ = delay ? parameters[0][nm] / delay_scale_ : 0.0;
    for (std::size_t f = 0; f < lines; ++f) {
      const std::complex<double> s(data_.window_decay_rate_per_s, kTwoPi * data_.frequency_hz[f]);
      h_[f] = delay ? data_.h[f] * std::exp(s * delay_change_s_) : data_.h[f];  // (D1)
    }
    // Pass 1: the columns of A (the derivatives by the linear parameters) and y = w (H − G|c=0),
    // then the prior rows. (Workspaces are members: allocated once, not per evaluation.)
    Eigen::MatrixXd& a = a_;
    Eigen::VectorXd& y = y_;
    a.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(nlin));
    y.resize(static_cast<Eigen::Index>(rows));
    for (std::size_t f = 0; f < lines; ++f) {
      const std::complex<double> g0 =
          detail::evaluate_terms(layout_, x_.data(), data_.window_decay_rate_per_s,
                                 kTwoPi * data_.frequency_hz[f], static_gain_, derivative_.data());
      const double w = data_.weight[f];
      for (std::size_t i = 0; i < nlin; ++i) {
        a(2 * f, i) = w * derivative_[linear_[i]].real();
        a(2 * f + 1, i) = w * derivative_[linear_[i]].imag();
      }
      y(2 * f) = w * (h_[f].real() - g0.real());
      y(2 * f + 1) = w * (h_[f].imag() - g0.imag());
    }
    for (std::size_t r = 0; r < prior_.size(); ++r) {
      const auto row = static_cast<Eigen::Index>(2 * lines + r);
      a.row(row).setZero();
      for (const auto& [i, coefficient] : prior_[r].terms) {
        a(row, static_cast<Eigen::Index>(i)) = coefficient;
      }
      y(row) = prior_[r].target;
    }
    if (nlin > 0) {
      qr_.compute(a);
      const Eigen::VectorXd c = qr_.solve(y);
      if (!c.allFinite()) return false;
      for (std::size_t i = 0; i < nlin; ++i) x_[linear_[i]] = c(static_cast<Eigen::Index>(i));
    }
    // Pass 2: residuals and the θ-columns at c*.
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    Eigen::MatrixXd& j = j_;
    if (want_jacobian) {
      j.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(nl));
      j.bottomRows(static_cast<Eigen::Index>(prior_.size())).setZero();  // no pole in a prior row
    }
    for (std::size_t f = 0; f < lines; ++f) {
      const std::complex<double> g = detail::evaluate_terms(
          layout_, x_.data(), data_.window_decay_rate_per_s, kTwoPi * data_.frequency_hz[f],
          static_gain_, want_jacobian ? derivative_.data() : nullptr);
      const double w = data_.weight[f];
      residuals[2 * f] = w * (g.real() - h_[f].real());
      residuals[2 * f + 1] = w * (g.imag() - h_[f].imag());
      if (want_jacobian) {
        for (std::size_t i = 0; i < nm; ++i) {
          j(2 * f, i) = w * derivative_[nonlinear_[i]].real();
          j(2 * f + 1, i) = w * derivative_[nonlinear_[i]].imag();
        }
        if (delay) {
          const std::complex<double> s(data_.window_decay_rate_per_s,
                                       kTwoPi * data_.frequency_hz[f]);
          const std::complex<double> d = -s * h_[f] / delay_scale_;
          j(2 * f, nm) = w * d.real();
          j(2 * f + 1, nm) = w * d.imag();
        }
      }
    }
    for (std::size_t r = 0; r < prior_.size(); ++r) {
      double value = -prior_[r].target;
      for (const auto& [i, coefficient] : prior_[r].terms) value += coefficient * x_[linear_[i]];
      residuals[2 * lines + r] = value;
    }
    if (!want_jacobian) return true;
    if (nlin > 0) j.noalias() -= a * qr_.solve(j);  // P⊥ J = J − A (A⁺ J)
    // Ceres wants row-major.
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t i = 0; i < nl; ++i) jacobians[0][r * nl + i] = j(r, i);
    }
    return true;
  }

 private:
  const WeightedFrf& data_;
  detail::Layout layout_;
  double static_gain_;
  double delay_scale_;  // ω_ref of the delay parameter; 0: none
  mutable std::vector<double> x_;
  mutable double delay_change_s_ = 0;
  std::vector<std::size_t> nonlinear_, linear_;
  mutable std::vector<std::complex<double>> derivative_;  // Ceres evaluates on one thread here
  mutable std::vector<std::complex<double>> h_;           // the data with the delay change
  mutable Eigen::MatrixXd a_, j_;
  mutable Eigen::VectorXd y_;
  mutable Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_;
  // A prior row in the columns of A: Σ coefficient·c_i − target.
  struct PriorRow {
    std::vector<std::pair<std::size_t, double>> terms;
    double target = 0;
  };
  std::vector<PriorRow> prior_;
};

struct Bounds {
  std::vector<double> lower, upper;
};
}  // namespace

void RefinementOptions::validate() const {
  if (max_iterations < 1) option_error("max_iterations", "must be ≥ 1");
  if (!(function_tolerance > 0)) option_error("function_tolerance", "must be > 0");
  if (!(gradient_tolerance > 0)) option_error("gradient_tolerance", "must be > 0");
  if (!(parameter_tolerance > 0)) option_error("parameter_tolerance", "must be > 0");
  if (!(frequency_bound > 0 && frequency_bound < 1)) {
    option_error("frequency_bound", "must be in (0, 1)");
  }
  if (!(min_damping_ratio > 0 && min_damping_ratio < 0.1)) {
    option_error("min_damping_ratio", "must be in (0, 0.1)");
  }
  if (!(min_pair_damping > min_damping_ratio && min_pair_damping <= max_pair_damping)) {
    option_error("min_pair_damping", "must be in (min_damping_ratio, max_pair_damping]");
  }
  if (!(max_pair_damping >= 1 && std::isfinite(max_pair_damping))) {
    option_error("max_pair_damping", "must be finite and ≥ 1");
  }
  if (!(term_band_factor >= 1 && std::isfinite(term_band_factor))) {
    option_error("term_band_factor", "must be finite and ≥ 1");
  }
  if (!(min_channel_delay_s <= 0 && std::isfinite(min_channel_delay_s))) {
    option_error("min_channel_delay_s", "must be finite and ≤ 0");
  }
  if (!(max_channel_delay_s >= 0 && std::isfinite(max_channel_delay_s))) {
    option_error("max_channel_delay_s", "must be finite and ≥ 0");
  }
  if (!(term_band_factor_low > 0 && std::isfinite(term_band_factor_low))) {
    option_error("term_band_factor_low", "must be finite and > 0");
  }
  if (term_band_factor_low < 1 && term_band_factor_low * term_band_factor <= 1) {
    option_error("term_band_factor_low",
                 "leaves no room between the bounds (factor_low·factor ≤ 1)");
  }
}

RefinementResult refine_modal_model(const WeightedFrf& data, const ModalModel& start,
                                    const ResidueOptions& residue_options,
                                    const RefinementOptions& options, double max_mode_damping,
                                    const std::vector<double>& mode_anchor_hz) {
  options.validate();
  residue_options.validate();
  start.validate();
  if (!mode_anchor_hz.empty() && mode_anchor_hz.size() != start.modes.size()) {
    throw InputError("modal refinement: " + std::to_string(mode_anchor_hz.size()) +
                         " anchors for " + std::to_string(start.modes.size()) + " modes",
                     "refine_modal_model.mode_anchor_hz");
  }
  if (!(max_mode_damping > options.min_damping_ratio && max_mode_damping < 1)) {
    throw InputError("modal refinement: max_mode_damping out of (min_damping_ratio, 1)",
                     "refine_modal_model.max_mode_damping");
  }
  RefinementResult result;
  result.model = start;
  result.initial_cost = result.final_cost = weighted_cost(data, start);
  result.channel_delay_s = data.channel_delay_s;
  result.mode_std.assign(start.modes.size(), {});
  result.damped_pair_std.assign(start.damped_pairs.size(), {});
  result.real_pole_std.assign(start.real_poles.size(), {});
  if (!options.enabled) {
    result.converged = true;
    result.message = "refinement disabled";
    return result;
  }

  const bool free_direct = !residue_options.constrain_static_gain;
  const double g0 = residue_options.static_gain;
  const detail::Layout layout = detail::layout_of(start, free_direct);
  std::vector<double> x = detail::to_parameters(start, layout);
  const std::size_t n = layout.size();
  if (n == 0) {
    result.converged = true;
    result.message = "no free parameter";
    return result;
  }
  // The delay's parameter u = Δτ_d·ω_ref, ω_ref = 2π·band_max: the phase it adds at the band's top
  // (order one, like ζ, so that Ceres's relative tolerances treat it like the poles).
  const bool fit_delay =
      options.fit_channel_delay && options.max_channel_delay_s > options.min_channel_delay_s;
  const double delay_scale = fit_delay ? kTwoPi * data.band_max_hz : 0.0;

  // Bounds (docs/modal-fit.md §8): ζ > 0 always; modes keep their frequency near the
  // pole's and ζ < max_mode_damping; damped pairs and real poles stay near the band.
  Bounds bounds{std::vector<double>(n, -std::numeric_limits<double>::infinity()),
                std::vector<double>(n, std::numeric_limits<double>::infinity())};
  const double w_lo = kTwoPi * data.band_min_hz / options.term_band_factor_low;
  const double w_hi = kTwoPi * data.band_max_hz * options.term_band_factor;
  const double w_lo_pair = std::min(
      kTwoPi * detail::damped_pair_min_frequency_hz(data, options, max_mode_damping), 0.5 * w_hi);
  for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
    const std::size_t o = layout.pair_offset(k);
    if (k < layout.modes) {
      const double anchor = mode_anchor_hz.empty() ? x[o] : kTwoPi * mode_anchor_hz[k];
      bounds.lower[o] = std::min((1.0 - options.frequency_bound) * anchor, x[o]);
      bounds.upper[o] = std::max((1.0 + options.frequency_bound) * anchor, x[o]);
      bounds.lower[o + 1] = options.min_damping_ratio;
      bounds.upper[o + 1] = max_mode_damping;
    } else {
      // A start outside the bounds is moved inside them (below).
      bounds.lower[o] = w_lo_pair;
      bounds.upper[o] = w_hi;
      bounds.lower[o + 1] = std::min(options.min_pair_damping, max_mode_damping);
      bounds.upper[o + 1] = options.max_pair_damping;
    }
  }
  for (std::size_t j = 0; j < layout.reals; ++j) {
    const std::size_t o = layout.real_offset(j);
    bounds.lower[o] = w_lo;
    bounds.upper[o] = w_hi;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(bounds.lower[i]) && std::isfinite(bounds.upper[i])) {
      const double margin = kInsideBound * (bounds.upper[i] - bounds.lower[i]);
      x[i] = std::clamp(x[i], bounds.lower[i] + margin, bounds.upper[i] - margin);
    }
  }

  // The poles θ by variable projection; the residues follow from them.
  auto* varpro = new VarProCost(data, layout, g0, x, delay_scale);
  const std::vector<std::size_t> nonlinear = varpro->nonlinear();
  std::vector<double> theta;
  for (std::size_t i : nonlinear) theta.push_back(x[i]);
  // τ_d in [min, max]: u in [(min − τ₀)ω_ref, (max − τ₀)ω_ref], τ₀ the data's delay.
  double delay_lower = 0, delay_upper = 0;
  if (fit_delay) {
    delay_lower = (options.min_channel_delay_s - data.channel_delay_s) * delay_scale;
    delay_upper = (options.max_channel_delay_s - data.channel_delay_s) * delay_scale;
    const double margin = kInsideBound * (delay_upper - delay_lower);
    theta.push_back(std::clamp(0.0, delay_lower + margin, delay_upper - margin));
  }
  ceres::Problem problem;
  problem.AddResidualBlock(varpro, nullptr, theta.data());
  for (std::size_t i = 0; i < nonlinear.size(); ++i) {
    const std::size_t k = nonlinear[i];
    if (std::isfinite(bounds.lower[k])) {
      problem.SetParameterLowerBound(theta.data(), static_cast<int>(i), bounds.lower[k]);
    }
    if (std::isfinite(bounds.upper[k])) {
      problem.SetParameterUpperBound(theta.data(), static_cast<int>(i), bounds.upper[k]);
    }
  }
  if (fit_delay) {
    const int u = static_cast<int>(nonlinear.size());
    problem.SetParameterLowerBound(theta.data(), u, delay_lower);
    problem.SetParameterUpperBound(theta.data(), u, delay_upper);
  }

  ceres::Solver::Options solver_options;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  double delay_change_s = 0;
  if (summary.IsSolutionUsable()) {
    // The residues of the final θ (the last evaluation may have been a rejected step).
    std::vector<double> r(static_cast<std::size_t>(varpro->num_residuals()));
    const double* p[] = {theta.data()};
    if (varpro->Evaluate(p, r.data(), nullptr)) {
      x = varpro->parameters();
      delay_change_s = varpro->delay_change_s();
    }
  }

  result.model = detail::from_parameters(x, layout, g0);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.message = summary.message;
  if (!summary.IsSolutionUsable()) {
    // Keep the start, which is at least the linear fit.
    result.model = start;
    result.final_cost = weighted_cost(data, start);
    result.converged = false;
    return result;
  }
  if (fit_delay) {
    result.channel_delay_fitted = true;
    result.channel_delay_s = data.channel_delay_s + delay_change_s;
    // On a bound other than 0 (τ_d = 0 on the bound 0 is no delay, not a limit reached).
    const double tol =
        kBoundTolerance * (options.max_channel_delay_s - options.min_channel_delay_s);
    const double t = result.channel_delay_s;
    result.channel_delay_at_bound =
        (options.min_channel_delay_s < 0 && t <= options.min_channel_delay_s + tol) ||
        (options.max_channel_delay_s > 0 && t >= options.max_channel_delay_s - tol);
  }
  for (std::size_t k = 0; k < layout.modes; ++k) {
    const double zeta = x[layout.pair_offset(k) + 1];
    const double lo = bounds.lower[layout.pair_offset(k) + 1];
    const double hi = bounds.upper[layout.pair_offset(k) + 1];
    if (zeta <= lo * (1 + 1e-6) || zeta >= hi * (1 - 1e-6))
      result.modes_at_damping_bound.push_back(k);
  }

  if (!options.compute_covariance) return result;
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.min_reciprocal_condition_number = kCovarianceMinReciprocalCondition;
  covariance_options.null_space_rank = -1;
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  // The covariance of every parameter, from the full problem's Jacobian at the optimum (with the
  // delay's u last).
  ceres::Problem full;
  std::vector<double> x_full = x;
  if (fit_delay) x_full.push_back(delay_change_s * delay_scale);
  const std::size_t n_full = x_full.size();
  full.AddResidualBlock(new FrfCost(data, layout, g0, delay_scale), nullptr, x_full.data());
  std::vector<std::pair<const double*, const double*>> blocks = {{x_full.data(), x_full.data()}};
  if (!covariance.Compute(blocks, &full)) return result;
  std::vector<double> c(n_full * n_full);
  if (!covariance.GetCovarianceBlock(x_full.data(), x_full.data(), c.data())) return result;
  // The weights are relative (their scale is not the noise's), so the covariance is scaled by
  // the residual variance s² = 2·cost / (N − P), N = 2·lines, and by the lines' correlation κ
  // (WeightedFrf::line_correlation): correlated residuals make (JᵀJ)⁻¹JᵀRJ(JᵀJ)⁻¹ ≈ κ (JᵀJ)⁻¹ for
  // parameters whose sensitivity varies slowly over the correlation length.
  const double dof = 2.0 * static_cast<double>(data.size()) - static_cast<double>(n_full);
  if (dof <= 0) return result;
  const double s2 = data.line_correlation * 2.0 * result.final_cost / dof;
  const auto cov = [&](std::size_t i, std::size_t j) { return s2 * c[i * n_full + j]; };
  // Standard deviation of a linear combination Σ g_i x_i.
  const auto spread = [&](const std::vector<std::pair<std::size_t, double>>& g) {
    double v = 0;
    for (const auto& [i, gi] : g) {
      for (const auto& [j, gj] : g) v += gi * gj * cov(i, j);
    }
    return std::sqrt(std::max(0.0, v));
  };
  const auto pair_std = [&](std::size_t k) {
    const std::size_t o = layout.pair_offset(k);
    const double w = x[o], a = x[o + 2], b = x[o + 3];
    ModeUncertainty u;
    u.frequency_hz = spread({{o, 1.0 / kTwoPi}});
    u.damping_ratio = spread({{o + 1, 1.0}});
    u.residue = spread({{o, 2.0 * a * w}, {o + 2, w * w}});  // α = a ω²
    u.residue_s = spread({{o, b}, {o + 3, w}});              // β = b ω
    return u;
  };
  for (std::size_t k = 0; k < layout.modes; ++k) result.mode_std[k] = pair_std(k);
  for (std::size_t k = 0; k < layout.pairs; ++k) {
    result.damped_pair_std[k] = pair_std(layout.modes + k);
  }
  for (std::size_t j = 0; j < layout.reals; ++j) {
    const std::size_t o = layout.real_offset(j);
    result.real_pole_std[j].frequency_hz = spread({{o, 1.0 / kTwoPi}});
    result.real_pole_std[j].residue = spread({{o, x[o + 1]}, {o + 1, x[o]}});  // r = c p
  }
  if (free_direct) {
    result.direct_term_std = spread({{layout.direct_offset(), 1.0}});
  } else {
    std::vector<std::pair<std::size_t, double>> g;  // D = g₀ − Σ a − Σ c
    for (std::size_t k = 0; k < layout.modes + layout.pairs; ++k) {
      g.push_back({layout.pair_offset(k) + 2, -1.0});
    }
    for (std::size_t j = 0; j < layout.reals; ++j) g.push_back({layout.real_offset(j) + 1, -1.0});
    result.direct_term_std = spread(g);
  }
  if (fit_delay) result.channel_delay_std_s = spread({{n, 1.0 / delay_scale}});
  result.covariance_available = true;
  return result;
}

}  // namespace drivecal::modal
