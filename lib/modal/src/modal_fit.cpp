#include "drivecal/modal/modal_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/modal/lscf.hpp"
#include "drivecal/modal/pole_cluster.hpp"
#include "drivecal/modal/residue_fit.hpp"
#include "drivecal/modal/weighted_frf.hpp"
#include "term_model.hpp"

namespace drivecal::modal {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Damping ratio of a mode started at an included frequency with no pole near it.
constexpr double kIncludedStartDamping = 0.05;
// A physical mode within this fraction of an edge frequency of the band is not trusted (the
// z-domain basis piles computational poles up at the upper edge).
constexpr double kBandEdgeMargin = 0.02;
// BIC cost floor relative to ½ Σ w²|H|² (a relative error of 1e-6): below it a better fit of
// noise-free data is rounding, not evidence.
constexpr double kCostFloorRelative = 1e-12;
// Lines around a mode that its local level and coherence are taken over, at least.
constexpr std::size_t kMinLocalLines = 5;
// Tolerance and iteration limit of an exploratory fit (Fitter::fit).
constexpr double kExploratoryTolerance = 1e-6;
constexpr int kExploratoryIterations = 100;
// Relative distance from a bound at which a parameter counts as on it.
constexpr double kBoundTolerance = 1e-3;
// Rounds of search, pruning and covariance check.
constexpr int kMaxSelectionRounds = 3;
// Search starts refined per added term at most (the best linear fits), see cancelling_pair.
constexpr std::size_t kSearchCandidates = 3;
// Two close damped pairs whose sum is below this fraction of their magnitudes cancel.
constexpr double kCancellationFraction = 0.5;
// Grid density of the roll-off check above the band, points per decade.
constexpr int kRolloffCheckPoints = 50;
// Coherence above which a line counts for the maximum relative error.
constexpr double kMaxErrorCoherence = 0.9;

std::string format(const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
}

// Where a term of the working model came from.
struct TermInfo {
  int cluster = -1;     // index into the clusters, −1: none
  bool forced = false;  // kept whatever its significance (user's include)
  std::string reason;
  double anchor_hz = 0;  // a mode's frequency where it was found (its refinement bounds' centre)
};

// The working model and the provenance of each of its terms.
struct Working {
  ModalModel model;
  std::vector<TermInfo> modes, pairs, reals;
  RefinementResult fit;
};

class Fitter {
 public:
  Fitter(const WeightedFrf& data, const ModalFitOptions& options) : data_(data), options_(options) {
    update_cost_floor();
  }

  // After the weights changed.
  void update_cost_floor() {
    double ref = 0;
    for (std::size_t f = 0; f < data_.size(); ++f) ref += std::norm(data_.weight[f] * data_.h[f]);
    cost_floor_ = kCostFloorRelative * 0.5 * ref;
  }

  // LSFD then Ceres for the poles of `model` (its residues ignored). An exploratory fit (a trial
  // model whose BIC decides something) stops at a looser tolerance and computes no covariance: its
  // cost is then within ~1e-6 relative of the optimum, 1e-3 in BIC.
  RefinementResult fit(const ModalModel& model, const std::vector<TermInfo>& modes,
                       bool exploratory) const {
    const ResidueFitResult linear = fit_residues(data_, model, options_.residues);
    RefinementOptions refinement = options_.refinement;
    refinement.fit_channel_delay = refinement.fit_channel_delay && !delay_fixed_;
    if (exploratory) {
      refinement.function_tolerance =
          std::max(refinement.function_tolerance, kExploratoryTolerance);
      refinement.parameter_tolerance =
          std::max(refinement.parameter_tolerance, kExploratoryTolerance);
      refinement.max_iterations = std::min(refinement.max_iterations, kExploratoryIterations);
      refinement.compute_covariance = false;
    }
    std::vector<double> anchors;
    for (const TermInfo& t : modes) anchors.push_back(t.anchor_hz);
    return refine_modal_model(data_, linear.model, options_.residues, refinement,
                              options_.clusters.max_mode_damping, anchors);
  }

  // BIC = N_eff ln(2·cost/N) + k ln N_eff with N = 2·lines and N_eff = N/κ independent
  // observations: the window correlates neighbouring lines (WeightedFrf::line_correlation), and
  // counting each line as independent would credit a term fitted to one wiggle of the noise with
  // κ times the evidence it has.
  // With the channel delay fitted, k counts it (§8a).
  double bic(const ModalModel& model, double cost, bool delay_fitted) const {
    const double n = 2.0 * static_cast<double>(data_.size());
    const double n_eff = n / data_.line_correlation;
    const double k =
        static_cast<double>(
            detail::layout_of(model, !options_.residues.constrain_static_gain).size()) +
        (delay_fitted ? 1.0 : 0.0);
    return n_eff * std::log(2.0 * std::max(cost, cost_floor_) / n) + k * std::log(n_eff);
  }

  // The mode as the data shows it: its pole shifted by the exponential window (σ_id = σ + 1/τ),
  // ζ_id and the term's magnitude at its own frequency on the windowed axis s = 1/τ + jω.
  double identified_damping(const Mode& mode) const {
    const double w = mode.omega_rad_per_s();
    const double sigma = mode.damping_ratio * w + data_.window_decay_rate_per_s;
    const double wd2 = std::max(0.0, 1.0 - mode.damping_ratio * mode.damping_ratio) * w * w;
    return sigma / std::sqrt(sigma * sigma + wd2);
  }
  double windowed_peak(const Mode& mode) const {
    return std::abs(mode.evaluate_s({data_.window_decay_rate_per_s, mode.omega_rad_per_s()}));
  }

