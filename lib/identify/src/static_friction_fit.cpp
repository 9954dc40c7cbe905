#include "drivecal/identify/static_friction_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlopt.hpp>

#include "covariance_support.hpp"
#include "drivecal/core/error.hpp"
#include "statistics.hpp"

namespace drivecal::identify {
namespace {

// Smallest Coulomb level the refinement allows (N·m): T_C > 0 for a valid LuGre model.
constexpr double kMinCoulombNm = 1e-9;
// A Stribeck drop T_S − T_C below this many of its standard deviations leaves v_s undetermined.
constexpr double kStribeckDropSigmas = 1.0;
// Upper end of the v_s bound in the refinement, times the fastest plateau speed.
constexpr double kStribeckUpperFactor = 4.0;

std::string format(const char* fmt, double a, double b = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

struct Data {
  std::vector<double> u;      // |v|
  std::vector<double> y;      // direction·T (positive: opposing the motion)
  std::vector<double> sigma;  // standard errors (after the floor)
};

// For fixed v_s: weighted least squares of y = T_C + ΔT·e + σ2·u with ΔT ≥ 0, σ2 ≥ 0 (active
// sets enumerated). Returns the weighted sum of squares and the coefficients.
double profiled_fit(const Data& d, double v_s, std::array<double, 3>& coef) {
  const auto n = static_cast<Eigen::Index>(d.u.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = 1.0 / d.sigma[static_cast<std::size_t>(k)];
    const double r = d.u[static_cast<std::size_t>(k)] / v_s;
    a(k, 0) = w;
    a(k, 1) = w * std::exp(-r * r);
    a(k, 2) = w * d.u[static_cast<std::size_t>(k)];
    b(k) = w * d.y[static_cast<std::size_t>(k)];
  }
  double best = INFINITY;
  for (int set = 0; set < 4; ++set) {
    const bool use_drop = (set & 1) == 0, use_viscous = (set & 2) == 0;
    std::vector<Eigen::Index> cols = {0};
    if (use_drop) cols.push_back(1);
    if (use_viscous) cols.push_back(2);
    Eigen::MatrixXd as(n, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c)
      as.col(static_cast<Eigen::Index>(c)) = a.col(cols[c]);
    const Eigen::VectorXd x = as.colPivHouseholderQr().solve(b);
    std::array<double, 3> c3 = {0.0, 0.0, 0.0};
    for (std::size_t c = 0; c < cols.size(); ++c)
      c3[static_cast<std::size_t>(cols[c])] = x(static_cast<Eigen::Index>(c));
    if (c3[1] < 0.0 || c3[2] < 0.0 || !x.allFinite()) continue;
    const double ss = (as * x - b).squaredNorm();
    if (ss < best) {
      best = ss;
      coef = c3;
    }
  }
  return best;
}

struct ProfileContext {
  const Data* data;
};

double profile_objective(unsigned /*n*/, const double* x, double* /*grad*/, void* context) {
  const auto* c = static_cast<const ProfileContext*>(context);
  std::array<double, 3> coef{};
  const double ss = profiled_fit(*c->data, std::exp(x[0]), coef);
  return std::isfinite(ss) ? ss : 1e300;
}

// Residual of one plateau, eq. S1 through physics::steady_state_friction (lugre.hpp L4).
struct PlateauResidual {
  double u, y, sigma;
  template <class T>
  bool operator()(const T* coulomb, const T* drop, const T* stribeck, const T* viscous,
                  T* residual) const {
    physics::LuGreParams<T> p;
    p.coulomb_Nm = coulomb[0];
    p.static_Nm = coulomb[0] + drop[0];
    p.stribeck_velocity_rad_s = stribeck[0];
    p.viscous_Nms_per_rad = viscous[0];
    residual[0] = (physics::steady_state_friction(p, T(u)) - T(y)) / T(sigma);
    return true;
  }
};

DirectionFrictionFit fit_direction(const std::vector<Plateau>& plateaus, int direction,
                                   const StaticFrictionOptions& o) {
  DirectionFrictionFit f;
  f.direction = direction;
  std::vector<const Plateau*> selected;
  for (const Plateau& p : plateaus) {
    if (p.direction == direction) selected.push_back(&p);
  }
  std::sort(selected.begin(), selected.end(), [](const Plateau* a, const Plateau* b) {
    return std::abs(a->velocity_rad_per_s) < std::abs(b->velocity_rad_per_s);
  });
  f.plateaus = static_cast<int>(selected.size());
  if (f.plateaus < o.min_plateaus) {
    f.reason = format("%.0f plateaus in this direction (min %.0f)", f.plateaus, o.min_plateaus);
    return f;
  }
  Data d;
  std::vector<double> magnitude;
  for (const Plateau* p : selected) magnitude.push_back(std::abs(p->torque_Nm));
  const double floor = o.uncertainty_floor_fraction * detail::median(magnitude);
  for (const Plateau* p : selected) {
    d.u.push_back(std::abs(p->velocity_rad_per_s));
    d.y.push_back(direction * p->torque_Nm);
    d.sigma.push_back(std::sqrt(p->torque_std_Nm * p->torque_std_Nm + floor * floor));
  }
  const double v_min = d.u.front(), v_max = d.u.back();
  const double lo = v_min / o.stribeck_search_below;

  // Global start: DIRECT-L over x = ln v_s of the profiled weighted sum of squares.
  ProfileContext context{&d};
  std::vector<double> x = {std::log(std::sqrt(lo * v_max))};
  double best = profile_objective(1, x.data(), nullptr, &context);
  try {
    nlopt::opt opt(nlopt::GN_DIRECT_L, 1);
    opt.set_lower_bounds({std::log(lo)});
    opt.set_upper_bounds({std::log(v_max)});
    opt.set_min_objective(profile_objective, &context);
    opt.set_maxeval(o.global_evaluations);
    std::vector<double> trial = x;
    double value = best;
    opt.optimize(trial, value);
    if (value < best) {
      best = value;
      x = trial;
    }
  } catch (const std::exception& e) {
    f.warnings.push_back(std::string("global search stopped early: ") + e.what());
  }
  std::array<double, 3> coef{};
  profiled_fit(d, std::exp(x[0]), coef);

  // Refinement of (T_C, ΔT, v_s, σ2) by Ceres with bounds.
  double coulomb = std::max(coef[0], 10.0 * kMinCoulombNm), drop = coef[1];
  double stribeck = std::exp(x[0]), viscous = coef[2];
  ceres::Problem problem;
  for (std::size_t k = 0; k < d.u.size(); ++k) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlateauResidual, 1, 1, 1, 1, 1>(
                                 new PlateauResidual{d.u[k], d.y[k], d.sigma[k]}),
                             nullptr, &coulomb, &drop, &stribeck, &viscous);
  }
  problem.SetParameterLowerBound(&coulomb, 0, kMinCoulombNm);
  problem.SetParameterLowerBound(&drop, 0, 0.0);
  problem.SetParameterLowerBound(&stribeck, 0, lo);
  problem.SetParameterUpperBound(&stribeck, 0, kStribeckUpperFactor * v_max);
  problem.SetParameterLowerBound(&viscous, 0, 0.0);
  ceres::Solver::Options so;
  so.max_num_iterations = o.max_iterations;
  so.linear_solver_type = ceres::DENSE_QR;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    f.reason = "refinement failed: " + summary.message;
    return f;
  }
  const double chi2 = 2.0 * summary.final_cost;
  const int dof = static_cast<int>(d.u.size()) - 4;
  f.reduced_chi_squared = dof > 0 ? chi2 / dof : 0.0;
  const double scale = std::max(1.0, f.reduced_chi_squared);
  if (dof <= 0) f.warnings.push_back("as many plateaus as parameters: no check of the fit");

