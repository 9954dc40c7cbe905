#include "drivecal/compensator/compensator_design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <optional>
#include <sstream>

#include "drivecal/compensator/balanced_reduction.hpp"
#include "drivecal/compensator/modal_realisation.hpp"
#include "drivecal/compensator/noise_gain.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::compensator {
namespace {

constexpr double kMinStaticGain = 0.1;         // |G(0)| below this: T_c (nearly) unobservable
constexpr double kTieBreakHzPerGain = 1e-3;    // equal bandwidths: prefer the lower noise gain
constexpr double kPenalty = 1e6;               // score of infeasible points is below −kPenalty
constexpr double kLocalRadius = 1.0;           // COBYLA stays within ±1 decade of the global best
constexpr double kLocalInitialStep = 0.05;     // decades (x, log10 f_c) and units of Q
constexpr double kLocalTolerance = 1e-4;       // decades, units of Q
constexpr std::size_t kKalmanCacheSize = 256;  // DARE solutions kept by log10(q/r)
// The band limit's grid: the noise limit is looked for in [x₀ − below, x₀ + above] (x₀ the best
// x without band limit), located to the tolerance, and the bandwidth evaluated there and one and
// two steps below (decades).
constexpr double kNoiseLimitBelow = 3.0;
constexpr double kNoiseLimitAbove = 6.0;
constexpr double kNoiseLimitTolerance = 2e-3;
constexpr double kNoiseLimitStep = 0.25;
constexpr double kFinalNoiseLimitTolerance = 1e-6;

// The tuned parameters: x = log10(q/r), and with the band limit log10 f_c and Q.
struct Parameters {
  double x = 0.0;
  double corner_hz = 0.0;  // 0: no band limit
  double quality = 0.0;
};

// Evaluates parameter points, keeps the trace and the best feasible point.
class Tuner {
 public:
  Tuner(const AugmentedModel& model, const modal::ModalModel& fit, double r,
        const CompensatorOptions& options, const MeasuredFrfCheck* measured)
      : model_(model), fit_(fit), r_(r), options_(options), measured_(measured) {}

  // p = (x) or (x, log10 f_c, Q).
  Parameters parameters(const std::vector<double>& p) const {
    Parameters q;
    q.x = p[0];
    if (p.size() == 3) {
      q.corner_hz = std::pow(10.0, p[1]);
      q.quality = p[2];
    }
    return q;
  }

  const KalmanDesign& kalman(double x) {
    const auto it = cache_.find(x);
    if (it != cache_.end()) return it->second;
    if (cache_.size() >= kKalmanCacheSize) cache_.clear();
    return cache_.emplace(x, design_kalman(model_, {r_ * std::pow(10.0, x), r_}, options_.dare))
        .first->second;
  }

  // The exported compensator of a parameter point: (K4), then (F1).
  DiscreteStateSpace compensator(const Parameters& q) {
    const KalmanDesign& design = kalman(q.x);
    if (q.corner_hz <= 0.0) return design.compensator;
    return series(design.compensator, output_low_pass(q.corner_hz, q.quality,
                                                      options_.output_filter.second_section_ratio,
                                                      model_.sample_time_s));
  }

  // Whether the noise limit holds at p (no bandwidth scan, not traced).
  bool within_noise_limit(const std::vector<double>& p) {
    const Parameters q = parameters(p);
    if (!kalman(q.x).dare.converged) return false;
    return noise_rms_gain(compensator(q)) <= options_.max_noise_rms_gain;
  }

  const TuningPoint& evaluate(const std::vector<double>& p) {
    if (last_ && last_p_ == p) return *last_;
    const Parameters q = parameters(p);
    TuningPoint point;
    point.log10_noise_ratio = q.x;
    point.output_filter_corner_hz = q.corner_hz;
    point.output_filter_quality = q.quality;
    point.dare_converged = kalman(q.x).dare.converged;
    if (point.dare_converged) {
      const DiscreteStateSpace c = compensator(q);
      point.noise_rms_gain = noise_rms_gain(c);
      point.bandwidth_hz = compensated_bandwidth_hz(
          c, [this](double f) { return fit_.evaluate(f); }, options_.bandwidth);
      point.feasible = point.noise_rms_gain <= options_.max_noise_rms_gain;
      // The measured FRF limits the design where |C·H1| leaves the band at a reliable point below
      // the bandwidth on the fit (checked for feasible points only: the others score below).
      if (point.feasible && measured_) {
        const MeasuredValidation v = measured_->check(c, true);
        if (v.left_band && v.bandwidth_hz < point.bandwidth_hz) {
          point.measured_bandwidth_hz = v.bandwidth_hz;
        }
      }
    }
    trace_.push_back(point);
    if (point.feasible && (!best_ || score(point) > score(*best_))) {
      best_ = point;
      best_p_ = p;
    }
    last_ = point;
    last_p_ = p;
    return *last_;
  }