  // Median of a per-line quantity over the mode's half-power band in the data, ω(1 ± ζ_id), and
  // over at least kMinLocalLines lines around its frequency.
  template <typename PerLine>
  double local_median(const Mode& mode, PerLine value) const {
    const double zeta = identified_damping(mode);
    const double lo = mode.frequency_hz * (1.0 - zeta);
    const double hi = mode.frequency_hz * (1.0 + zeta);
    const auto first =
        std::lower_bound(data_.frequency_hz.begin(), data_.frequency_hz.end(), mode.frequency_hz);
    std::size_t centre = static_cast<std::size_t>(first - data_.frequency_hz.begin());
    if (centre == data_.size()) --centre;
    const std::size_t half = kMinLocalLines / 2;
    std::vector<double> m;
    for (std::size_t f = 0; f < data_.size(); ++f) {
      const double fr = data_.frequency_hz[f];
      const bool in_band = fr >= lo && fr <= hi;
      const bool near_centre = f + half >= centre && f <= centre + half;
      if (in_band || near_centre) m.push_back(value(f));
    }
    std::sort(m.begin(), m.end());
    return m[m.size() / 2];
  }

  double local_level(const Mode& mode) const {
    return local_median(mode, [&](std::size_t f) { return std::abs(data_.h[f]); });
  }
  double local_coherence(const Mode& mode) const {
    return local_median(mode, [&](std::size_t f) { return data_.coherence[f]; });
  }

  // Fits keep the data's channel delay instead of refining it (the delay's significance test).
  void fix_delay(bool fixed) noexcept { delay_fixed_ = fixed; }

  // The mode's peak in the data over the FRF's level there.
  double local_contribution(const Mode& mode) const {
    const double level = local_level(mode);
    return level > 0 ? windowed_peak(mode) / level : std::numeric_limits<double>::infinity();
  }

 private:
  const WeightedFrf& data_;
  const ModalFitOptions& options_;
  double cost_floor_ = 0;
  bool delay_fixed_ = false;
};

bool near(double f, double g, double tolerance) { return std::abs(f - g) <= tolerance * g; }

std::string describe_pair(const char* what, const Mode& m) {
  return std::string(what) + format(" %.2f Hz", m.frequency_hz) +
         format(" ζ %.3f", m.damping_ratio);
}
std::string describe_real(const RealPole& p) {
  return "real pole" + format(" %.2f Hz", p.frequency_hz);
}

// Whether the last damped pair of `model` and another one form an ill-conditioned couple: poles
// closer than either's half-power width ζω (the data cannot tell them apart) and terms that largely
// cancel between them (|t₁ + t₂| < kCancellationFraction·(|t₁| + |t₂|) at the geometric mean
// frequency). Such a couple fits noise or a lower damping than the pairs may take with huge
// opposite residues, and bends G wildly outside the band.
bool cancelling_pair(const ModalModel& model) {
  if (model.damped_pairs.size() < 2) return false;
  const Mode& p = model.damped_pairs.back();
  const auto pole = [](const Mode& m) {
    const double w = m.omega_rad_per_s(), z = std::min(m.damping_ratio, 1.0);
    return std::complex<double>(-z * w, w * std::sqrt(1.0 - z * z));
  };
  for (std::size_t k = 0; k + 1 < model.damped_pairs.size(); ++k) {
    const Mode& q = model.damped_pairs[k];
    const double width = std::max(std::min(p.damping_ratio, 1.0) * p.omega_rad_per_s(),
                                  std::min(q.damping_ratio, 1.0) * q.omega_rad_per_s());
    if (std::abs(pole(p) - pole(q)) >= width) continue;
    const std::complex<double> s(0.0, std::sqrt(p.omega_rad_per_s() * q.omega_rad_per_s()));
    const std::complex<double> tp = p.evaluate_s(s), tq = q.evaluate_s(s);
    if (std::abs(tp + tq) < kCancellationFraction * (std::abs(tp) + std::abs(tq))) return true;
  }
  return false;
}

void remove_mode(Working& w, std::size_t k) {
  w.model.modes.erase(w.model.modes.begin() + static_cast<std::ptrdiff_t>(k));
  w.modes.erase(w.modes.begin() + static_cast<std::ptrdiff_t>(k));
}

}  // namespace

const char* to_string(ClusterDecision decision) noexcept {
  switch (decision) {
    case ClusterDecision::mode:
      return "mode";
    case ClusterDecision::damped_pair:
      return "damped pair";
    case ClusterDecision::real_pole:
      return "real pole";
    case ClusterDecision::rejected:
      return "rejected";
  }
  return "rejected";
}

