#include "drivecal/wizard/quality_gates.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

std::string format(const char* pattern, double a, double b = 0, double c = 0) {
  char text[256];
  std::snprintf(text, sizeof text, pattern, a, b, c);
  return text;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

void GateOptions::validate() const {
  if (!(coherence_threshold > 0 && coherence_threshold < 1)) {
    throw InputError("must be within (0, 1)", "coherence_threshold");
  }
  if (!(coherence_low_hz >= 0 && coherence_high_hz > coherence_low_hz)) {
    throw InputError("need 0 <= low < high", "coherence_low_hz / coherence_high_hz");
  }
  if (!(coherence_sub_band_hz > 0)) throw InputError("must be > 0", "coherence_sub_band_hz");
  if (min_accepted_hits < 1) throw InputError("must be >= 1", "min_accepted_hits");
  if (!(min_plateau_s >= 0)) throw InputError("must be >= 0", "min_plateau_s");
  if (!(target_bandwidth_hz > 0)) throw InputError("must be > 0", "target_bandwidth_hz");
}

std::optional<CoherenceCheck> check_coherence(const std::vector<double>& frequency_hz,
                                              const std::vector<double>& coherence,
                                              double max_frequency_hz, const GateOptions& options) {
  const std::size_t n = std::min(frequency_hz.size(), coherence.size());
  CoherenceCheck c;
  c.band_low_hz = options.coherence_low_hz;
  c.band_high_hz = std::min(options.coherence_high_hz,
                            max_frequency_hz > 0 ? max_frequency_hz : options.coherence_high_hz);
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (frequency_hz[k] < c.band_low_hz || frequency_hz[k] > c.band_high_hz) continue;
    sum += coherence[k];
    ++c.lines;
  }
  if (c.lines < 2) return std::nullopt;
  c.mean = sum / static_cast<double>(c.lines);
  const double width = std::min(options.coherence_sub_band_hz, c.band_high_hz - c.band_low_hz);
  c.worst_mean = 2.0;
  for (double lo = c.band_low_hz; lo + width <= c.band_high_hz + 1e-9; lo += width / 4) {
    double s = 0;
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (frequency_hz[k] < lo || frequency_hz[k] > lo + width) continue;
      s += coherence[k];
      ++m;
    }
    if (m == 0) continue;
    const double mean = s / static_cast<double>(m);
    if (mean < c.worst_mean) {
      c.worst_mean = mean;
      c.worst_low_hz = lo;
      c.worst_high_hz = lo + width;
    }
  }
  if (c.worst_mean > 1.5) {
    c.worst_mean = c.mean;
    c.worst_low_hz = c.band_low_hz;
    c.worst_high_hz = c.band_high_hz;
  }
  return c;
}

std::string hit_advice(const std::string& verdict) {
  if (starts_with(verdict, "double hit")) {
    return "the hammer bounced: strike with a loose wrist and let it rebound at once";
  }
  if (starts_with(verdict, "overload")) {
    return "the force sensor clipped: hit softer (or use a softer tip)";
  }
  if (starts_with(verdict, "too weak")) return "hit harder, closer to the nut";
  if (starts_with(verdict, "too close after") || starts_with(verdict, "pre-trigger") ||
      starts_with(verdict, "overlaps")) {
    return "wait until the table has stopped ringing (about 2 s) between hits";
  }
  if (starts_with(verdict, "axis reversed")) {
    return "hit in the middle of a traverse pass, not near its reversal";
  }
  if (starts_with(verdict, "record too short")) return "the recording ended right after the hit";
  if (starts_with(verdict, "response not finite")) return "the drive signals were not recorded";
  return "hit again";
}