  // DIRECT-L's objective: feasible points score their bandwidth, infeasible ones below all of them.
  double score(const TuningPoint& p) const {
    if (!p.dare_converged) return -10.0 * kPenalty;
    if (!p.feasible) return -kPenalty * (1.0 + p.noise_rms_gain / options_.max_noise_rms_gain);
    return p.tuned_bandwidth_hz() - kTieBreakHzPerGain * p.noise_rms_gain;
  }
  double constraint(const TuningPoint& p) const {
    if (!p.dare_converged) return kPenalty;
    return p.noise_rms_gain - options_.max_noise_rms_gain;
  }

  const std::optional<TuningPoint>& best() const { return best_; }
  const std::vector<double>& best_parameters() const { return best_p_; }
  std::vector<TuningPoint>& trace() { return trace_; }

 private:
  const AugmentedModel& model_;
  const modal::ModalModel& fit_;
  double r_;
  const CompensatorOptions& options_;
  const MeasuredFrfCheck* measured_;  // null: the fit alone
  std::map<double, KalmanDesign> cache_;
  std::vector<TuningPoint> trace_;
  std::optional<TuningPoint> best_;
  std::vector<double> best_p_;
  std::optional<TuningPoint> last_;
  std::vector<double> last_p_;
};

double global_objective(const std::vector<double>& x, std::vector<double>&, void* data) {
  auto* tuner = static_cast<Tuner*>(data);
  return tuner->score(tuner->evaluate(x));
}
double local_objective(const std::vector<double>& x, std::vector<double>&, void* data) {
  auto* tuner = static_cast<Tuner*>(data);
  const TuningPoint& p = tuner->evaluate(x);
  return p.dare_converged ? p.tuned_bandwidth_hz() - kTieBreakHzPerGain * p.noise_rms_gain
                          : -kPenalty;
}
double local_constraint(const std::vector<double>& x, std::vector<double>&, void* data) {
  auto* tuner = static_cast<Tuner*>(data);
  return tuner->constraint(tuner->evaluate(x));
}

// Runs an NLopt optimisation; its own stopping reasons (round-off, limits) are not errors here,
// since the tuner keeps the best feasible point it has seen.
void run(nlopt::opt& optimiser, std::vector<double> start) {
  double value = 0.0;
  try {
    optimiser.optimize(start, value);
  } catch (const nlopt::roundoff_limited&) {
  } catch (const nlopt::forced_stop&) {
  } catch (const std::runtime_error&) {  // NLopt's generic failure: keep the trace
  }
}

}  // namespace

void CompensatorOptions::validate() const {
  if (!(sample_time_s > 0.0) || !std::isfinite(sample_time_s)) {
    throw InputError("must be positive and finite", "CompensatorOptions.sample_time_s");
  }
  if (!(max_noise_rms_gain > 0.0) || !std::isfinite(max_noise_rms_gain)) {
    throw InputError("must be positive and finite", "CompensatorOptions.max_noise_rms_gain");
  }
  if (!std::isfinite(min_log10_noise_ratio) || !std::isfinite(max_log10_noise_ratio) ||
      !(min_log10_noise_ratio < max_log10_noise_ratio)) {
    throw InputError("must be finite with min < max",
                     "CompensatorOptions.min_log10_noise_ratio/max_log10_noise_ratio");
  }
  if (global_evaluations < 10) {
    throw InputError("must be at least 10", "CompensatorOptions.global_evaluations");
  }
  if (local_evaluations < 0) {
    throw InputError("must not be negative", "CompensatorOptions.local_evaluations");
  }
  bandwidth.validate();
  output_filter.validate();
  if (output_filter.enabled &&
      !(output_filter.min_corner_hz < output_filter.max_corner_fraction * 0.5 / sample_time_s)) {
    throw InputError("must be below max_corner_fraction · Nyquist",
                     "CompensatorOptions.output_filter.min_corner_hz");
  }
  if (!(design_margin >= 0.0 && design_margin < bandwidth.tolerance)) {
    throw InputError("must be in [0, bandwidth.tolerance)", "CompensatorOptions.design_margin");
  }
  if (model_band_max_hz &&
      (!(*model_band_max_hz > bandwidth.min_frequency_hz) || !std::isfinite(*model_band_max_hz))) {
    throw InputError("must be finite and above bandwidth.min_frequency_hz",
                     "CompensatorOptions.model_band_max_hz");
  }
  measured.validate();
  if (!(design_margin < measured.tolerance)) {
    throw InputError("must be below measured.tolerance", "CompensatorOptions.design_margin");
  }
  if (!(measured_tuning_significance >= 0.0) || !std::isfinite(measured_tuning_significance)) {
    throw InputError("must be finite and ≥ 0", "CompensatorOptions.measured_tuning_significance");
  }
  dare.validate();
}