ModalFitResult fit_modal_model(const frf::FrfData& frf_data, const ModalFitOptions& options) {
  options.validate();
  WeightedFrf data = make_weighted_frf(frf_data, options.weighting);
  const double sigma_w = data.window_decay_rate_per_s;
  const ClusterOptions& copt = options.clusters;
  const SelectionOptions& sel = options.selection;
  const double zeta_max = copt.max_mode_damping;

  ModalFitResult result;
  ModalFitSummary& summary = result.summary;
  summary.band_min_hz = data.band_min_hz;
  summary.band_max_hz = data.band_max_hz;
  summary.trusted_max_hz = data.trusted_max_hz;
  summary.lines = data.size();
  summary.window_decay_rate_per_s = sigma_w;
  summary.line_correlation = data.line_correlation;
  summary.static_gain_constrained = options.residues.constrain_static_gain;

  // 1. Poles per order (eq. L1–L5), corrected for the exponential window: λ = λ_id + 1/τ.
  const std::vector<int> orders = options.lscf.orders();
  const LscfSolver solver(data, orders.back());
  std::vector<std::vector<Pole>> poles_per_order;
  for (int n : orders) {
    std::vector<Pole> poles = solver.poles(n);
    for (Pole& p : poles) p.lambda += sigma_w;
    poles_per_order.push_back(std::move(poles));
  }

  // 2. Stabilisation diagram and clusters.
  result.diagram = classify_stabilisation(orders, poles_per_order, data.band_min_hz,
                                          data.band_max_hz, options.stabilisation);
  summary.orders = orders;
  for (int n : orders) {
    std::size_t all = 0, stable = 0;
    for (const StabilisationPole& p : result.diagram.poles) {
      if (p.order != n) continue;
      ++all;
      stable += p.stability == PoleStability::stable ? 1 : 0;
    }
    summary.poles_per_order.push_back(all);
    summary.stable_poles_per_order.push_back(stable);
  }
  const std::vector<PoleCluster> clusters = cluster_poles(result.diagram, copt);
  for (const PoleCluster& c : clusters)
    summary.clusters.push_back({c, ClusterDecision::rejected, ""});
  auto& reports = summary.clusters;
  // Records why mode k of w is dropped: in its cluster's report, or (a mode from an override or
  // the search) in the summary's list of dropped modes.
  const auto note_drop = [&](const Working& w, std::size_t k, const std::string& why) {
    if (w.modes[k].cluster >= 0) {
      reports[w.modes[k].cluster].reason = why;
    } else {
      summary.dropped_modes.push_back(
          describe_pair("mode", w.model.modes[k]) + " (" + w.modes[k].reason + "): dropped, " +
          why.substr(why.find(", but ") == std::string::npos ? 0 : why.find(", but ") + 6));
    }
  };

  // 3. Automatic choice: candidates (stable over ≥ N consecutive orders), minus the user's
  //    exclusions and physical modes at the band edges.
  const auto excluded = [&](double f) {
    for (double e : sel.exclude_frequencies_hz) {
      if (near(f, e, sel.override_frequency_tolerance)) return true;
    }
    return false;
  };
  Working work;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const PoleCluster& c = clusters[i];
    ClusterReport& r = reports[i];
    const std::string run = c.longest_stable_run >= copt.min_stable_orders
                                ? "stable over " + std::to_string(c.longest_stable_run) + " orders"
                                : "persistent in " + std::to_string(c.members) + " of " +
                                      std::to_string(c.orders_spanned) + " orders";
    if (c.kind == ClusterKind::mode && excluded(c.frequency_hz)) {
      r.reason = "excluded by the user";
      continue;
    }
    if (!c.candidate) {
      r.reason = "stable over " + std::to_string(c.longest_stable_run) + " orders < " +
                 std::to_string(copt.min_stable_orders) + ", in " + std::to_string(c.members) +
                 " of " + std::to_string(c.orders_spanned) + " orders: not persistent";
      continue;
    }
    if (c.kind == ClusterKind::mode &&
        (c.frequency_hz < data.band_min_hz * (1 + kBandEdgeMargin) ||
         c.frequency_hz > data.band_max_hz * (1 - kBandEdgeMargin))) {
      r.reason = run + ", but at the band edge";
      continue;
    }
    const TermInfo info{static_cast<int>(i), false, run, c.frequency_hz};
    switch (c.kind) {
      case ClusterKind::mode:
        work.model.modes.push_back({c.frequency_hz, c.damping_ratio, 0, 0});
        work.modes.push_back(info);
        break;
      case ClusterKind::damped_pair:
        work.model.damped_pairs.push_back({c.frequency_hz, c.damping_ratio, 0, 0});
        work.pairs.push_back(info);
        break;
      case ClusterKind::real_pole:
        if (c.damping_ratio > 0) {
          work.model.real_poles.push_back({c.frequency_hz, 0});
          work.reals.push_back(info);
        }
        break;
    }
  }

  // Overrides: a mode near each included frequency.
  const int last_order = orders.back();
  for (double fi : sel.include_frequencies_hz) {
    bool have = false;
    for (const Mode& m : work.model.modes)
      have = have || near(m.frequency_hz, fi, sel.override_frequency_tolerance);
    if (have) {
      for (std::size_t k = 0; k < work.model.modes.size(); ++k) {
        if (near(work.model.modes[k].frequency_hz, fi, sel.override_frequency_tolerance)) {
          work.modes[k].forced = true;
          work.modes[k].reason += "; included by the user";
        }
      }
      continue;
    }
    int best = -1;
    for (std::size_t i = 0; i < clusters.size(); ++i) {
      const PoleCluster& c = clusters[i];
      if (c.kind != ClusterKind::mode ||
          !near(c.frequency_hz, fi, sel.override_frequency_tolerance))
        continue;
      if (best < 0 || c.longest_stable_run > clusters[best].longest_stable_run ||
          (c.longest_stable_run == clusters[best].longest_stable_run &&
           c.members > clusters[best].members)) {
        best = static_cast<int>(i);
      }
    }
    Mode start{fi, kIncludedStartDamping, 0, 0};
    std::string how = "started at the included frequency (no pole near it)";
    if (best >= 0) {
      start = {clusters[best].frequency_hz, clusters[best].damping_ratio, 0, 0};
      how = "cluster stable over " + std::to_string(clusters[best].longest_stable_run) + " orders";
    } else {
      double nearest = std::numeric_limits<double>::infinity();
      for (const StabilisationPole& p : result.diagram.poles) {
        if (p.order != last_order || p.real || p.damping_ratio <= 0 || p.damping_ratio >= zeta_max)
          continue;
        const double d = std::abs(p.frequency_hz - fi);
        if (d <= sel.override_frequency_tolerance * fi && d < nearest) {
          nearest = d;
          start = {p.frequency_hz, p.damping_ratio, 0, 0};
          how = "pole of order " + std::to_string(last_order);
        }
      }
    }
    work.model.modes.push_back(start);
    work.modes.push_back({best, true, how + "; included by the user", start.frequency_hz});
  }

  if (work.model.modes.empty() && work.model.damped_pairs.empty() &&
      work.model.real_poles.empty()) {
    summary.warnings.push_back(
        "no stable pole in the band: the model starts from the search alone");
  }

  Fitter fitter(data, options);
  // The data corrected by the channel delay of w's fit (§8a): every fit starts from the data's
  // delay and refines it; a Working's model and cost belong to its own fit's delay, so the data
  // follow the working model (the costs of trials are comparable whatever the data's delay).
  const auto adopt_delay = [&](const Working& w) {
    set_channel_delay(data, w.fit.channel_delay_s);
  };
  const auto refit = [&](Working& w) {
    w.fit = fitter.fit(w.model, w.modes, false);
    w.model = w.fit.model;
    adopt_delay(w);
  };
  const auto explore = [&](Working& w) {
    w.fit = fitter.fit(w.model, w.modes, true);
    w.model = w.fit.model;
  };
  const auto current_bic = [&](const Working& w) {
    return fitter.bic(w.model, w.fit.final_cost, w.fit.channel_delay_fitted);
  };
  // The prior on the normalised residues (docs/modal-fit.md §7): λ = s/σ_c, s the residual
  // standard deviation of the working model on the current weights. Fixed between re-weightings,
  // so that every trial fit and its BIC is judged with the same objective.
  const auto update_prior = [&](const Working& w) {
    adopt_delay(w);
    if (!std::isfinite(options.residues.residue_prior_std)) return;
    data.residue_prior_weight = data.direct_term_prior_weight = 0.0;
    const double n = 2.0 * static_cast<double>(data.size());
    const double p = static_cast<double>(
        detail::layout_of(w.model, !options.residues.constrain_static_gain).size());
    const double s2 = 2.0 * weighted_cost(data, w.model) / std::max(1.0, n - p);
    data.residue_prior_weight = std::sqrt(s2) / options.residues.residue_prior_std;
    data.direct_term_prior_weight = std::sqrt(s2) / options.residues.direct_term_prior_std;
  };
  refit(work);
  update_prior(work);
  refit(work);

  std::vector<double> bic_gain_of_mode;  // BIC without the mode − BIC with it
  bool gains_valid = false;              // bic_gain_of_mode belongs to the working model

  // A search pair that ended on the damping bound ζ_max is a less damped pole the diagram did not
  // stabilise (a weak mode in noise): it becomes a mode if the fit with a free ζ < ζ_max is at
  // least as good in BIC and the diagram supports it (a mode-like pole within
  // override_frequency_tolerance in ≥ min_persistent_orders orders).
  const auto try_as_mode = [&](Working& w) {
    const std::size_t k = w.model.damped_pairs.size() - 1;
    const Mode pair = w.model.damped_pairs[k];
    const double pair_floor = std::min(options.refinement.min_pair_damping, zeta_max);
    if (pair.damping_ratio > pair_floor * (1 + kBoundTolerance)) return;
    if (pair.frequency_hz < data.band_min_hz * (1 + kBandEdgeMargin) ||
        pair.frequency_hz > data.band_max_hz * (1 - kBandEdgeMargin) ||
        excluded(pair.frequency_hz)) {
      return;
    }
    // The start: where the diagram's mode-like poles inside the pair's ω(1 ± ζ) are densest.
    const auto support_of = [&](double f, std::vector<double>* damping) {
      std::vector<int> orders_seen;
      for (const StabilisationPole& p : result.diagram.poles) {
        if (p.real || p.damping_ratio <= 0 || p.damping_ratio >= zeta_max) continue;
        if (!near(p.frequency_hz, f, sel.override_frequency_tolerance)) continue;
        if (orders_seen.empty() || orders_seen.back() != p.order) orders_seen.push_back(p.order);
        if (damping != nullptr) damping->push_back(p.damping_ratio);
      }
      return orders_seen.size();
    };
    double start_hz = pair.frequency_hz;
    std::size_t support = support_of(start_hz, nullptr);
    for (const StabilisationPole& p : result.diagram.poles) {
      if (p.real || p.damping_ratio <= 0 || p.damping_ratio >= zeta_max) continue;
      if (std::abs(p.frequency_hz - pair.frequency_hz) > pair.damping_ratio * pair.frequency_hz) {
        continue;
      }
      const std::size_t n = support_of(p.frequency_hz, nullptr);
      if (n > support) {
        support = n;
        start_hz = p.frequency_hz;
      }
    }
    if (static_cast<int>(support) < copt.min_persistent_orders || excluded(start_hz)) return;
    std::vector<double> support_damping;
    support_of(start_hz, &support_damping);
    std::sort(support_damping.begin(), support_damping.end());
    Working as_mode = w;
    as_mode.model.damped_pairs.erase(as_mode.model.damped_pairs.begin() +
                                     static_cast<std::ptrdiff_t>(k));
    as_mode.pairs.erase(as_mode.pairs.begin() + static_cast<std::ptrdiff_t>(k));
    as_mode.model.modes.push_back({start_hz, support_damping[support_damping.size() / 2], 0, 0});
    as_mode.modes.push_back({-1, false,
                             "found by the search (a pair on the damping bound), supported by "
                             "poles in " +
                                 std::to_string(support) + " orders",
                             start_hz});
    explore(as_mode);
    if (current_bic(as_mode) > current_bic(w) ||
        excluded(as_mode.model.modes.back().frequency_hz)) {
      return;
    }
    summary.added_terms.back() +=
        format(", became a mode at %.2f Hz", as_mode.model.modes.back().frequency_hz);
    w = std::move(as_mode);
  };

  // 4. Search for non-modal terms (docs/modal-fit.md §6): each round the grid
  //    start whose linear fit is best, refined; kept if it gains min_bic_gain.
  const auto search = [&](Working& w) {
    for (int added = 0; added < sel.max_added_terms; ++added) {
      // Every start of the grid with its linear fit, the best first.
      struct Candidate {
        double cost;
        ModalModel model;
        bool real;
      };
      std::vector<Candidate> candidates;
      // The grid spans the frequencies a non-modal term may take inside the band
      // (RefinementOptions: none at or below the band's lowest lines).
      const double grid_min_hz = std::min(
          data.band_min_hz / options.refinement.term_band_factor_low, 0.5 * data.band_max_hz);
      const double pair_min_hz =
          std::min(detail::damped_pair_min_frequency_hz(data, options.refinement, zeta_max),
                   0.5 * data.band_max_hz);
      for (int i = 0; i < sel.search_frequencies; ++i) {
        const double f =
            grid_min_hz * std::pow(data.band_max_hz / grid_min_hz,
                                   static_cast<double>(i) / (sel.search_frequencies - 1));
        std::vector<std::pair<ModalModel, bool>> trials;
        for (double zeta : sel.search_damping_ratios) {
          if (f < pair_min_hz) continue;
          ModalModel t = w.model;
          t.damped_pairs.push_back({f, std::max(zeta, zeta_max), 0, 0});
          trials.push_back({t, false});
        }
        ModalModel t = w.model;
        t.real_poles.push_back({f, 0});
        trials.push_back({t, true});
        for (auto& [trial, real] : trials) {
          try {
            const ResidueFitResult lin = fit_residues(data, trial, options.residues);
            candidates.push_back({lin.cost, lin.model, real});
          } catch (const InputError&) {
            // dependent terms: not a candidate
          }
        }
      }
      std::sort(candidates.begin(), candidates.end(),
                [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
      // The best start that does not refine into an ill-conditioned pair (kSearchCandidates at
      // most); it is kept if it gains min_bic_gain.
      std::optional<Working> accepted;
      bool real = false;
      double gain = 0;
      for (std::size_t c = 0; c < std::min(candidates.size(), kSearchCandidates); ++c) {
        Working trial = w;
        trial.model = candidates[c].model;
        real = candidates[c].real;
        if (real) {
          trial.reals.push_back({-1, false, "added by the search"});
        } else {
          trial.pairs.push_back({-1, false, "added by the search"});
        }
        explore(trial);
        if (!real && cancelling_pair(trial.model)) continue;
        gain = current_bic(w) - current_bic(trial);
        if (gain >= sel.min_bic_gain) accepted = std::move(trial);
        break;
      }
      if (!accepted) return;
      Working& trial = *accepted;
      const std::string what = real ? describe_real(trial.model.real_poles.back())
                                    : describe_pair("damped pair", trial.model.damped_pairs.back());
      summary.added_terms.push_back(what + format(": BIC gain %.1f", gain));
      w = std::move(trial);
      gains_valid = false;
      if (!real && sel.confirm_search_modes) try_as_mode(w);
    }
  };

  // 5. Pruning of the modes: negligible contribution, then no BIC gain (one at a time).

  const auto prune_cheap = [&](Working& w) {
    bool changed = false;
    // A resonance excited by the hammer dominates the response at its peak: high coherence. A
    // narrow peak of low coherence is a disturbance (a tone in the current) or an estimator
    // artefact, not a mode.
    for (;;) {
      std::optional<std::size_t> worst;
      double worst_c = sel.min_mode_coherence;
      for (std::size_t k = 0; k < w.model.modes.size(); ++k) {
        if (w.modes[k].forced) continue;
        const double c = fitter.local_coherence(w.model.modes[k]);
        if (c < worst_c) {
          worst_c = c;
          worst = k;
        }
      }
      if (!worst) break;
      note_drop(w, *worst,
                w.modes[*worst].reason + ", but coherence " + format("%.2f", worst_c) +
                    " at its peak < " + format("%.2f", sel.min_mode_coherence));
      remove_mode(w, *worst);
      refit(w);
      changed = true;
    }
    for (;;) {
      std::optional<std::size_t> weakest;
      double weakest_c = sel.min_local_contribution;
      for (std::size_t k = 0; k < w.model.modes.size(); ++k) {
        if (w.modes[k].forced) continue;
        const double c = fitter.local_contribution(w.model.modes[k]);
        if (c < weakest_c) {
          weakest_c = c;
          weakest = k;
        }
      }
      if (!weakest) break;
      note_drop(w, *weakest,
                w.modes[*weakest].reason + ", but contribution " + format("%.2g", 100 * weakest_c) +
                    " % of |G| < " + format("%.2g", 100 * sel.min_local_contribution) + " %");
      remove_mode(w, *weakest);
      refit(w);
      changed = true;
    }
    return changed;
  };
  // Backward elimination by BIC, one mode at a time (the weakest first).
  const auto prune_bic = [&](Working& w) {
    bool changed = false;
    for (;;) {
      const double with = current_bic(w);
      bic_gain_of_mode.assign(w.model.modes.size(), std::numeric_limits<double>::infinity());
      std::optional<std::size_t> weakest;
      double weakest_gain = sel.min_bic_gain;
      std::optional<Working> weakest_without;
      for (std::size_t k = 0; k < w.model.modes.size(); ++k) {
        Working without = w;
        remove_mode(without, k);
        if (without.model.modes.empty() && without.model.damped_pairs.empty() &&
            without.model.real_poles.empty() && !options.residues.constrain_static_gain) {
          continue;
        }
        explore(without);
        bic_gain_of_mode[k] = current_bic(without) - with;
        if (!w.modes[k].forced && bic_gain_of_mode[k] < weakest_gain) {
          weakest_gain = bic_gain_of_mode[k];
          weakest = k;
          weakest_without = std::move(without);
        }
      }
      if (!weakest) {
        gains_valid = true;
        break;
      }
      note_drop(w, *weakest,
                w.modes[*weakest].reason + ", but not significant (BIC gain " +
                    format("%.1f", weakest_gain) + " < " + format("%.1f", sel.min_bic_gain) + ")");
      w = std::move(*weakest_without);
      changed = true;
    }
    return changed;
  };

  // Weights from the model's |G| instead of the noisy |H| (weighted_frf.hpp).
  const auto reweight = [&](Working& w) {
    reweight_with_model(data, w.model, options.weighting);
    fitter.update_cost_floor();
    update_prior(w);
    refit(w);
  };

  // Modes the data does not determine (covariance): a true mode's frequency is known to a
  // fraction of a per cent, a pole fitted to noise or to model error is not.
  const auto drop_poorly_determined = [&](Working& w) {
    bool changed = false;
    if (!w.fit.covariance_available) refit(w);
    while (w.fit.covariance_available) {
      std::optional<std::size_t> worst;
      double worst_ratio = 1.0;
      std::string why;
      for (std::size_t k = 0; k < w.model.modes.size(); ++k) {
        if (w.modes[k].forced) continue;
        const Mode& m = w.model.modes[k];
        const double rf = w.fit.mode_std[k].frequency_hz / m.frequency_hz;
        const double rz = w.fit.mode_std[k].damping_ratio / m.damping_ratio;
        const double ratio =
            std::max(rf / sel.max_relative_frequency_std, rz / sel.max_relative_damping_std);
        if (ratio > worst_ratio) {
          worst_ratio = ratio;
          worst = k;
          why = format("σ_f %.2g %%", 100 * rf) + format(", σ_ζ %.2g %%", 100 * rz);
        }
      }
      if (!worst) break;
      note_drop(w, *worst, w.modes[*worst].reason + ", but poorly determined (" + why + ")");
      remove_mode(w, *worst);
      refit(w);
      changed = true;
      gains_valid = false;
    }
    return changed;
  };
  // Rounds of search, re-weighting, pruning and the covariance check (drop_poorly_determined)
  // until nothing is dropped.
  for (int round = 0; round < kMaxSelectionRounds; ++round) {
    search(work);
    reweight(work);
    // The cheap tests first: each BIC test refits once per mode.
    bool changed = prune_cheap(work);
    changed = drop_poorly_determined(work) || changed;
    changed = prune_bic(work) || changed;
    if (!changed) break;
  }

  // 6. Overrides: exactly number_of_modes modes.
  if (sel.number_of_modes) {
    const std::size_t wanted = *sel.number_of_modes;
    while (work.model.modes.size() > wanted) {
      std::optional<std::size_t> weakest;
      for (std::size_t k = 0; k < work.model.modes.size(); ++k) {
        if (work.modes[k].forced) continue;
        if (!weakest || bic_gain_of_mode[k] < bic_gain_of_mode[*weakest]) weakest = k;
      }
      if (!weakest) break;
      note_drop(work, *weakest,
                work.modes[*weakest].reason + ", but beyond the requested number of modes");
      remove_mode(work, *weakest);
      bic_gain_of_mode.erase(bic_gain_of_mode.begin() + static_cast<std::ptrdiff_t>(*weakest));
      refit(work);
      gains_valid = false;
    }
    if (work.model.modes.size() < wanted) {
      // The best remaining mode clusters, then poles of the highest order.
      std::vector<std::size_t> order;
      for (std::size_t i = 0; i < clusters.size(); ++i) {
        if (clusters[i].kind == ClusterKind::mode && !excluded(clusters[i].frequency_hz)) {
          order.push_back(i);
        }
      }
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (clusters[a].longest_stable_run != clusters[b].longest_stable_run) {
          return clusters[a].longest_stable_run > clusters[b].longest_stable_run;
        }
        return clusters[a].members > clusters[b].members;
      });
      const auto used = [&](double f) {
        for (const Mode& m : work.model.modes) {
          if (near(f, m.frequency_hz, copt.merge_frequency_tolerance)) return true;
        }
        return false;
      };
      for (std::size_t i : order) {
        if (work.model.modes.size() >= wanted) break;
        if (used(clusters[i].frequency_hz)) continue;
        work.model.modes.push_back({clusters[i].frequency_hz, clusters[i].damping_ratio, 0, 0});
        work.modes.push_back({static_cast<int>(i), true,
                              "stable over " + std::to_string(clusters[i].longest_stable_run) +
                                  " orders; added for the requested number of modes",
                              clusters[i].frequency_hz});
        gains_valid = false;
      }
      if (work.model.modes.size() < wanted) {
        summary.warnings.push_back("fewer mode clusters than the requested number of modes");
      }
      refit(work);
    }
    for (TermInfo& t : work.modes) t.forced = true;  // the user fixed the count
  }

  // 7. Final checks: modes that merged onto one frequency, modes on a damping bound.
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t a = 0; a < work.model.modes.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < work.model.modes.size() && !merged; ++b) {
        if (!near(work.model.modes[a].frequency_hz, work.model.modes[b].frequency_hz,
                  copt.merge_frequency_tolerance)) {
          continue;
        }
        const std::size_t drop = fitter.local_contribution(work.model.modes[a]) <
                                         fitter.local_contribution(work.model.modes[b])
                                     ? a
                                     : b;
        note_drop(work, drop,
                  work.modes[drop].reason + ", but merged with a mode at " +
                      format("%.2f Hz", work.model.modes[drop == a ? b : a].frequency_hz));
        remove_mode(work, drop);
        refit(work);
        merged = true;
        gains_valid = false;
      }
    }
  }

  // The final weights belong to the final model; the refit may move a pole, so the checks run
  // once more.
  reweight(work);
  bool changed_at_end = prune_cheap(work);
  changed_at_end = drop_poorly_determined(work) || changed_at_end;
  changed_at_end = prune_bic(work) || changed_at_end;
  if (changed_at_end) reweight(work);

  // The channel delay's own significance (§8a), as every term's: the final terms refitted
  // without it (τ_d = 0); it is kept if the BIC gains ≥ min_bic_gain.
  if (work.fit.channel_delay_fitted) {
    const double tau_s = work.fit.channel_delay_s;
    const double with = current_bic(work);
    Working without = work;
    set_channel_delay(data, 0.0);
    fitter.fix_delay(true);
    refit(without);
    summary.channel_delay_bic_gain = current_bic(without) - with;
    if (summary.channel_delay_bic_gain < sel.min_bic_gain) {
      summary.channel_delay_reason = format("%.3g µs", 1e6 * tau_s) +
                                     " not significant (BIC gain " +
                                     format("%.1f", summary.channel_delay_bic_gain) + " < " +
                                     format("%.1f", sel.min_bic_gain) + "): not removed";
      work = std::move(without);
      gains_valid = false;
    } else {
      summary.channel_delay_reason = format("BIC gain %.1f", summary.channel_delay_bic_gain) +
                                     " ≥ " + format("%.1f", sel.min_bic_gain);
      fitter.fix_delay(false);
      adopt_delay(work);
    }
  }
  for (std::size_t k : work.fit.modes_at_damping_bound) {
    summary.warnings.push_back("mode at " + format("%.2f Hz", work.model.modes[k].frequency_hz) +
                               " ended on a damping bound (ζ " +
                               format("%.4f", work.model.modes[k].damping_ratio) + ")");
  }

  // Mode significance for the report (BIC gain of each final mode).
  if (!gains_valid) {
    const double with = current_bic(work);
    bic_gain_of_mode.assign(work.model.modes.size(), 0.0);
    for (std::size_t k = 0; k < work.model.modes.size(); ++k) {
      Working without = work;
      remove_mode(without, k);
      if (without.model.modes.empty() && without.model.damped_pairs.empty() &&
          without.model.real_poles.empty() && !options.residues.constrain_static_gain) {
        continue;
      }
      explore(without);
      bic_gain_of_mode[k] = current_bic(without) - with;
    }
  }

  // 8. Summary: sort the modes by frequency, keep their reports parallel.
  std::vector<std::size_t> idx(work.model.modes.size());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return work.model.modes[a].frequency_hz < work.model.modes[b].frequency_hz;
  });
  ModalModel& model = result.model;
  model.damped_pairs = work.model.damped_pairs;
  model.real_poles = work.model.real_poles;
  model.direct_term = work.model.direct_term;
  for (std::size_t k : idx) {
    const Mode& m = work.model.modes[k];
    model.modes.push_back(m);
    ModeReport rep;
    rep.mode = m;
    if (work.fit.covariance_available) rep.std = work.fit.mode_std[k];
    // The pole as identified, before the window's 1/τ was removed.
    const double w = m.omega_rad_per_s();
    const std::complex<double> lambda_id(
        -m.damping_ratio * w - sigma_w,
        w * std::sqrt(std::max(0.0, 1 - m.damping_ratio * m.damping_ratio)));
    rep.identified_damping_ratio = -lambda_id.real() / std::abs(lambda_id);
    rep.local_contribution = fitter.local_contribution(m);
    rep.bic_gain = bic_gain_of_mode[k];
    rep.reason = work.modes[k].reason + ", contribution " + format("%.3g", rep.local_contribution) +
                 " × |G|, BIC gain " + format("%.0f", rep.bic_gain);
    summary.modes.push_back(rep);
    if (work.modes[k].cluster >= 0) {
      reports[work.modes[k].cluster].decision = ClusterDecision::mode;
      reports[work.modes[k].cluster].reason = rep.reason;
    }
  }
  for (std::size_t k = 0; k < work.pairs.size(); ++k) {
    if (work.pairs[k].cluster >= 0) {
      reports[work.pairs[k].cluster].decision = ClusterDecision::damped_pair;
      reports[work.pairs[k].cluster].reason = work.pairs[k].reason + ", kept as a damped pair";
    }
  }
  for (std::size_t k = 0; k < work.reals.size(); ++k) {
    if (work.reals[k].cluster >= 0) {
      reports[work.reals[k].cluster].decision = ClusterDecision::real_pole;
      reports[work.reals[k].cluster].reason = work.reals[k].reason + ", kept as a real pole";
    }
  }
  if (work.fit.covariance_available) {
    summary.damped_pair_std = work.fit.damped_pair_std;
    summary.real_pole_std = work.fit.real_pole_std;
    summary.direct_term_std = work.fit.direct_term_std;
  }
  summary.covariance_available = work.fit.covariance_available;
  // The channel delay (§8a) of the final fit; the errors below are of the delay-free model against
  // the data with the delay removed.
  adopt_delay(work);
  summary.channel_delay_fitted = work.fit.channel_delay_fitted;
  summary.channel_delay_s = work.fit.channel_delay_s;
  summary.channel_delay_std_s = work.fit.covariance_available ? work.fit.channel_delay_std_s : 0.0;
  if (work.fit.channel_delay_at_bound) {
    summary.warnings.push_back("the channel delay ended on its bound (" +
                               format("%.3g µs", 1e6 * work.fit.channel_delay_s) +
                               "): the data's phase is not that of a delayed sum of modes");
  }
  summary.static_gain = model.static_gain();
  summary.residue_fit_cost = fit_residues(data, model, options.residues).cost;
  summary.initial_cost = work.fit.initial_cost;
  summary.final_cost = work.fit.final_cost;
  summary.iterations = work.fit.iterations;
  summary.converged = work.fit.converged;
  summary.refinement_message = work.fit.message;
  if (!work.fit.converged) summary.warnings.push_back("refinement: " + work.fit.message);

  double num = 0, den = 0, max_err = 0;
  for (std::size_t f = 0; f < data.size(); ++f) {
    const std::complex<double> s(sigma_w, kTwoPi * data.frequency_hz[f]);
    const double mag = std::abs(data.h[f]);
    if (mag <= 0) continue;
    const double e = std::abs(model.evaluate_s(s) - data.h[f]) / mag;
    num += data.coherence[f] * e * e;
    den += data.coherence[f];
    if (data.coherence[f] >= kMaxErrorCoherence) max_err = std::max(max_err, e);
  }
  summary.rms_relative_error = den > 0 ? std::sqrt(num / den) : 0.0;
  summary.max_relative_error = max_err;
  summary.residue_prior_weight = data.residue_prior_weight;
  // The roll-off above the band (log grid, kRolloffCheckPoints per decade).
  const double at_band_end = std::abs(model.evaluate(data.band_max_hz));
  if (at_band_end > 0) {
    const int points =
        static_cast<int>(std::ceil(std::log10(kRolloffCheckFactor) * kRolloffCheckPoints));
    double peak = 1.0, last = 1.0;
    for (int i = 1; i <= points; ++i) {
      const double f =
          data.band_max_hz * std::pow(kRolloffCheckFactor, static_cast<double>(i) / points);
      last = std::abs(model.evaluate(f)) / at_band_end;
      peak = std::max(peak, last);
    }
    summary.above_band_peak_ratio = peak;
    summary.above_band_end_ratio = last;
    if (peak > 1.0 + kBoundTolerance) {
      summary.warnings.push_back(
          "the model rises above the band (|G| up to " + format("%.3g", peak) + " × its value at " +
          format("%.1f Hz", data.band_max_hz) + "): its extrapolation is not trustworthy");
    }
  }
  for (std::size_t i = 0; i < reports.size(); ++i) {
    if (reports[i].reason.empty()) reports[i].reason = "not used";
  }
  return result;
}

}  // namespace drivecal::modal