GateResult judge_sweep(const acquire::CaptureSummary& summary, const GateOptions& options) {
  GateResult gate;
  if (!summary.complete) {
    gate.passed = false;
    gate.problems.push_back("the sweep did not run to its end (" + summary.stop_reason +
                            "): record it again");
  }
  if (summary.lost_blocks > 0) {
    gate.passed = false;
    gate.problems.push_back(
        format("%.0f scope blocks were lost on the way from the control: connect the laptop "
               "directly to the control (no busy network), or record with a longer scope "
               "interval (--sweep-interval-us)",
               static_cast<double>(summary.lost_blocks)));
  }
  if (summary.plateaus.empty() && summary.complete) {
    gate.passed = false;
    gate.problems.push_back(
        "no plateau was found: the control reports no NC block numbers on the scope, or the "
        "axis did not move; check that the program ran at 100 % feed override");
  }
  const auto min_samples =
      static_cast<std::size_t>(std::ceil(options.min_plateau_s * summary.sample_rate_hz));
  int missing = 0;
  for (const auto& p : summary.plateaus) {
    if (p.samples < std::max(kMinPlateauSamples, min_samples)) {
      ++missing;
      gate.problems.push_back(format(
          "the plateau at %+.2f rad/s was not held at constant speed: keep the feed override at "
          "100 %% and the axis free during the sweep",
          p.nominal_velocity_rad_per_s));
    }
  }
  if (missing > 0) gate.passed = false;
  if (gate.passed) {
    gate.notes.push_back(format("%.0f plateaus at constant speed, %.0f ramps, reversals of %.1f um",
                                static_cast<double>(summary.plateaus.size()),
                                static_cast<double>(summary.ramps),
                                summary.presliding_amplitude_um));
  }
  return gate;
}

GateResult judge_impulse(const acquire::CaptureSummary& summary, int hits_wanted,
                         const std::optional<CoherenceCheck>& coherence,
                         const GateOptions& options) {
  GateResult gate;
  if (!summary.complete) {
    gate.passed = false;
    gate.problems.push_back("the impulse test did not end normally (" + summary.stop_reason +
                            "): record it again");
  }
  int accepted = 0;
  std::vector<std::string> advice;
  for (const auto& h : summary.hits) {
    if (h.accepted) {
      ++accepted;
      continue;
    }
    const std::string a = hit_advice(h.verdict);
    if (std::find(advice.begin(), advice.end(), a) == advice.end()) advice.push_back(a);
  }
  const int needed = std::min(options.min_accepted_hits, std::max(1, hits_wanted));
  if (accepted < needed) {
    gate.passed = false;
    std::string text = format("only %.0f of %.0f hits were accepted (%.0f needed)", accepted,
                              static_cast<double>(summary.hits.size()), needed);
    for (const auto& a : advice) text += "; " + a;
    gate.problems.push_back(text);
  } else if (!advice.empty()) {
    std::string text = format("%.0f hits rejected", static_cast<double>(summary.hits.size()) -
                                                        static_cast<double>(accepted));
    for (const auto& a : advice) text += "; " + a;
    gate.notes.push_back(text);
  }
  if (coherence) {
    if (coherence->worst_mean < options.coherence_threshold) {
      gate.passed = false;
      gate.problems.push_back(
          format("coherence below %.2g between %.0f and %.0f Hz", options.coherence_threshold,
                 coherence->worst_low_hz, coherence->worst_high_hz) +
          format(" (%.3f): hit harder, closer to the nut", coherence->worst_mean));
    } else {
      gate.notes.push_back(
          format("coherence %.2f over %.0f-", coherence->mean, coherence->band_low_hz) +
          format("%.0f Hz, lowest %.2f", coherence->band_high_hz, coherence->worst_mean) +
          format(" at %.0f-%.0f Hz", coherence->worst_low_hz, coherence->worst_high_hz));
    }
  } else if (accepted >= 2) {
    gate.passed = false;
    gate.problems.push_back("the FRF could not be estimated from the hits: record the test again");
  }
  return gate;
}

GateResult judge_bandwidth(const std::string& axis, double fit_hz,
                           std::optional<double> measured_hz, const GateOptions& options) {
  GateResult gate;
  const double claimed = measured_hz ? std::min(fit_hz, *measured_hz) : fit_hz;
  std::string figures =
      "axis " + axis + ": compensated bandwidth " + format("%.0f Hz on the fitted model", fit_hz);
  if (measured_hz) figures += format(", %.0f Hz on the measured FRF", *measured_hz);
  if (claimed >= options.target_bandwidth_hz) {
    gate.notes.push_back(figures +
                         format(": meets the %.0f Hz target", options.target_bandwidth_hz));
  } else {
    gate.passed = false;
    gate.problems.push_back(
        figures +
        format(": below the %.0f Hz target. Repeat the impulse test of ",
               options.target_bandwidth_hz) +
        axis +
        " with more and firmer hits close to the nut (a better FRF), or accept it: the monitor "
        "then sees force changes faster than this bandwidth attenuated");
  }
  return gate;
}

}  // namespace drivecal::wizard
