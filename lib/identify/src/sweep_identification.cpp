#include "drivecal/identify/sweep_identification.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace drivecal::identify {
namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
  return buffer;
}

void line_for(std::string& r, const DirectionFrictionFit& f) {
  r += f.direction > 0 ? "friction +: " : "friction −: ";
  if (!f.identified) {
    r += "not identified (" + f.reason + ")\n";
    return;
  }
  r += format("T_C %.4f ± %.2g, T_S %.4f", f.coulomb_Nm.value, f.coulomb_Nm.std, f.static_Nm.value);
  r += format(" ± %.2g N·m, v_s %.4g", f.static_Nm.std, f.stribeck_velocity_rad_s.value);
  r += format(" ± %.2g rad/s, σ2 %.4g", f.stribeck_velocity_rad_s.std, f.viscous_Nms_per_rad.value);
  r += format(" ± %.2g N·m·s/rad (RMS %.2g N·m)\n", f.viscous_Nms_per_rad.std, f.rms_residual_Nm);
}

}  // namespace

void IdentifyOptions::validate() const {
  signals.validate();
  segmentation.validate();
  friction.validate();
  inertia.validate();
  presliding.validate();
}

std::string Summary::brief_report() const { return text; }

ProfileFriction SweepIdentification::profile_friction(int direction) const {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  ProfileFriction p;
  const DirectionFrictionFit& f = friction.for_direction(direction);
  const auto value_or_nan = [&](const Estimate& e, bool ok) { return ok ? e.value : nan; };
  const auto std_or_inf = [&](const Estimate& e, bool ok) { return ok ? e.std : INFINITY; };
  const bool ok = f.identified;
  const bool dyn = presliding.identified;
  p.value = {value_or_nan(f.coulomb_Nm, ok),
             value_or_nan(f.static_Nm, ok),
             value_or_nan(f.stribeck_velocity_rad_s, ok),
             value_or_nan(f.viscous_Nms_per_rad, ok),
             value_or_nan(presliding.sigma0_Nm_per_rad, dyn),
             value_or_nan(presliding.sigma1_Nms_per_rad, dyn)};
  p.std = {std_or_inf(f.coulomb_Nm, ok),
           std_or_inf(f.static_Nm, ok),
           std_or_inf(f.stribeck_velocity_rad_s, ok),
           std_or_inf(f.viscous_Nms_per_rad, ok),
           std_or_inf(presliding.sigma0_Nm_per_rad, dyn),
           std_or_inf(presliding.sigma1_Nms_per_rad, dyn)};
  return p;
}

physics::DirectionalLuGreParameters SweepIdentification::lugre() const {
  return {profile_friction(1).value, profile_friction(-1).value};
}

std::string SweepIdentification::report() const {
  std::string r = summary.brief_report();
  r += "\n--- segmentation ---\n" + segmentation.report();
  r += "--- static friction ---\n" + friction.report();
  r += "--- inertia ---\n" + inertia.report();
  r += "--- pre-sliding ---\n" + presliding.report();
  return r;
}

SweepIdentification identify_sweep(const capture::Run& run, const capture::AxisParameters& axis,
                                   const IdentifyOptions& options) {
  options.validate();
  return identify_sweep(sweep_signals_from_run(run, axis, options.signals), options);
}