std::string CompensatorResult::brief_report() const {
  std::ostringstream out;
  out << "Kalman compensator: " << compensator.states() << " states at "
      << 1.0 / compensator.sample_time_s << " Hz; bandwidth " << bandwidth_hz
      << " Hz on the fitted model"
      << (bandwidth_at_limit
              ? " (at the end of the model's band, not claimed beyond; " +
                    std::to_string(extrapolated_bandwidth_hz) + " Hz on the extrapolated fit)"
              : std::string())
      << " (uncompensated " << uncompensated_bandwidth_hz << " Hz, scan to " << bandwidth_limit_hz
      << " Hz); noise RMS gain " << noise_rms_gain << ", peak gain " << peak_gain;
  if (output_filter_corner_hz > 0) {
    out << "; band limit f_c " << output_filter_corner_hz << " Hz, Q " << output_filter_quality;
  }
  out << "; q = " << process_noise_Nm2 << " (N·m)², r = " << measurement_noise_Nm2 << " (N·m)², "
      << trace.size() << " evaluations; plant " << model_states << " states, balanced to "
      << reduced_states << " (|ΔG| ≤ " << reduction_error_bound << "); "
      << design.dare.brief_report();
  if (measured) out << "; on the measured FRF: " << measured->brief_report();
  return out.str();
}