  // Covariance; v_s is undetermined when the Stribeck drop is not resolved.
  std::vector<double*> blocks = {&coulomb, &drop, &stribeck, &viscous};
  auto cov = detail::covariance(problem, blocks);
  bool stribeck_free = true;
  if (!cov || drop <= kStribeckDropSigmas * std::sqrt(std::max(0.0, (*cov)(1, 1)))) {
    problem.SetParameterBlockConstant(&stribeck);
    auto reduced = detail::covariance(problem, {&coulomb, &drop, &viscous});
    stribeck_free = false;
    Eigen::MatrixXd full = Eigen::MatrixXd::Constant(4, 4, 0.0);
    if (reduced) {
      const std::array<int, 3> map = {0, 1, 3};
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) full(map[i], map[j]) = (*reduced)(i, j);
      }
    } else {
      full.setConstant(INFINITY);
    }
    full(2, 2) = INFINITY;
    cov = full;
    f.warnings.push_back(
        "no resolved Stribeck drop (T_S − T_C within its uncertainty): v_s "
        "is not identified");
  }
  const Eigen::MatrixXd c = *cov * scale;
  const auto sd = [](double v) { return std::sqrt(std::max(0.0, v)); };
  f.coulomb_Nm = {coulomb, sd(c(0, 0))};
  f.static_Nm = {coulomb + drop, sd(c(0, 0) + c(1, 1) + 2.0 * c(0, 1))};
  f.stribeck_velocity_rad_s = {stribeck, stribeck_free ? sd(c(2, 2)) : INFINITY};
  f.viscous_Nms_per_rad = {viscous, sd(c(3, 3))};
  if (!std::isfinite(c(0, 0))) f.coulomb_Nm.std = f.static_Nm.std = INFINITY;
  if (coulomb <= 10.0 * kMinCoulombNm) {
    f.warnings.push_back(
        "Coulomb level at zero in this direction: a constant load torque? (drivecal refit "
        "--load-torque AXIS=auto or =N·m)");
  }
  physics::LuGreParameters p = f.lugre(1.0, 0.0);
  double ss = 0.0;
  for (std::size_t k = 0; k < d.u.size(); ++k) {
    FrictionPoint q;
    q.velocity_rad_per_s = direction * d.u[k];
    q.torque_Nm = direction * d.y[k];
    q.torque_std_Nm = d.sigma[k];
    q.fitted_Nm = direction * physics::steady_state_friction(p, d.u[k]);
    q.residual_Nm = q.torque_Nm - q.fitted_Nm;
    ss += q.residual_Nm * q.residual_Nm;
    f.points.push_back(q);
  }
  f.rms_residual_Nm = std::sqrt(ss / static_cast<double>(d.u.size()));
  const int m = std::max(2, o.curve_points);
  for (int k = 0; k < m; ++k) {
    const double v = v_min * std::pow(v_max / v_min, static_cast<double>(k) / (m - 1));
    f.curve.push_back({direction * v, direction * physics::steady_state_friction(p, v)});
  }
  f.identified = true;
  return f;
}

