#include "drivecal/identify/presliding_fit.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlopt.hpp>
#include <optional>
#include <utility>

#include "covariance_support.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/identify/level_crossing.hpp"
#include "drivecal/identify/savitzky_golay.hpp"
#include "drivecal/physics/lugre.hpp"
#include "statistics.hpp"

namespace drivecal::identify {
namespace {

// Bound on |F0| = |σ0·z(0)| in multiples of the largest breakaway level T_S.
constexpr double kInitialFrictionBound = 2.0;
// Ceres convergence: relative cost and parameter changes (the uncertainties are percent-level).
constexpr double kFunctionTolerance = 1e-8;
constexpr double kParameterTolerance = 1e-8;
// Sample rate below which the pre-sliding transitions (milliseconds) are poorly resolved.
constexpr double kRecommendedRateHz = 1000.0;
// Lower end of the dither search, relative to the fastest stroke speed (negligible drift).
constexpr double kDitherSearchRange = 1e-4;
// Strokes with fewer fit steps are left out (their F0 would absorb them).
constexpr std::size_t kMinStrokeSteps = 4;
// An angle record whose consecutive samples within the strokes repeat this often is quantised
// (a staircase at creep speed) and is reconstructed from its level crossings.
constexpr double kQuantisedRepeatFraction = 0.1;
// Resolution check: the record is re-quantised with this offset (in counts), so that the counts'
// boundaries do not coincide with the reconstruction's anchors.
constexpr double kResolutionCheckOffset = 0.37;
// The bristle damping the resolution check generates at least: σ1 = sqrt(σ0·J_e), a damping
// ratio of 1/2 of the bristle oscillator (or σ0 × 1 ms without J_e).
constexpr double kReferenceBristleTime_s = 1e-3;
// Below this gain σ1*/σ1 the check counts σ1 as unresolved (the gain is clamped to [a, 1/a]).
constexpr double kMinAttenuation = 0.1;

std::string format(const char* fmt, double a, double b = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

// One stroke cut into fit steps of length H.
struct SegmentData {
  std::vector<double> v;      // mean motor velocity over step k (angle difference / H)
  std::vector<double> y;      // ȳ_k, eq. P1
  std::vector<double> t;      // middle of step k
  std::vector<double> angle;  // angle at the middle of step k, relative to the segment start
  double step_s = 0.0;
};

// One fit step of the bristle state under an unseen dither of amplitude v_d: two half steps at
// v + v_d and v − v_d, each by physics::lugre_step (exact update L5–L7). The net motion is v·H;
// the dither only speeds up the relaxation σ0·|v|·z/g where |v| < v_d (LuGre's drift), which is
// what loop noise below the angle resolution does to the real bristles at rest and at slow
// turning. v_d = 0 is the plain exact step.
template <class T>
struct FitStep {
  T z_next;
  T mean_friction_Nm;
  T mean_dz_dt;
};
template <class T>
FitStep<T> dithered_step(const physics::DirectionalLuGreParams<T>& p, const T& z, const T& v,
                         const T& dither, const T& h) {
  if (!(dither > T(0))) {
    const physics::LuGreStep<T> s = physics::lugre_step(p, z, v, h);
    return {s.z_next, s.mean_friction_Nm, s.mean_dz_dt};
  }
  const T half = h / T(2);
  const physics::LuGreStep<T> a = physics::lugre_step(p, z, v + dither, half);
  const physics::LuGreStep<T> b = physics::lugre_step(p, a.z_next, v - dither, half);
  return {b.z_next, (a.mean_friction_Nm + b.mean_friction_Nm) / T(2),
          (a.mean_dz_dt + b.mean_dz_dt) / T(2)};
}

// Eq. P1 for one stroke: the LuGre state simulated from z(0) = F0/σ0, static map fixed, σ0, σ1
// and the dither v_d shared by all strokes and both directions. `friction` receives the mean
// friction of every step.
template <class T>
void simulate_stroke(const SegmentData& d, const physics::DirectionalLuGreParameters& map,
                     const T& sigma0, const T& sigma1, const T& dither, const T& f0, T* friction,
                     T* dz_dt = nullptr) {
  physics::DirectionalLuGreParams<T> p{map.positive.template cast<T>(),
                                       map.negative.template cast<T>()};
  p.positive.sigma0_Nm_per_rad = p.negative.sigma0_Nm_per_rad = sigma0;
  p.positive.sigma1_Nms_per_rad = p.negative.sigma1_Nms_per_rad = sigma1;
  T z = f0 / sigma0;
  const T h(d.step_s);
  for (std::size_t k = 0; k < d.v.size(); ++k) {
    const FitStep<T> step = dithered_step(p, z, T(d.v[k]), dither, h);
    friction[k] = step.mean_friction_Nm;
    if (dz_dt != nullptr) dz_dt[k] = step.mean_dz_dt;
    z = step.z_next;
  }
}

struct PreslidingResidual {
  const SegmentData* data;
  physics::DirectionalLuGreParameters map;  // static parts used

  template <class T>
  bool operator()(const T* sigma0, const T* sigma1, const T* dither, const T* f0,
                  T* residual) const {
    simulate_stroke(*data, map, sigma0[0], sigma1[0], dither[0], f0[0], residual);
    for (std::size_t k = 0; k < data->v.size(); ++k) residual[k] = T(data->y[k]) - residual[k];
    return true;
  }
};

struct SearchContext {
  const std::vector<SegmentData>* segments;
  const std::vector<double>* f0;
  physics::DirectionalLuGreParameters map;
  bool dither = false;  // x holds ln v_d as its second coordinate
};

double sum_of_squares(const SearchContext& c, double sigma0, double dither) {
  double ss = 0.0;
  std::vector<double> model;
  for (std::size_t j = 0; j < c.segments->size(); ++j) {
    const SegmentData& d = (*c.segments)[j];
    model.resize(d.v.size());
    simulate_stroke(d, c.map, sigma0, 0.0, dither, (*c.f0)[j], model.data());
    for (std::size_t k = 0; k < d.v.size(); ++k) ss += (d.y[k] - model[k]) * (d.y[k] - model[k]);
  }
  return std::isfinite(ss) ? ss : 1e300;
}

// x = (ln σ0[, ln v_d]).
double search_objective(unsigned /*n*/, const double* x, double* /*grad*/, void* context) {
  const auto* c = static_cast<const SearchContext*>(context);
  return sum_of_squares(*c, std::exp(x[0]), c->dither ? std::exp(x[1]) : 0.0);
}

// The strokes of the pre-sliding segments cut into fit steps of D samples (eq. P1).
std::vector<SegmentData> cut_strokes(const SweepSignals& s, const SweepSegmentation& seg,
                                     const std::vector<double>& angle, double inertia,
                                     std::size_t D) {
  const double h = s.step_s();
  const double H = static_cast<double>(D) * h;
  const std::size_t n = s.size();
  // The angle at the boundary between samples index − 1 and index (the torque sample k stands
  // for the mean over [t_k − h/2, t_k + h/2]).
  const auto boundary_angle = [&](std::size_t index) {
    if (index == 0) return angle[0];
    if (index >= n) return angle[n - 1];
    return 0.5 * (angle[index - 1] + angle[index]);
  };
  std::vector<SegmentData> out;
  for (const PreslidingSegment& p : seg.presliding) {
    for (const SampleRange& stroke : p.strokes) {
      const std::size_t steps = stroke.size() / D;
      if (steps < kMinStrokeSteps) continue;
      SegmentData d;
      d.step_s = H;
      const double start_angle = boundary_angle(stroke.begin);
      std::vector<double> mean_torque(steps);
      for (std::size_t k = 0; k < steps; ++k) {
        const std::size_t j0 = stroke.begin + k * D;
        d.v.push_back((boundary_angle(j0 + D) - boundary_angle(j0)) / H);
        double acc = 0.0;
        for (std::size_t j = j0; j < j0 + D; ++j) acc += s.torque_Nm[j];
        mean_torque[k] = acc / static_cast<double>(D);
        d.t.push_back(s.t_s[j0] - 0.5 * h + 0.5 * H);
        d.angle.push_back(0.5 * (boundary_angle(j0) + boundary_angle(j0 + D)) - start_angle);
      }
      for (std::size_t k = 0; k < steps; ++k) {
        const std::size_t a = k > 0 ? k - 1 : 0, b = std::min(steps - 1, k + 1);
        const double accel = b > a ? (d.v[b] - d.v[a]) / (static_cast<double>(b - a) * H) : 0.0;
        d.y.push_back(mean_torque[k] - inertia * accel);
      }
      out.push_back(std::move(d));
    }
  }
  return out;
}

// One least-squares fit of (σ0, σ1[, v_d], F0 per stroke) by Ceres from the given start.
struct Solution {
  double sigma0 = 0.0, sigma1 = 0.0, dither = 0.0;
  std::vector<double> f0;
  bool usable = false;
  std::string message;
  std::optional<Eigen::MatrixXd> covariance;  // of (σ0, σ1), unscaled
  // Of (σ0, σ1), cluster-robust with the strokes as clusters (absolute, needs no scaling).
  std::optional<Eigen::MatrixXd> cluster_covariance;
};

Solution solve(const std::vector<SegmentData>& strokes,
               const physics::DirectionalLuGreParameters& map, Solution start, double sigma0_lo,
               double sigma0_hi, double dither_hi, bool fit_dither, double f0_bound,
               int max_iterations, bool with_covariance) {
  Solution x = std::move(start);
  ceres::Problem problem;
  std::vector<std::vector<ceres::ResidualBlockId>> clusters;
  for (std::size_t j = 0; j < strokes.size(); ++j) {
    clusters.push_back({});
    clusters.back().push_back(problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PreslidingResidual, ceres::DYNAMIC, 1, 1, 1, 1>(
            new PreslidingResidual{&strokes[j], map}, static_cast<int>(strokes[j].v.size())),
        nullptr, &x.sigma0, &x.sigma1, &x.dither, &x.f0[j]));
    problem.SetParameterLowerBound(&x.f0[j], 0, -f0_bound);
    problem.SetParameterUpperBound(&x.f0[j], 0, f0_bound);
  }
  problem.SetParameterLowerBound(&x.sigma0, 0, sigma0_lo);
  problem.SetParameterUpperBound(&x.sigma0, 0, sigma0_hi);
  problem.SetParameterLowerBound(&x.sigma1, 0, 0.0);
  if (fit_dither) {
    problem.SetParameterLowerBound(&x.dither, 0, 0.0);
    problem.SetParameterUpperBound(&x.dither, 0, dither_hi);
  } else {
    x.dither = 0.0;
    problem.SetParameterBlockConstant(&x.dither);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;  // eliminates the per-stroke F0
  so.max_num_iterations = max_iterations;
  so.function_tolerance = kFunctionTolerance;
  so.parameter_tolerance = kParameterTolerance;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  x.usable = summary.IsSolutionUsable();
  x.message = summary.message;
  if (x.usable && with_covariance) {
    // A dither at its bound (0: none seen) has a degenerate column: hold it.
    if (x.dither <= 0.0) problem.SetParameterBlockConstant(&x.dither);
    x.covariance = detail::covariance(problem, {&x.sigma0, &x.sigma1});
    std::vector<double*> blocks = {&x.sigma0, &x.sigma1};
    if (!problem.IsParameterBlockConstant(&x.dither)) blocks.push_back(&x.dither);
    for (double& f0 : x.f0) blocks.push_back(&f0);
    x.cluster_covariance = detail::cluster_robust_covariance(problem, blocks, clusters, 2);
  }
  return x;
}

}  // namespace

void PreslidingOptions::validate() const {
  const auto fail = [](const char* field, const char* what) {
    throw InputError(what, std::string("PreslidingOptions.") + field);
  };
  if (!(max_fit_rate_hz > 0.0) || !std::isfinite(max_fit_rate_hz)) {
    fail("max_fit_rate_hz", "must be positive");
  }
  if (!(smoothing_window_s > 0.0) || !std::isfinite(smoothing_window_s)) {
    fail("smoothing_window_s", "must be positive");
  }
  if (!(sigma0_search_decades >= 0.0) || !std::isfinite(sigma0_search_decades)) {
    fail("sigma0_search_decades", "must be non-negative");
  }
  if (global_evaluations < 10) fail("global_evaluations", "must be at least 10");
  if (max_iterations < 1) fail("max_iterations", "must be positive");
  if (max_series_points < 1) fail("max_series_points", "must be positive");
}

std::string PreslidingFit::report() const {
  if (!identified) return "pre-sliding: σ0, σ1 not identified (" + reason + ")\n";
  std::string r = format("pre-sliding: σ0 %.5g ± %.2g N·m/rad, ", sigma0_Nm_per_rad.value,
                         sigma0_Nm_per_rad.std);
  r += format("σ1 %.4g ± %.2g N·m·s/rad", sigma1_Nms_per_rad.value, sigma1_Nms_per_rad.std);
  r += format(" (correlation %.2f); %.0f segments, ", correlation, segments);
  r += format("%.0f strokes, ", strokes);
  r += format("%.0f steps at %.4g Hz, ", steps, fit_rate_hz);
  r += format("RMS %.3g N·m, τ %.3g steps; ", rms_residual_Nm, autocorrelation_samples);
  r += format("σ0 ± %.2g statistical (scaled %.2g, ", sigma0_statistical_std, sigma0_scaled_std);
  r += format("between strokes %.2g), ± %.2g method; ", sigma0_stroke_std, sigma0_method_std);
  r += format("σ1 ± %.2g statistical (scaled %.2g, ", sigma1_statistical_std, sigma1_scaled_std);
  r += format("between strokes %.2g), ± %.2g method; ", sigma1_stroke_std, sigma1_method_std);
  if (alternative_angle_weight > 0.0 || repeated_angle_fraction >= kQuantisedRepeatFraction) {
    r += angle_from_level_crossings ? "angle from level crossings" : "angle as recorded";
    r += format(" (%.0f %% repeated samples; the other: σ0 %.5g, ", 100.0 * repeated_angle_fraction,
                alternative_sigma0_Nm_per_rad);
    r += format("σ1 %.4g, ", alternative_sigma1_Nms_per_rad);
    r += format("RMS %.3g N·m, weight %.2g); ", alternative_rms_residual_Nm,
                alternative_angle_weight);
  }
  if (resolution_sigma1_generated > 0.0) {
    r += format("resolution check: σ1 %.3g seen of %.3g", resolution_sigma1_seen,
                resolution_sigma1_generated);
    r += format(" (attenuation %.2f), σ0 ± %.2g; ", sigma1_attenuation, sigma0_resolution_std);
  }
  if (dither_velocity_rad_per_s > 0.0)
    r += format("dither %.3g rad/s; ", dither_velocity_rad_per_s);
  r += format("ζ %.3g (passivity limit %.3g)\n", damping_ratio, passivity_damping_limit);
  for (const std::string& w : warnings) r += "  warning: " + w + "\n";
  return r;
}

namespace {

// What the fit of one angle reconstruction gives (the fields of PreslidingFit it fills, plus the
// sum of squares and the solution for the comparison of reconstructions).
struct AngleFit {
  bool ok = false;
  PreslidingFit fit;
  double sum_of_squares = 0.0;
  // Σ_j n_j·ln(S_j/n_j) over the strokes (S_j the stroke's sum of squares, n_j its steps): −2×
  // the log-likelihood, up to a constant, with a residual variance of its own per stroke.
  double stroke_log_variance = 0.0;
  std::size_t steps = 0;
  Solution solution;
  std::vector<std::vector<double>> residuals;  // per stroke and step
};

// Eq. P1 fitted on the strokes cut from `angle` (already smoothed): global start, Ceres, the
// statistical std (scaled covariance and between strokes) and the half-rate method part.
AngleFit fit_angle(const SweepSignals& s, const SweepSegmentation& seg,
                   const std::vector<double>& angle, const physics::DirectionalLuGreParameters& map,
                   double inertia, std::size_t D, const PreslidingOptions& o) {
  AngleFit out;
  PreslidingFit& f = out.fit;
  const double g_max = std::max(map.positive.static_Nm, map.negative.static_Nm);
  const double f0_bound = kInitialFrictionBound * g_max;
  const std::vector<SegmentData> strokes = cut_strokes(s, seg, angle, inertia, D);
  if (strokes.empty()) {
    f.reason = "pre-sliding strokes too short to fit";
    return out;
  }
  double largest_stroke = 0.0, v_peak = 0.0;
  for (const PreslidingSegment& p : seg.presliding)
    largest_stroke = std::max(largest_stroke, p.max_stroke_rad);
  for (const SegmentData& d : strokes) {
    for (double v : d.v) v_peak = std::max(v_peak, std::abs(v));
  }
  Solution start;
  for (const SegmentData& d : strokes)
    start.f0.push_back(std::clamp(d.y.front(), -f0_bound, f0_bound));

  // Global start for σ0 (and v_d): DIRECT-L over the logarithms, σ1 = 0, F0 from each stroke's
  // first torque. σ0's range: the torque per largest stroke to the torque per angle count;
  // v_d's: from negligible to the fastest stroke speed.
  const double resolution = std::max(seg.angle_resolution_rad, 1e-12);
  const double sigma0_lo =
      g_max / std::max(largest_stroke, resolution) * std::pow(10.0, -o.sigma0_search_decades);
  const double sigma0_hi = g_max / resolution * std::pow(10.0, o.sigma0_search_decades);
  const double dither_hi = std::max(v_peak, 1e-9);
  const double dither_lo = kDitherSearchRange * dither_hi;
  SearchContext context{&strokes, &start.f0, map, o.fit_dither};
  const unsigned dims = o.fit_dither ? 2u : 1u;
  std::vector<double> x = {0.5 * (std::log(sigma0_lo) + std::log(sigma0_hi))};
  std::vector<double> lower = {std::log(sigma0_lo)}, upper = {std::log(sigma0_hi)};
  if (o.fit_dither) {
    x.push_back(std::log(dither_lo));
    lower.push_back(std::log(dither_lo));
    upper.push_back(std::log(dither_hi));
  }
  double best = search_objective(dims, x.data(), nullptr, &context);
  try {
    nlopt::opt opt(nlopt::GN_DIRECT_L, dims);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(search_objective, &context);
    opt.set_maxeval(static_cast<int>(dims) * o.global_evaluations);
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
  start.sigma0 = std::exp(x[0]);
  start.dither = o.fit_dither ? std::exp(x[1]) : 0.0;
  // σ1 start: linear least squares of the σ1 = 0 residual on the mean dz/dt.
  {
    double a = 0.0, b = 0.0;
    std::vector<double> model, dz;
    for (std::size_t j = 0; j < strokes.size(); ++j) {
      const SegmentData& d = strokes[j];
      model.resize(d.v.size());
      dz.resize(d.v.size());
      simulate_stroke(d, map, start.sigma0, 0.0, start.dither, start.f0[j], model.data(),
                      dz.data());
      for (std::size_t k = 0; k < d.v.size(); ++k) {
        a += (d.y[k] - model[k]) * dz[k];
        b += dz[k] * dz[k];
      }
    }
    start.sigma1 = b > 0.0 ? std::max(0.0, a / b) : 0.0;
  }
  const Solution x1 = solve(strokes, map, start, sigma0_lo, sigma0_hi, dither_hi, o.fit_dither,
                            f0_bound, o.max_iterations, true);
  if (!x1.usable) {
    f.reason = "refinement failed: " + x1.message;
    return out;
  }

  // Residuals, variance, autocorrelation; the covariance is scaled by both.
  std::vector<std::vector<double>> residuals(strokes.size());
  std::vector<PreslidingSample> series;
  double ss = 0.0;
  std::size_t total = 0, longest = 0;
  std::vector<double> model;
  for (std::size_t j = 0; j < strokes.size(); ++j) {
    const SegmentData& d = strokes[j];
    model.resize(d.v.size());
    simulate_stroke(d, map, x1.sigma0, x1.sigma1, x1.dither, x1.f0[j], model.data());
    double stroke_ss = 0.0;
    for (std::size_t k = 0; k < d.v.size(); ++k) {
      const double r = d.y[k] - model[k];
      residuals[j].push_back(r);
      series.push_back({d.t[k], d.angle[k], d.y[k], model[k]});
      stroke_ss += r * r;
    }
    ss += stroke_ss;
    const auto n_j = static_cast<double>(d.v.size());
    out.stroke_log_variance += n_j * std::log(std::max(stroke_ss, 1e-300) / n_j);
    total += d.v.size();
    longest = std::max(longest, d.v.size());
  }
  const double variance = ss / static_cast<double>(std::max<std::size_t>(total, 4) - 3);
  std::vector<std::span<const double>> spans(residuals.begin(), residuals.end());
  f.autocorrelation_samples = detail::integrated_autocorrelation_time(spans, longest / 2);
  const double scale = variance * f.autocorrelation_samples;
  const auto& cov = x1.covariance;
  f.sigma0_scaled_std = cov ? std::sqrt((*cov)(0, 0) * scale) : INFINITY;
  f.sigma1_scaled_std = cov ? std::sqrt((*cov)(1, 1) * scale) : INFINITY;
  const auto& ccov = x1.cluster_covariance;
  f.sigma0_stroke_std = ccov ? std::sqrt(std::max(0.0, (*ccov)(0, 0))) : 0.0;
  f.sigma1_stroke_std = ccov ? std::sqrt(std::max(0.0, (*ccov)(1, 1))) : 0.0;
  f.sigma0_statistical_std = std::max(f.sigma0_scaled_std, f.sigma0_stroke_std);
  f.sigma1_statistical_std = std::max(f.sigma1_scaled_std, f.sigma1_stroke_std);
  f.correlation = cov ? (*cov)(0, 1) / std::sqrt((*cov)(0, 0) * (*cov)(1, 1)) : 0.0;
  if (!cov) f.warnings.push_back("singular covariance: σ0 and σ1 cannot be told apart");

  // Method uncertainty: the same fit at half the step rate. How much the result moves tells how
  // well the record resolves the bristle transitions.
  const std::vector<SegmentData> coarse = cut_strokes(s, seg, angle, inertia, 2 * D);
  if (!coarse.empty()) {
    Solution start2;
    start2.sigma0 = x1.sigma0;
    start2.sigma1 = x1.sigma1;
    start2.dither = x1.dither;
    for (const SegmentData& d : coarse)
      start2.f0.push_back(std::clamp(d.y.front(), -f0_bound, f0_bound));
    const Solution x2 = solve(coarse, map, start2, sigma0_lo, sigma0_hi, dither_hi, o.fit_dither,
                              f0_bound, o.max_iterations, false);
    if (x2.usable) {
      f.sigma0_half_rate_std = std::abs(x2.sigma0 - x1.sigma0);
      f.sigma1_half_rate_std = std::abs(x2.sigma1 - x1.sigma1);
    }
  } else {
    f.warnings.push_back("strokes too short for the half-rate check: no method uncertainty");
  }
  f.sigma0_Nm_per_rad.value = x1.sigma0;
  f.sigma1_Nms_per_rad.value = x1.sigma1;
  f.dither_velocity_rad_per_s = x1.dither;
  if (x1.sigma0 <= sigma0_lo * 1.0001 || x1.sigma0 >= sigma0_hi * 0.9999) {
    f.warnings.push_back("σ0 at the end of its search range: the segment does not resolve it");
    f.sigma0_at_search_limit = true;
  }
  f.initial_friction_Nm = x1.f0;
  f.rms_residual_Nm = std::sqrt(ss / static_cast<double>(total));
  f.strokes = static_cast<int>(strokes.size());
  f.steps = static_cast<int>(total);
  const std::size_t stride =
      std::max<std::size_t>(1, (series.size() + static_cast<std::size_t>(o.max_series_points) - 1) /
                                   static_cast<std::size_t>(o.max_series_points));
  for (std::size_t k = 0; k < series.size(); k += stride) f.series.push_back(series[k]);
  out.sum_of_squares = ss;
  out.steps = total;
  out.solution = x1;
  out.residuals = std::move(residuals);
  out.ok = true;
  return out;
}

// The resolution check (docs/friction-identification.md, "Pre-sliding"): does the measurement
// chain (position counts → reconstruction → smoothing → fit) see σ1? The fitted model, with
// σ1 = sigma1_generated, predicts the torque of every step on the angle the fit used, θ̂ (the
// fit's residuals added, so the noise keeps its level and correlation); θ̂ is recorded again in
// counts of `resolution` (offset by a fixed fraction of a count), reconstructed the same way, and
// fitted from the known values. Returns (σ0*, σ1*) of that fit, or nullopt.
std::optional<std::pair<double, double>> resolution_check(
    const SweepSignals& s, const SweepSegmentation& seg, const std::vector<double>& angle,
    bool crossings, const SavitzkyGolay& smoother, const physics::DirectionalLuGreParameters& map,
    std::size_t D, const AngleFit& fitted, double sigma1_generated, double resolution,
    const PreslidingOptions& o) {
  const Solution& x = fitted.solution;
  const std::vector<SegmentData> strokes = cut_strokes(s, seg, angle, 0.0, D);
  if (strokes.size() != fitted.residuals.size() || !(resolution > 0.0)) return std::nullopt;
  std::vector<std::vector<double>> generated(strokes.size());
  for (std::size_t j = 0; j < strokes.size(); ++j) {
    const SegmentData& d = strokes[j];
    if (fitted.residuals[j].size() != d.v.size()) return std::nullopt;
    generated[j].resize(d.v.size());
    simulate_stroke(d, map, x.sigma0, sigma1_generated, x.dither, x.f0[j], generated[j].data());
    for (std::size_t k = 0; k < d.v.size(); ++k) generated[j][k] += fitted.residuals[j][k];
  }
  std::vector<double> recorded(angle.size());
  for (std::size_t k = 0; k < angle.size(); ++k) {
    recorded[k] = std::round(angle[k] / resolution + kResolutionCheckOffset) * resolution;
  }
  const std::vector<double> again =
      smoother.apply(crossings ? level_crossing_interpolation(recorded) : recorded, 0, s.step_s());
  std::vector<SegmentData> strokes2 = cut_strokes(s, seg, again, 0.0, D);
  if (strokes2.size() != strokes.size()) return std::nullopt;
  for (std::size_t j = 0; j < strokes2.size(); ++j) {
    if (strokes2[j].y.size() != generated[j].size()) return std::nullopt;
    strokes2[j].y = generated[j];
  }
  const double g_max = std::max(map.positive.static_Nm, map.negative.static_Nm);
  Solution start = x;
  start.sigma1 = sigma1_generated;
  const Solution x2 =
      solve(strokes2, map, start, x.sigma0 * 1e-3, x.sigma0 * 1e3, std::max(10.0 * x.dither, 1e-9),
            o.fit_dither, kInitialFrictionBound * g_max, o.max_iterations, false);
  if (!x2.usable) return std::nullopt;
  return std::make_pair(x2.sigma0, x2.sigma1);
}

}  // namespace

PreslidingFit fit_presliding(const SweepSignals& s, const SweepSegmentation& seg,
                             const StaticFrictionFit& friction, std::optional<double> inertia_kgm2,
                             const PreslidingOptions& o) {
  o.validate();
  PreslidingFit f;
  if (seg.presliding.empty()) {
    f.reason = "the run has no pre-sliding segment (small reversals around standstill)";
    return f;
  }
  if (!friction.any_identified()) {
    f.reason = "no static friction map (the bristle model needs g(v))";
    return f;
  }
  if (!seg.angle_from_position) {
    f.reason =
        "the run has no position dataset: the integral of the recorded velocity is not "
        "precise enough for bristle deflections of micro-radians";
    return f;
  }
  if (seg.angle_rad.size() != s.size()) {
    f.reason = "segmentation does not belong to these signals";
    return f;
  }
  std::vector<std::string> warnings;
  if (!friction.positive.identified || !friction.negative.identified) {
    warnings.push_back("static map of one direction only: the other direction is assumed equal");
  }
  double inertia = 0.0;
  if (inertia_kgm2 && *inertia_kgm2 > 0.0) {
    inertia = *inertia_kgm2;
  } else {
    warnings.push_back("no inertia: the J_e·dΩ/dt term is left out");
  }
  const physics::DirectionalLuGreParameters map = friction.lugre(1.0, 0.0);

  // Fit steps of D samples; the angle smoothed (zero phase) against its quantisation. The torque
  // stays raw: its noise is white and the model is nonlinear, so smoothing it would not commute
  // with the model.
  const auto D =
      static_cast<std::size_t>(std::max(1.0, std::floor(s.sample_rate_hz / o.max_fit_rate_hz)));
  if (s.sample_rate_hz < kRecommendedRateHz) {
    warnings.push_back(
        format("sampled at %.4g Hz: below %.4g Hz the bristle transitions are "
               "barely resolved and σ0, σ1 may be biased beyond their std",
               s.sample_rate_hz, kRecommendedRateHz));
  }
  const int m = SavitzkyGolay::half_width_for(o.smoothing_window_s, s.sample_rate_hz, 2);
  const SavitzkyGolay smoother(m, 2, 0);
  std::vector<SampleRange> stroke_ranges;
  for (const PreslidingSegment& p : seg.presliding)
    stroke_ranges.insert(stroke_ranges.end(), p.strokes.begin(), p.strokes.end());
  const double repeated = repeated_sample_fraction(seg.angle_rad, stroke_ranges);

  // The recorded staircase, and for a quantised record its level-crossing reconstruction
  // (level_crossing.hpp). Which one describes the unseen angle better is decided by the data:
  // the fit explaining the torque better wins. Strokes differ in their residual level (creep
  // reversals against the faster moves at the end of a segment, several times larger), so the
  // comparison gives every stroke a residual variance of its own: with L = Σ_j n_j·ln(S_j/n_j),
  // the likelihood ratio of the two is exp(−(L_best − L_other)/(2τ)) (τ: n_j/τ independent
  // residuals per stroke), the other's weight
  //   w = 1/(1 + exp((L_other − L_best)/(2τ))),
  // and its result enters the method part as sqrt(w(1 − w))·|Δ| (the spread of the two-model
  // average).
  const bool quantised = repeated >= kQuantisedRepeatFraction;
  std::vector<double> best_angle = smoother.apply(seg.angle_rad, 0, s.step_s());
  AngleFit best = fit_angle(s, seg, best_angle, map, inertia, D, o);
  AngleFit other;
  bool crossings_best = false;
  if (quantised) {
    std::vector<double> crossing_angle =
        smoother.apply(level_crossing_interpolation(seg.angle_rad), 0, s.step_s());
    AngleFit crossings = fit_angle(s, seg, crossing_angle, map, inertia, D, o);
    if (crossings.ok && (!best.ok || crossings.stroke_log_variance < best.stroke_log_variance)) {
      std::swap(best, crossings);
      std::swap(best_angle, crossing_angle);
      crossings_best = true;
    }
    other = std::move(crossings);
  }
  if (!best.ok) {
    best.fit.warnings.insert(best.fit.warnings.begin(), warnings.begin(), warnings.end());
    best.fit.segments = static_cast<int>(seg.presliding.size());
    return best.fit;
  }
  f = std::move(best.fit);
  f.warnings.insert(f.warnings.begin(), warnings.begin(), warnings.end());
  f.segments = static_cast<int>(seg.presliding.size());
  f.fit_rate_hz = s.sample_rate_hz / static_cast<double>(D);
  f.repeated_angle_fraction = repeated;
  f.angle_from_level_crossings = crossings_best;
  if (other.ok) {
    const double log_ratio =
        0.5 * (other.stroke_log_variance - best.stroke_log_variance) / f.autocorrelation_samples;
    const double w = 1.0 / (1.0 + std::exp(std::min(log_ratio, 700.0)));
    const double spread = std::sqrt(w * (1.0 - w));
    f.alternative_angle_weight = w;
    f.alternative_sigma0_Nm_per_rad = other.solution.sigma0;
    f.alternative_sigma1_Nms_per_rad = other.solution.sigma1;
    f.alternative_rms_residual_Nm =
        std::sqrt(other.sum_of_squares / static_cast<double>(other.steps));
    f.sigma0_reconstruction_std = spread * std::abs(other.solution.sigma0 - best.solution.sigma0);
    f.sigma1_reconstruction_std = spread * std::abs(other.solution.sigma1 - best.solution.sigma1);
  }
  // Resolution check of a quantised record: how much the measurement chain scales σ1
  // (a = σ1*/σ1_gen) and moves σ0. An estimate seen through a chain of gain a stands for a true
  // value of about σ1/a: the method part gets σ1·|1/a − 1|, the statistical part is scaled by
  // 1/a where a < 1 (a clamped to [0.1, 10]); σ0 gets the change |σ0* − σ0|.
  if (quantised) {
    const double sigma1_reference = inertia > 0.0 ? std::sqrt(best.solution.sigma0 * inertia)
                                                  : best.solution.sigma0 * kReferenceBristleTime_s;
    const double sigma1_generated = std::max(best.solution.sigma1, sigma1_reference);
    const auto check = resolution_check(s, seg, best_angle, crossings_best, smoother, map, D, best,
                                        sigma1_generated, seg.angle_resolution_rad, o);
    if (check) {
      f.resolution_sigma1_generated = sigma1_generated;
      f.resolution_sigma1_seen = check->second;
      f.sigma1_attenuation = check->second / sigma1_generated;
      const double a = std::clamp(f.sigma1_attenuation, kMinAttenuation, 1.0 / kMinAttenuation);
      f.sigma1_statistical_std /= std::min(a, 1.0);
      f.sigma1_resolution_std = best.solution.sigma1 * std::abs(1.0 / a - 1.0);
      f.sigma0_resolution_std = std::abs(check->first - best.solution.sigma0);
      if (f.sigma1_attenuation < kMinAttenuation) {
        f.warnings.push_back(
            format("σ1 not resolved: the resolution check sees %.3g of a bristle damping of "
                   "%.3g N·m·s/rad",
                   check->second, sigma1_generated));
      }
    } else {
      f.warnings.push_back("resolution check failed: no resolution part in the std");
    }
  }
  f.sigma0_method_std =
      std::hypot(f.sigma0_half_rate_std, f.sigma0_reconstruction_std, f.sigma0_resolution_std);
  f.sigma1_method_std =
      std::hypot(f.sigma1_half_rate_std, f.sigma1_reconstruction_std, f.sigma1_resolution_std);
  f.sigma0_Nm_per_rad.std = std::hypot(f.sigma0_statistical_std, f.sigma0_method_std);
  f.sigma1_Nms_per_rad.std = std::hypot(f.sigma1_statistical_std, f.sigma1_method_std);
  if (f.sigma0_at_search_limit) f.sigma0_Nm_per_rad.std = INFINITY;
  if (inertia > 0.0) {
    physics::LuGreParameters positive = map.positive;
    positive.sigma0_Nm_per_rad = f.sigma0_Nm_per_rad.value;
    positive.sigma1_Nms_per_rad = f.sigma1_Nms_per_rad.value;
    f.damping_ratio = (f.sigma1_Nms_per_rad.value + positive.viscous_Nms_per_rad) /
                      (2.0 * std::sqrt(f.sigma0_Nm_per_rad.value * inertia));
    f.passivity_damping_limit = physics::passivity_damping_limit(positive, inertia);
  }
  f.identified = true;
  return f;
}

}  // namespace drivecal::identify