SweepIdentification identify_sweep(const SweepSignals& signals, const IdentifyOptions& options) {
  options.validate();
  using clock = std::chrono::steady_clock;
  const auto seconds = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  const auto t0 = clock::now();
  SweepIdentification id;
  Summary& s = id.summary;
  id.segmentation = segment_sweep(signals, options.segmentation);
  const auto t1 = clock::now();
  const bool given = options.signals.load_torque_Nm != 0.0;
  StaticFrictionOptions friction_options = options.friction;
  if (given) friction_options.load_torque = LoadTorqueMode::none;  // already subtracted
  id.friction = fit_static_friction(id.segmentation.plateaus, friction_options);
  LoadTorqueEstimate& load = id.friction.load;
  if (given) {
    load.source = LoadTorqueEstimate::Source::given;
    load.load_torque_Nm = {options.signals.load_torque_Nm, 0.0};
    load.decision = format(
        "given T_L = %.4g N·m, subtracted before every fit (remaining offset "
        "ratio %.3g)",
        options.signals.load_torque_Nm, load.offset_ratio);
  }
  // The inertia and pre-sliding fits remove the friction map, so they see T − T_L as well (S2).
  std::optional<SweepSignals> shifted;
  if (load.source == LoadTorqueEstimate::Source::estimated) {
    shifted = signals;
    for (double& t : shifted->torque_Nm) t -= load.load_torque_Nm.value;
  }
  const SweepSignals& fitted = shifted ? *shifted : signals;
  const auto t2 = clock::now();
  id.inertia = fit_inertia(fitted, id.segmentation.ramps, id.friction, options.inertia);
  const auto t3 = clock::now();
  std::optional<double> inertia;
  if (id.inertia.identified) inertia = id.inertia.inertia_kgm2.value;
  id.presliding = fit_presliding(fitted, id.segmentation, id.friction, inertia, options.presliding);
  const auto t4 = clock::now();
  s.segmentation_s = seconds(t0, t1);
  s.friction_s = seconds(t1, t2);
  s.inertia_s = seconds(t2, t3);
  s.presliding_s = seconds(t3, t4);

  s.run = signals.where;
  s.axis = signals.axis;
  s.inertia_identified = id.inertia.identified;
  s.friction_identified = id.friction.any_identified();
  s.presliding_identified = id.presliding.identified;
  for (const auto& w : id.segmentation.warnings) s.warnings.push_back("segmentation: " + w);
  for (const auto* f : {&id.friction.positive, &id.friction.negative}) {
    for (const auto& w : f->warnings) {
      s.warnings.push_back(std::string("friction ") + (f->direction > 0 ? "+" : "−") + ": " + w);
    }
  }
  for (const auto& w : id.presliding.warnings) s.warnings.push_back("pre-sliding: " + w);
  s.elapsed_s = seconds(t0, clock::now());

  std::string& t = s.text;
  t = signals.where + (signals.axis.empty() ? "" : " (axis " + signals.axis + ")") + ": ";
  t += format("%.0f plateaus, %.0f ramps, ", static_cast<double>(id.segmentation.plateaus.size()),
              static_cast<double>(id.segmentation.ramps.size()));
  t += format("%.0f pre-sliding segments, %.0f discarded\n",
              static_cast<double>(id.segmentation.presliding.size()),
              static_cast<double>(id.segmentation.discarded.size()));
  if (id.inertia.identified) {
    t += format("J_e %.6g ± %.2g kg·m² (RMS %.2g N·m)\n", id.inertia.inertia_kgm2.value,
                id.inertia.inertia_kgm2.std, id.inertia.rms_residual_Nm);
  } else {
    t += "J_e not identified (" + id.inertia.reason + ")\n";
  }
  if (load.present()) t += "constant load torque: " + load.decision + "\n";
  line_for(t, id.friction.positive);
  line_for(t, id.friction.negative);
  if (id.presliding.identified) {
    t += format("σ0 %.5g ± %.2g N·m/rad, σ1 %.4g", id.presliding.sigma0_Nm_per_rad.value,
                id.presliding.sigma0_Nm_per_rad.std, id.presliding.sigma1_Nms_per_rad.value);
    t += format(" ± %.2g N·m·s/rad (RMS %.2g N·m)\n", id.presliding.sigma1_Nms_per_rad.std,
                id.presliding.rms_residual_Nm);
  } else {
    t += "σ0, σ1 not identified (" + id.presliding.reason + ")\n";
  }
  for (const auto& w : s.warnings) t += "warning: " + w + "\n";
  t += format("(%.3g s: segmentation %.3g s, ", s.elapsed_s, s.segmentation_s);
  t += format("friction %.3g s, inertia %.3g s, ", s.friction_s, s.inertia_s);
  t += format("pre-sliding %.3g s)\n", s.presliding_s);
  return id;
}

}  // namespace drivecal::identify