void append_direction(std::string& r, const DirectionFrictionFit& f) {
  r += f.direction > 0 ? "positive: " : "negative: ";
  if (!f.identified) {
    r += "not identified (" + f.reason + ")\n";
    return;
  }
  r += format("T_C %.4f ± %.2g N·m, ", f.coulomb_Nm.value, f.coulomb_Nm.std);
  r += format("T_S %.4f ± %.2g N·m, ", f.static_Nm.value, f.static_Nm.std);
  r += format("v_s %.4g ± %.2g rad/s, ", f.stribeck_velocity_rad_s.value,
              f.stribeck_velocity_rad_s.std);
  r += format("σ2 %.4g ± %.2g N·m·s/rad; ", f.viscous_Nms_per_rad.value, f.viscous_Nms_per_rad.std);
  r += format("%.0f plateaus, RMS %.3g N·m, ", f.plateaus, f.rms_residual_Nm);
  r += format("χ²_red %.3g\n", f.reduced_chi_squared);
  for (const std::string& w : f.warnings) r += "  warning: " + w + "\n";
}

}  // namespace

void StaticFrictionOptions::validate() const {
  const auto fail = [](const char* field, const char* what) {
    throw InputError(what, std::string("StaticFrictionOptions.") + field);
  };
  if (min_plateaus < 5) fail("min_plateaus", "must be at least 5 (four parameters and a check)");
  if (!(uncertainty_floor_fraction >= 0.0 && uncertainty_floor_fraction < 1.0)) {
    fail("uncertainty_floor_fraction", "must be in [0, 1)");
  }
  if (!(stribeck_search_below >= 1.0) || !std::isfinite(stribeck_search_below)) {
    fail("stribeck_search_below", "must be at least 1");
  }
  if (global_evaluations < 10) fail("global_evaluations", "must be at least 10");
  if (max_iterations < 1) fail("max_iterations", "must be positive");
  if (curve_points < 2) fail("curve_points", "must be at least 2");
  if (!(load_detection_ratio > 0.0) || !std::isfinite(load_detection_ratio)) {
    fail("load_detection_ratio", "must be positive");
  }
}

physics::LuGreParameters DirectionFrictionFit::lugre(double sigma0_Nm_per_rad,
                                                     double sigma1_Nms_per_rad) const {
  return {coulomb_Nm.value,          static_Nm.value,   stribeck_velocity_rad_s.value,
          viscous_Nms_per_rad.value, sigma0_Nm_per_rad, sigma1_Nms_per_rad};
}

const DirectionFrictionFit& StaticFrictionFit::for_direction(int direction) const noexcept {
  if (direction >= 0) return positive.identified || !negative.identified ? positive : negative;
  return negative.identified || !positive.identified ? negative : positive;
}

physics::DirectionalLuGreParameters StaticFrictionFit::lugre(double sigma0_Nm_per_rad,
                                                             double sigma1_Nms_per_rad) const {
  return {for_direction(1).lugre(sigma0_Nm_per_rad, sigma1_Nms_per_rad),
          for_direction(-1).lugre(sigma0_Nm_per_rad, sigma1_Nms_per_rad)};
}

std::string StaticFrictionFit::report() const {
  std::string r = "constant load torque: " + load.decision + "\n";
  append_direction(r, positive);
  append_direction(r, negative);
  return r;
}

