#include "drivecal/modal/modal_fit_summary.hpp"

#include <cstdarg>
#include <cstdio>
#include <string>

namespace drivecal::modal {

namespace {
// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

std::string join_counts(const std::vector<std::size_t>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? " " : "") + std::to_string(v[i]);
  return out;
}
}  // namespace

std::string ModalFitSummary::brief_report() const {
  std::string out;
  out += format("Modal fit: band %.2f-%.2f Hz (trusted to %.2f Hz), %zu lines", band_min_hz,
                band_max_hz, trusted_max_hz, lines);
  if (window_decay_rate_per_s > 0) {
    out += format(", exponential window 1/tau = %.3g 1/s removed from every pole",
                  window_decay_rate_per_s);
  }
  out += "\n";
  if (!orders.empty()) {
    out += format("LSCF orders %d-%d (%zu orders)\n", orders.front(), orders.back(), orders.size());
    out += "  poles in band per order:  " + join_counts(poles_per_order) + "\n";
    out += "  stable poles per order:   " + join_counts(stable_poles_per_order) + "\n";
  }
  out += "Pole clusters (candidates, used, or stable at least once):\n";
  std::size_t never_stable = 0;
  for (const ClusterReport& r : clusters) {
    const PoleCluster& c = r.cluster;
    if (r.decision == ClusterDecision::rejected && c.stable_count == 0 && !c.candidate) {
      ++never_stable;
      continue;
    }
    out += format("  %9.3f Hz  zeta %.4f  %-11s orders %d-%d, run %d -> %s: %s\n", c.frequency_hz,
                  c.damping_ratio, to_string(c.kind), c.first_order, c.last_order,
                  c.longest_stable_run, to_string(r.decision), r.reason.c_str());
  }
  if (never_stable > 0)
    out += format("  (%zu more clusters, never stable nor persistent)\n", never_stable);
  out += format("Modes (%zu):\n", modes.size());
  for (const ModeReport& m : modes) {
    out += format(
        "  %9.3f Hz (+-%.2g)  zeta %.4f (+-%.2g, identified %.4f)  residue %.5g (+-%.2g)"
        "  residue_s %.5g (+-%.2g)\n",
        m.mode.frequency_hz, m.std.frequency_hz, m.mode.damping_ratio, m.std.damping_ratio,
        m.identified_damping_ratio, m.mode.residue, m.std.residue, m.mode.residue_s,
        m.std.residue_s);
    out += "      " + m.reason + "\n";
  }
  for (const std::string& a : added_terms) out += "Added by the search: " + a + "\n";
  for (const std::string& d : dropped_modes) out += "Dropped: " + d + "\n";
  out += format("G(0) = %.6g (%s)\n", static_gain, static_gain_constrained ? "imposed" : "free");
  if (channel_delay_fitted) {
    out += format(
        "Channel delay %.3g µs (+-%.2g µs) removed from the data (measured FRF = "
        "exp(-s tau_d) G(s); the model is the delay-free G), ",
        1e6 * channel_delay_s, 1e6 * channel_delay_std_s);
    out += channel_delay_reason + "\n";
  } else if (!channel_delay_reason.empty()) {
    out += "Channel delay: " + channel_delay_reason + "\n";
  }
  out += format("Refinement: cost %.6g -> %.6g in %d iterations (%s)%s\n", initial_cost, final_cost,
                iterations, converged ? "converged" : "not converged",
                covariance_available ? ", covariance available" : "");
  out += format("RMS relative error %.3g %%, max %.3g %% (lines with coherence >= 0.9)\n",
                100 * rms_relative_error, 100 * max_relative_error);
  out += format(
      "Residue prior lambda %.3g; above the band |G|/|G(band_max)| peaks at %.3g, %.3g at "
      "%g x band_max\n",
      residue_prior_weight, above_band_peak_ratio, above_band_end_ratio, kRolloffCheckFactor);
  for (const std::string& w : warnings) out += "Warning: " + w + "\n";
  return out;
}

}  // namespace drivecal::modal