namespace {

// The design of design_compensator; `measured` (may be null) is the check on the measured FRF.
CompensatorResult design(const modal::ModalModel& model, double noise_psd_Nm2_per_Hz,
                         const CompensatorOptions& options, const frf::FrfData* measured) {
  options.validate();
  if (!(noise_psd_Nm2_per_Hz > 0.0) || !std::isfinite(noise_psd_Nm2_per_Hz)) {
    throw InputError("the measurement noise PSD must be positive and finite",
                     "design_compensator: noise_psd_Nm2_per_Hz",
                     "measure the noise of the disturbance torque before the hits");
  }
  const double static_gain = model.static_gain();
  if (!(std::abs(static_gain) >= kMinStaticGain)) {
    throw InputError("the fitted model's static gain G(0) = " + std::to_string(static_gain) +
                         " is too small: the load torque is unobservable at low frequency",
                     "design_compensator",
                     "G = T_m/T_c is 1 at 0 Hz for a drive with integral action");
  }
  const double nyquist_hz = 0.5 / options.sample_time_s;
  // The tuning scans the fit up to the end of the scan (Nyquist); the reported bandwidth is
  // claimed only up to the model's band (model_band_max_hz, docs/compensator.md §7).
  CompensatorOptions tuning = options;
  const double full_scan_end_hz = options.bandwidth.max_frequency_hz.value_or(nyquist_hz);
  tuning.bandwidth.max_frequency_hz = full_scan_end_hz;
  tuning.bandwidth.validate();
  double scan_end_hz = full_scan_end_hz;
  if (options.model_band_max_hz) scan_end_hz = std::min(scan_end_hz, *options.model_band_max_hz);
  BandwidthOptions claim = tuning.bandwidth;
  claim.max_frequency_hz = scan_end_hz;
  // The tuning keeps the design margin inside the criterion's band (T3).
  CompensatorOptions margin = tuning;
  margin.bandwidth.tolerance = options.bandwidth.tolerance - options.design_margin;

  // (R1)–(R2), (D1), then balanced coordinates without the (numerically) unobservable or
  // uncontrollable states, then (K2).
  const DiscreteStateSpace plant = discretise_zoh(realise(model), options.sample_time_s);
  const BalancedReduction reduced = balanced_truncation(plant);
  const AugmentedModel augmented = augment(reduced.system);
  const double r = noise_psd_Nm2_per_Hz * nyquist_hz;  // (T1)
  // The check on the measured FRF: the contract's tolerance for the result, the tuning's (with the
  // design margin) for the tuning.
  std::optional<MeasuredFrfCheck> check, tuning_check;
  if (measured) {
    check.emplace(*measured, model, nyquist_hz, options.measured);
    if (options.tune_on_measured) {
      MeasuredValidationOptions tight = options.measured;
      tight.tolerance = options.measured.tolerance - options.design_margin;
      tight.significance = options.measured_tuning_significance;
      tuning_check.emplace(*measured, model, nyquist_hz, tight);
    }
  }
  Tuner tuner(augmented, model, r, margin, tuning_check ? &*tuning_check : nullptr);

  // Stage 1: the Kalman filter alone, x = log10(q/r) globally then locally.
  std::vector<double> lower = {options.min_log10_noise_ratio};
  std::vector<double> upper = {options.max_log10_noise_ratio};
  nlopt::opt global(nlopt::GN_DIRECT_L, 1);
  global.set_lower_bounds(lower);
  global.set_upper_bounds(upper);
  global.set_max_objective(global_objective, &tuner);
  global.set_maxeval(options.global_evaluations);
  run(global, {0.5 * (lower[0] + upper[0])});
  const auto local_search = [&](const std::vector<double>& start, const std::vector<double>& lo,
                                const std::vector<double>& hi, int evaluations) {
    const auto dimension = static_cast<unsigned>(start.size());
    std::vector<double> local_lower = lo, local_upper = hi;
    local_lower[0] = std::max(lo[0], start[0] - kLocalRadius);
    local_upper[0] = std::min(hi[0], start[0] + kLocalRadius);
    nlopt::opt local(nlopt::LN_COBYLA, dimension);
    local.set_lower_bounds(local_lower);
    local.set_upper_bounds(local_upper);
    local.set_max_objective(local_objective, &tuner);
    local.add_inequality_constraint(local_constraint, &tuner, 0.0);
    local.set_initial_step(std::vector<double>(dimension, kLocalInitialStep));
    local.set_xtol_abs(std::vector<double>(dimension, kLocalTolerance));
    local.set_maxeval(evaluations);
    run(local, start);
  };
  if (tuner.best() && options.local_evaluations > 0) {
    local_search(tuner.best_parameters(), lower, upper, options.local_evaluations);
  }

  // Stages 2 and 3: the band limit (F1). For each corner (a multiple of the Kalman filter's own
  // bandwidth) and quality of the grid, the process noise at the noise limit (the estimate's noise
  // grows with q/r) and a little below it; then locally in all three parameters from the best.
  const OutputFilterOptions& filter = options.output_filter;
  if (filter.enabled && tuner.best() && tuner.best()->bandwidth_hz > 0) {
    const double kalman_bandwidth_hz = tuner.best()->tuned_bandwidth_hz();
    const double x0 = tuner.best()->log10_noise_ratio;
    const double f_lo = filter.min_corner_hz, f_hi = filter.max_corner_fraction * nyquist_hz;
    const std::vector<double> box_lower = {options.min_log10_noise_ratio, std::log10(f_lo),
                                           filter.min_quality};
    const std::vector<double> box_upper = {options.max_log10_noise_ratio, std::log10(f_hi),
                                           filter.max_quality};
    for (double ratio : filter.corner_over_bandwidth) {
      const double corner_hz = std::clamp(ratio * kalman_bandwidth_hz, f_lo, f_hi);
      for (double quality : filter.qualities) {
        const double log_corner = std::log10(corner_hz);
        // Bisection for the largest x within the limit, in [x0 − kNoiseLimitBelow, x0 + …Above].
        double feasible = std::max(options.min_log10_noise_ratio, x0 - kNoiseLimitBelow);
        double infeasible = std::min(options.max_log10_noise_ratio, x0 + kNoiseLimitAbove);
        if (!tuner.within_noise_limit({feasible, log_corner, quality})) continue;
        if (tuner.within_noise_limit({infeasible, log_corner, quality})) feasible = infeasible;
        while (infeasible - feasible > kNoiseLimitTolerance) {
          const double mid = 0.5 * (feasible + infeasible);
          (tuner.within_noise_limit({mid, log_corner, quality}) ? feasible : infeasible) = mid;
        }
        for (double below : {0.0, kNoiseLimitStep, 2.0 * kNoiseLimitStep}) {
          tuner.evaluate({feasible - below, log_corner, quality});
        }
      }
    }
    if (tuner.best_parameters().size() == 3 && filter.local_evaluations > 0) {
      local_search(tuner.best_parameters(), box_lower, box_upper, filter.local_evaluations);
    }
  }
  // Last, with the band limit chosen: the process noise up to the noise limit if the bandwidth
  // gains by it (COBYLA stops on its step tolerance a little inside the constraint).
  if (tuner.best() && tuner.best_parameters().size() == 3) {
    const std::vector<double> p = tuner.best_parameters();
    double feasible = p[0];
    double infeasible = std::min(options.max_log10_noise_ratio, p[0] + kNoiseLimitStep);
    if (!tuner.within_noise_limit({infeasible, p[1], p[2]})) {
      while (infeasible - feasible > kFinalNoiseLimitTolerance) {
        const double mid = 0.5 * (feasible + infeasible);
        (tuner.within_noise_limit({mid, p[1], p[2]}) ? feasible : infeasible) = mid;
      }
      tuner.evaluate({feasible, p[1], p[2]});
    }
  }
  if (!tuner.best()) {
    throw InputError("no process-noise level meets the noise limit (max_noise_rms_gain " +
                         std::to_string(options.max_noise_rms_gain) + ")",
                     "design_compensator",
                     "raise CompensatorOptions.max_noise_rms_gain or lower min_log10_noise_ratio");
  }

  const TuningPoint best = *tuner.best();
  const Parameters chosen = tuner.parameters(tuner.best_parameters());
  CompensatorResult result;
  result.measurement_noise_Nm2 = r;
  result.process_noise_Nm2 = r * std::pow(10.0, best.log10_noise_ratio);
  result.design = tuner.kalman(chosen.x);
  result.compensator = tuner.compensator(chosen);
  result.output_filter_corner_hz = chosen.corner_hz;
  result.output_filter_quality = chosen.quality;
  result.design_bandwidth_hz = best.bandwidth_hz;
  result.extrapolated_bandwidth_hz = compensated_bandwidth_hz(
      result.compensator, [&model](double f) { return model.evaluate(f); }, tuning.bandwidth);
  result.bandwidth_hz = std::min(result.extrapolated_bandwidth_hz, scan_end_hz);
  result.bandwidth_limit_hz = scan_end_hz;
  result.bandwidth_at_limit = result.extrapolated_bandwidth_hz >= scan_end_hz;
  result.noise_rms_gain = best.noise_rms_gain;
  result.uncompensated_bandwidth_hz = uncompensated_bandwidth_hz(
      [&model](double f) { return model.evaluate(f); }, scan_end_hz, claim);
  result.peak_gain = peak_gain(result.compensator, tuning.bandwidth.min_frequency_hz,
                               tuning.bandwidth.points_per_decade);
  result.trace = std::move(tuner.trace());
  result.model_states = plant.states();
  result.reduced_states = reduced.system.states();
  result.reduction_error_bound = reduced.error_bound;
  if (check) result.measured = check->check(result.compensator);
  return result;
}

CompensatorOptions with_band(const modal::ModalFitResult& fit, const CompensatorOptions& options) {
  CompensatorOptions o = options;
  const double band_max_hz = fit.summary.band_max_hz;
  if (band_max_hz > 0 && (!o.model_band_max_hz || *o.model_band_max_hz > band_max_hz)) {
    o.model_band_max_hz = band_max_hz;
  }
  // The measured FRF is checked with the fit's channel delay removed (measured_validation.hpp).
  o.measured.channel_delay_s = fit.summary.channel_delay_s;
  return o;
}

}  // namespace

CompensatorResult design_compensator(const modal::ModalModel& model, double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options) {
  return design(model, noise_psd_Nm2_per_Hz, options, nullptr);
}

CompensatorResult design_compensator(const modal::ModalFitResult& fit, double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options) {
  return design(fit.model, noise_psd_Nm2_per_Hz, with_band(fit, options), nullptr);
}

CompensatorResult design_compensator(const modal::ModalFitResult& fit, const frf::FrfData& measured,
                                     double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options) {
  return design(fit.model, noise_psd_Nm2_per_Hz, with_band(fit, options), &measured);
}

}  // namespace drivecal::compensator