LoadTorqueEstimate load_torque_offset(const std::vector<Plateau>& plateaus) {
  LoadTorqueEstimate e;
  std::vector<const Plateau*> negative;
  for (const Plateau& p : plateaus) {
    if (p.direction < 0) negative.push_back(&p);
  }
  std::sort(negative.begin(), negative.end(), [](const Plateau* a, const Plateau* b) {
    return std::abs(a->velocity_rad_per_s) < std::abs(b->velocity_rad_per_s);
  });
  double half_sum = 0.0, half_difference = 0.0;
  for (const Plateau& p : plateaus) {
    if (p.direction <= 0 || negative.empty()) continue;
    const double v = std::abs(p.velocity_rad_per_s);
    // The negative direction's torque at −v, linear in |v| between its neighbouring plateaus.
    const auto above = std::find_if(negative.begin(), negative.end(), [&](const Plateau* q) {
      return std::abs(q->velocity_rad_per_s) >= v;
    });
    if (above == negative.end()) continue;
    double t_negative = (*above)->torque_Nm;
    const double v_above = std::abs((*above)->velocity_rad_per_s);
    if (v_above > v) {
      if (above == negative.begin()) continue;  // below the negative direction's speed range
      const Plateau* below = *(above - 1);
      const double v_below = std::abs(below->velocity_rad_per_s);
      const double w = (v - v_below) / (v_above - v_below);
      t_negative = (1.0 - w) * below->torque_Nm + w * (*above)->torque_Nm;
    }
    half_sum += 0.5 * (p.torque_Nm + t_negative);         // T_L + (T_ss,+ − T_ss,−)/2
    half_difference += 0.5 * (p.torque_Nm - t_negative);  // (T_ss,+ + T_ss,−)/2
    ++e.matched_pairs;
  }
  if (e.matched_pairs < 2 || !(half_difference > 0.0)) {
    e.offset_ratio = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  e.offset_Nm = half_sum / e.matched_pairs;
  e.offset_ratio = std::abs(half_sum) / half_difference;
  return e;
}

StaticFrictionFit fit_static_friction(const std::vector<Plateau>& plateaus,
                                      const StaticFrictionOptions& options) {
  options.validate();
  StaticFrictionFit f;
  f.load = load_torque_offset(plateaus);
  LoadTorqueEstimate& load = f.load;
  const bool large = load.offset_ratio > options.load_detection_ratio;  // false for NaN
  char text[256];
  if (!large) {
    std::snprintf(text, sizeof text,
                  "no constant load torque: direction offset %.3g N·m, ratio %.3g ≤ %.3g over %d "
                  "plateau pairs",
                  load.offset_Nm, load.offset_ratio, options.load_detection_ratio,
                  load.matched_pairs);
  } else if (options.load_torque == LoadTorqueMode::none) {
    std::snprintf(text, sizeof text,
                  "not estimated (load torque mode none): direction offset %.3g N·m, ratio %.3g "
                  "> %.3g, kept in the Coulomb levels",
                  load.offset_Nm, load.offset_ratio, options.load_detection_ratio);
  }
  if (!large || options.load_torque == LoadTorqueMode::none) {
    load.decision = text;
    f.positive = fit_direction(plateaus, 1, options);
    f.negative = fit_direction(plateaus, -1, options);
    return f;
  }
  // (S2): the two directions refitted on T − T_L; T_L from the offset T_0, then corrected by half
  // the remaining Coulomb difference (exact: T_L enters each direction's T_C with opposite signs).
  const auto fit_shifted = [&](double load_Nm) {
    std::vector<Plateau> shifted = plateaus;
    for (Plateau& p : shifted) p.torque_Nm -= load_Nm;
    f.positive = fit_direction(shifted, 1, options);
    f.negative = fit_direction(shifted, -1, options);
    return f.positive.identified && f.negative.identified;
  };
  double t_l = load.offset_Nm;
  if (fit_shifted(t_l)) {
    t_l += 0.5 * (f.positive.coulomb_Nm.value - f.negative.coulomb_Nm.value);
    if (fit_shifted(t_l)) {
      load.source = LoadTorqueEstimate::Source::estimated;
      load.load_torque_Nm = {
          t_l, 0.5 * std::hypot(f.positive.coulomb_Nm.std, f.negative.coulomb_Nm.std)};
      std::snprintf(text, sizeof text,
                    "estimated T_L = %.4g ± %.2g N·m (direction offset ratio %.3g > %.3g over %d "
                    "plateau pairs; one Coulomb level for both directions)",
                    t_l, load.load_torque_Nm.std, load.offset_ratio, options.load_detection_ratio,
                    load.matched_pairs);
      load.decision = text;
      return f;
    }
  }
  std::snprintf(text, sizeof text,
                "not estimated: the fits on T − %.4g N·m failed; the offset (ratio %.3g) stays in "
                "the Coulomb levels",
                t_l, load.offset_ratio);
  load.decision = text;
  f.positive = fit_direction(plateaus, 1, options);
  f.negative = fit_direction(plateaus, -1, options);
  return f;
}

}  // namespace drivecal::identify
