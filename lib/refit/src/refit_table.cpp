// The refit summary table (docs/refit.md, "Summary").
#include <cmath>
#include <cstdio>
#include <sstream>

#include "drivecal/refit/refit.hpp"

namespace drivecal::refit {
namespace {

std::string fmt(const char* format, double value) {
  if (!std::isfinite(value)) return "—";
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// "0.612 ±0.4 %"
std::string with_relative_std(const char* format, const identify::Estimate& e) {
  std::string s = fmt(format, e.value);
  if (std::isfinite(e.std) && e.value != 0.0) {
    s += " ±" + fmt("%.1f", 100.0 * e.std / std::abs(e.value)) + " %";
  } else if (!std::isfinite(e.std)) {
    s += " ±∞";
  }
  return s;
}

}  // namespace

std::string RefitResult::summary_table() const {
  std::ostringstream out;
  out << "refit of " << capture_file << "\n";
  for (const auto& a : axes) {
    out << "\naxis " << a.axis << ": " << (a.ok() ? "ok" : "FAILED") << "   (sweep run '"
        << (a.sweep_run.empty() ? "—" : a.sweep_run) << "', impulse run '"
        << (a.impulse_run.empty() ? "—" : a.impulse_run) << "')\n";
    if (a.sweep) {
      const auto& id = *a.sweep;
      if (id.inertia.identified) {
        out << "  inertia J_e           " << with_relative_std("%.6g", id.inertia.inertia_kgm2)
            << " kg·m²  (" << id.inertia.ramps << " ramps)\n";
      }
      if (id.friction.load.present()) {
        const bool given = id.friction.load.source == identify::LoadTorqueEstimate::Source::given;
        out << "  load torque T_L       "
            << with_relative_std("%.4g", id.friction.load.load_torque_Nm) << " N·m  ("
            << (given ? "given" : "estimated: one Coulomb level for both directions") << ")\n";
      }
      for (const auto* d : {&id.friction.positive, &id.friction.negative}) {
        const char* name = d->direction > 0 ? "+" : "−";
        if (!d->identified) {
          out << "  friction " << name << "            not identified: " << d->reason << "\n";
          continue;
        }
        out << "  friction " << name << "  T_C " << with_relative_std("%.4g", d->coulomb_Nm)
            << " N·m, T_S " << with_relative_std("%.4g", d->static_Nm) << " N·m, v_s "
            << with_relative_std("%.3g", d->stribeck_velocity_rad_s) << " rad/s, σ2 "
            << with_relative_std("%.3g", d->viscous_Nms_per_rad) << " N·m·s/rad  (" << d->plateaus
            << " plateaus)\n";
      }
      if (id.presliding.identified) {
        out << "  pre-sliding  σ0 " << with_relative_std("%.4g", id.presliding.sigma0_Nm_per_rad)
            << " N·m/rad, σ1 " << with_relative_std("%.3g", id.presliding.sigma1_Nms_per_rad)
            << " N·m·s/rad  (" << id.presliding.strokes << " strokes)\n";
      }
    }
    if (a.frf) {
      std::size_t rejected = 0;
      for (const auto& h : a.frf->hits) rejected += h.accepted ? 0 : 1;
      out << "  impulse      " << a.frf->frf.averages << " hits averaged, " << rejected
          << " rejected, FRF to " << fmt("%.0f", a.frf->max_frequency_hz) << " Hz\n";
    }
    if (a.modal) {
      out << "  modes       ";
      if (a.modal->model.modes.empty()) out << " none";
      for (const auto& m : a.modal->model.modes) {
        out << " " << fmt("%.1f", m.frequency_hz) << " Hz/ζ " << fmt("%.3f", m.damping_ratio);
      }
      out << "  (fit error " << fmt("%.1f", 100.0 * a.modal->summary.rms_relative_error)
          << " % RMS";
      if (a.modal->summary.channel_delay_fitted) {
        out << ", channel delay " << fmt("%.1f", 1e6 * a.modal->summary.channel_delay_s) << " ± "
            << fmt("%.1f", 1e6 * a.modal->summary.channel_delay_std_s) << " µs removed";
      }
      out << ")\n";
    }
    if (a.compensator) {
      out << "  bandwidth    " << fmt("%.0f", a.compensator->bandwidth_hz) << " Hz compensated, "
          << fmt("%.1f", a.compensator->uncompensated_bandwidth_hz)
          << " Hz uncompensated, noise gain " << fmt("%.2f", a.compensator->noise_rms_gain) << "\n";
      if (const auto& m = a.compensator->measured) {
        out << "  measured     " << fmt("%.0f", m->bandwidth_hz)
            << " Hz on the measured FRF (coherent to " << fmt("%.0f", m->reliable_max_hz) << " Hz"
            << (m->left_band ? ", leaves ±10 % at " + fmt("%.0f", m->first_outside_hz) + " Hz"
                             : std::string())
            << ")"
            << (m->bandwidth_hz < 0.9 * a.compensator->bandwidth_hz
                    ? "  — WARNING: more than 10 % below the fitted model's figure"
                    : "")
            << "\n";
      }
    }
    out << "  time         " << fmt("%.2f", a.times.total()) << " s (sweep "
        << fmt("%.2f", a.times.sweep_s) << ", FRF " << fmt("%.2f", a.times.frf_s) << ", modal "
        << fmt("%.2f", a.times.modal_s) << ", compensator " << fmt("%.2f", a.times.compensator_s)
        << ")\n";
    for (const auto& w : a.warnings) out << "  warning: " << w << "\n";
    for (const auto& e : a.errors) out << "  error: " << e << "\n";
  }
  return out.str();
}

}  // namespace drivecal::refit
