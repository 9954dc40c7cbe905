#include "drivecal/refit/refit.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <numeric>
#include <sstream>
#include <system_error>

#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/compensator/profile_terms.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/core/number_text.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/provenance/provenance.hpp"

namespace drivecal::refit {
namespace {

using clock = std::chrono::steady_clock;

// A measured bandwidth more than this fraction below the fitted model's is warned about.
constexpr double kMeasuredShortfall = 0.10;

std::string format_hz(double f) {
  std::ostringstream out;
  out.precision(4);
  out << f << " Hz";
  return out.str();
}
double seconds_since(clock::time_point start) {
  return std::chrono::duration<double>(clock::now() - start).count();
}

std::string run_path(const capture::Capture& capture, const capture::Run& run) {
  return capture.source + ": /runs/" + run.name;
}

// The run of `kind` for `axis` that refit uses: the last complete one, else the last one.
const capture::Run* choose_run(const capture::Capture& capture, const std::string& axis,
                               capture::RunKind kind, std::vector<std::string>& warnings) {
  const capture::Run* last_complete = nullptr;
  const capture::Run* last_any = nullptr;
  std::size_t count = 0;
  for (const auto& run : capture.runs) {
    if (run.kind != kind || run.axis != axis) continue;
    ++count;
    last_any = &run;
    if (run.complete && run.finished) last_complete = &run;
  }
  const capture::Run* chosen = last_complete ? last_complete : last_any;
  if (chosen && count > 1) {
    warnings.push_back(std::to_string(count) + " " + std::string(capture::to_string(kind)) +
                       " runs of axis " + axis + "; using '" + chosen->name +
                       "' (the last complete one)");
  }
  if (chosen && !last_complete) {
    warnings.push_back(run_path(capture, *chosen) + ": run is incomplete (" +
                       (chosen->stop_reason.empty() ? std::string("writer did not finish it")
                                                    : chosen->stop_reason) +
                       "); fitted anyway");
  }
  return chosen;
}

// JSON cannot hold infinity: a standard deviation the data cannot bound is written as the largest
// double (docs/profile-format.md, "friction_std").
double finite_std(double std) {
  return std::isfinite(std) ? std : std::numeric_limits<double>::max();
}

physics::LuGreParameters finite_std(const physics::LuGreParameters& p) {
  return {finite_std(p.coulomb_Nm),
          finite_std(p.static_Nm),
          finite_std(p.stribeck_velocity_rad_s),
          finite_std(p.viscous_Nms_per_rad),
          finite_std(p.sigma0_Nm_per_rad),
          finite_std(p.sigma1_Nms_per_rad)};
}

nlohmann::json estimate_json(const identify::Estimate& e) {
  return {{"value", e.value}, {"std", finite_std(e.std)}};
}

nlohmann::json sweep_provenance(const identify::SweepIdentification& id) {
  nlohmann::json j;
  const auto direction = [](const identify::DirectionFrictionFit& d) {
    nlohmann::json dj;
    dj["identified"] = d.identified;
    if (!d.identified) dj["reason"] = d.reason;
    dj["plateaus"] = d.plateaus;
    dj["rms_residual_Nm"] = d.rms_residual_Nm;
    dj["reduced_chi_squared"] = d.reduced_chi_squared;
    return dj;
  };
  j["friction_positive"] = direction(id.friction.positive);
  j["friction_negative"] = direction(id.friction.negative);
  const auto& load = id.friction.load;
  j["load_torque"] = {
      {"source", load.source == identify::LoadTorqueEstimate::Source::estimated ? "estimated"
                 : load.source == identify::LoadTorqueEstimate::Source::given   ? "given"
                                                                                : "none"},
      {"estimate", estimate_json(load.load_torque_Nm)},
      {"offset_Nm", load.offset_Nm},
      {"matched_pairs", load.matched_pairs},
      {"decision", load.decision}};
  if (std::isfinite(load.offset_ratio)) j["load_torque"]["offset_ratio"] = load.offset_ratio;
  j["inertia"] = {{"identified", id.inertia.identified},
                  {"ramps", id.inertia.ramps},
                  {"rms_residual_Nm", id.inertia.rms_residual_Nm},
                  {"estimate", estimate_json(id.inertia.inertia_kgm2)}};
  j["presliding"] = {{"identified", id.presliding.identified},
                     {"strokes", id.presliding.strokes},
                     {"rms_residual_Nm", id.presliding.rms_residual_Nm},
                     {"damping_ratio", id.presliding.damping_ratio}};
  j["warnings"] = id.summary.warnings;
  return j;
}

nlohmann::json frf_provenance(const frf::FrfResult& r) {
  nlohmann::json hits = nlohmann::json::array();
  for (const auto& h : r.hits) {
    nlohmann::json hj{{"index", h.index},
                      {"t_s", h.t_s},
                      {"peak_N", h.peak_N},
                      {"accepted", h.accepted},
                      {"decision", std::string(frf::to_string(h.reason))}};
    if (!h.detail.empty()) hj["detail"] = h.detail;
    hits.push_back(hj);
  }
  nlohmann::json j{{"hits", hits},
                   {"averages", r.frf.averages},
                   {"window_length_s", r.window_length_s},
                   {"exponential_window_tau_s", r.frf.exponential_window_tau_s},
                   {"frequency_resolution_hz", r.frequency_resolution_hz},
                   {"max_frequency_hz", r.max_frequency_hz},
                   {"frequency_limit", frf::to_string(r.frequency_limit)},
                   {"output_noise_psd_Nm2_per_Hz", r.frf.output_noise_psd},
                   {"warnings", r.warnings}};
  return j;
}

nlohmann::json modal_provenance(const modal::ModalFitResult& m) {
  const auto& s = m.summary;
  nlohmann::json modes = nlohmann::json::array();
  for (const auto& mr : s.modes) {
    modes.push_back({{"frequency_hz", mr.mode.frequency_hz},
                     {"frequency_std_hz", mr.std.frequency_hz},
                     {"damping_ratio", mr.mode.damping_ratio},
                     {"damping_ratio_std", mr.std.damping_ratio},
                     {"residue_std", mr.std.residue},
                     {"reason", mr.reason}});
  }
  return {{"band_hz", {s.band_min_hz, s.band_max_hz}},
          {"trusted_max_hz", s.trusted_max_hz},
          {"line_correlation", s.line_correlation},
          {"orders", s.orders},
          {"modes", modes},
          {"added_terms", s.added_terms},
          // The measurement channel's delay removed from the data (docs/modal-fit.md §8a); the
          // profile's model is the delay-free G.
          {"channel_delay_s", s.channel_delay_s},
          {"channel_delay_std_s", s.channel_delay_std_s},
          {"channel_delay_fitted", s.channel_delay_fitted},
          {"channel_delay_reason", s.channel_delay_reason},
          {"rms_relative_error", s.rms_relative_error},
          {"max_relative_error", s.max_relative_error},
          {"converged", s.converged},
          {"warnings", s.warnings}};
}

nlohmann::json compensator_provenance(const compensator::CompensatorResult& c) {
  nlohmann::json measured = nullptr;
  if (c.measured) {
    measured = {{"bandwidth_hz", c.measured->bandwidth_hz},
                {"reliable_min_hz", c.measured->reliable_min_hz},
                {"reliable_max_hz", c.measured->reliable_max_hz},
                {"left_band", c.measured->left_band},
                {"first_outside_hz", c.measured->first_outside_hz},
                {"magnitude_at_first_outside", c.measured->magnitude_at_first_outside},
                {"worst_deviation", c.measured->worst_deviation},
                {"lines_checked", c.measured->lines_checked}};
  }
  return {{"measured_validation", measured},
          {"design_bandwidth_hz", c.design_bandwidth_hz},
          {"extrapolated_bandwidth_hz", c.extrapolated_bandwidth_hz},
          {"bandwidth_limit_hz", c.bandwidth_limit_hz},
          {"output_filter_corner_hz", c.output_filter_corner_hz},
          {"output_filter_quality", c.output_filter_quality},
          {"process_noise_Nm2", c.process_noise_Nm2},
          {"measurement_noise_Nm2", c.measurement_noise_Nm2},
          {"noise_rms_gain", c.noise_rms_gain},
          {"peak_gain", c.peak_gain},
          {"model_states", c.model_states},
          {"reduced_states", c.reduced_states},
          {"reduction_error_bound", c.reduction_error_bound}};
}

// The noise PSD the compensator is designed with: the record's, else the documented floor.
double noise_psd(const frf::FrfResult& r, double sample_rate_hz, double floor_relative,
                 std::vector<std::string>& warnings) {
  if (r.frf.output_noise_psd > 0 && std::isfinite(r.frf.output_noise_psd)) {
    return r.frf.output_noise_psd;
  }
  // Mean output energy spectral density per hit → mean power over the window.
  double energy = 0.0;
  for (std::size_t k = 1; k < r.frf.frequency_hz.size(); ++k) {
    energy += r.output_energy_spectrum[k] * (r.frf.frequency_hz[k] - r.frf.frequency_hz[k - 1]);
  }
  const double power_Nm2 = energy / std::max(r.window_length_s, 1e-9);
  const double floor = floor_relative * power_Nm2 / (0.5 * sample_rate_hz);
  warnings.push_back(
      "no noise measured before the hits; the compensator assumes a noise floor of " +
      std::to_string(floor) + " (N·m)²/Hz (RefitOptions.noise_floor_relative)");
  if (!(floor > 0)) {
    throw InputError("the response to the hits carries no energy", "impulse record",
                     "check the current dataset of the impulse run");
  }
  return floor;
}

}  // namespace

LoadTorqueSetting LoadTorqueSetting::parse(const std::string& text, const std::string& where) {
  LoadTorqueSetting s;
  if (text == "auto") return s;
  if (text == "none") {
    s.mode = identify::LoadTorqueMode::none;
    return s;
  }
  const std::optional<double> value = parse_finite_number(text);
  if (!value) {
    throw InputError("'" + text + "' is not auto, none or a torque in N·m", where,
                     "e.g. Z=auto, Z=none or Z=1.55 (N·m at the motor, positive when the load "
                     "pushes toward the axis's negative end)");
  }
  s.known_Nm = *value;
  return s;
}

void RefitOptions::validate() const {
  if (sample_rate_hz && !(*sample_rate_hz >= profile::kMinSampleRateHz &&
                          *sample_rate_hz <= profile::kMaxSampleRateHz)) {
    throw InputError("must be in [1 Hz, 1 MHz]", "RefitOptions.sample_rate_hz");
  }
  if (!(noise_floor_relative > 0 && noise_floor_relative < 1)) {
    throw InputError("must be in (0, 1)", "RefitOptions.noise_floor_relative");
  }
  identify.validate();
  for (const auto& [axis, setting] : load_torque) {
    if (setting.known_Nm && !std::isfinite(*setting.known_Nm)) {
      throw InputError("must be finite", "RefitOptions.load_torque." + axis);
    }
  }
  frf.validate();
  modal.validate();
}

bool RefitResult::all_ok() const {
  if (axes.empty()) return false;
  for (const auto& a : axes)
    if (!a.ok()) return false;
  return true;
}

std::vector<std::string> RefitResult::error_lines() const {
  std::vector<std::string> lines;
  if (axes.empty()) lines.push_back(capture_file + ": no axis with sweep or impulse runs");
  for (const auto& a : axes) {
    for (const auto& e : a.errors) lines.push_back("axis " + a.axis + ": " + e);
  }
  return lines;
}

AxisRefit refit_axis(const capture::Capture& capture, const std::string& axis,
                     const capture::Run* sweep, const capture::Run* impulse, double sample_rate_hz,
                     const RefitOptions& options) {
  AxisRefit out;
  out.axis = axis;
  const auto datasheet_it = capture.axes.find(axis);
  if (datasheet_it == capture.axes.end()) {
    out.errors.push_back(capture.source + ": /machine/axes/" + axis +
                         ": missing (K_t, lead and efficiency are needed)");
    return out;
  }
  const capture::AxisParameters& datasheet = datasheet_it->second;

  // ---- sweep: inertia and friction -----------------------------------------------------------
  if (!sweep) {
    out.errors.push_back(capture.source + ": no sweep run for axis " + axis +
                         " (inertia and friction need one)");
  } else {
    out.sweep_run = sweep->name;
    const auto start = clock::now();
    try {
      identify::IdentifyOptions identify_options = options.identify;
      if (const auto it = options.load_torque.find(axis); it != options.load_torque.end()) {
        identify_options.friction.load_torque = it->second.mode;
        if (it->second.known_Nm) identify_options.signals.load_torque_Nm = *it->second.known_Nm;
      }
      out.sweep = identify::identify_sweep(*sweep, datasheet, identify_options);
      const auto& id = *out.sweep;
      for (const auto& w : id.summary.warnings)
        out.warnings.push_back(run_path(capture, *sweep) + ": " + w);
      if (!id.friction.any_identified()) {
        out.errors.push_back(run_path(capture, *sweep) + ": static friction not identified (" +
                             id.friction.positive.reason + ")");
      }
      if (!id.inertia.identified) {
        out.errors.push_back(run_path(capture, *sweep) + ": inertia not identified (" +
                             id.inertia.reason + ")");
      }
      if (!id.presliding.identified) {
        out.errors.push_back(run_path(capture, *sweep) + ": σ0, σ1 not identified (" +
                             id.presliding.reason + ")");
      }
    } catch (const Error& e) {
      out.errors.push_back(run_path(capture, *sweep) + ": " + e.what());
      out.sweep.reset();
    }
    out.times.sweep_s = seconds_since(start);
  }

  // ---- impulse: FRF, modal fit, compensator --------------------------------------------------
  if (!impulse) {
    out.errors.push_back(capture.source + ": no impulse run for axis " + axis +
                         " (the disturbance FRF needs one)");
  } else {
    out.impulse_run = impulse->name;
    try {
      auto start = clock::now();
      out.frf = frf::estimate_frf(*impulse, datasheet, options.frf);
      out.times.frf_s = seconds_since(start);
      for (const auto& w : out.frf->warnings)
        out.warnings.push_back(run_path(capture, *impulse) + ": " + w);

      start = clock::now();
      out.modal = modal::fit_modal_model(out.frf->frf, options.modal);
      out.times.modal_s = seconds_since(start);
      for (const auto& w : out.modal->summary.warnings) out.warnings.push_back("modal fit: " + w);

      start = clock::now();
      compensator::CompensatorOptions copt = options.compensator;
      copt.sample_time_s = 1.0 / sample_rate_hz;
      const double psd =
          noise_psd(*out.frf, impulse->sample_rate_hz, options.noise_floor_relative, out.warnings);
      // With the fit (not only its model): the bandwidth is claimed only up to the fit's band; and
      // with the measured FRF: the design is validated (and tuned) on it where the coherence is
      // good (docs/compensator.md, "Validation on the measured FRF").
      out.compensator = compensator::design_compensator(*out.modal, out.frf->frf, psd, copt);
      out.times.compensator_s = seconds_since(start);
      const auto& c = *out.compensator;
      if (c.measured && c.measured->bandwidth_hz < (1.0 - kMeasuredShortfall) * c.bandwidth_hz) {
        out.warnings.push_back(
            run_path(capture, *impulse) + ": the compensator reaches " +
            format_hz(c.measured->bandwidth_hz) + " on the measured FRF (" +
            (c.measured->left_band
                 ? "|C·H1| leaves ±10 % at " + format_hz(c.measured->first_outside_hz)
                 : "coherent data up to " + format_hz(c.measured->reliable_max_hz)) +
            "), more than 10 % below the " + format_hz(c.bandwidth_hz) +
            " of validation.bandwidth_hz on the fitted model: trust the lower figure");
      }
    } catch (const Error& e) {
      out.errors.push_back(run_path(capture, *impulse) + ": " + e.what());
    }
  }
  if (!out.errors.empty()) return out;

  // ---- the axis's profile --------------------------------------------------------------------
  const auto& id = *out.sweep;
  profile::AxisProfile a;
  a.torque_constant_Nm_per_A = datasheet.torque_constant_Nm_per_A;
  a.screw_lead_mm = datasheet.screw_lead_mm;
  a.efficiency = datasheet.efficiency;
  a.inertia_kgm2 = id.inertia.inertia_kgm2.value;
  a.inertia_std_kgm2 = finite_std(id.inertia.inertia_kgm2.std);
  const auto positive = id.profile_friction(+1);
  const auto negative = id.profile_friction(-1);
  a.friction = positive.value;
  a.friction_std = finite_std(positive.std);
  a.friction_negative = negative.value;
  a.friction_negative_std = finite_std(negative.std);
  if (id.friction.load.present()) {
    a.load_torque_Nm = id.friction.load.load_torque_Nm.value;
    a.load_torque_std_Nm = finite_std(id.friction.load.load_torque_Nm.std);
  }
  compensator::store_modal_model(out.modal->model, a);
  compensator::store_compensator(*out.compensator, a);
  a.provenance = {{"sweep_run", out.sweep_run},
                  {"impulse_run", out.impulse_run},
                  {"sweep", sweep_provenance(id)},
                  {"frf", frf_provenance(*out.frf)},
                  {"modal_fit", modal_provenance(*out.modal)},
                  {"compensator", compensator_provenance(*out.compensator)},
                  {"warnings", out.warnings}};
  // The profile this axis goes into must validate on its own (the runtime's reader).
  profile::Profile single;
  single.sample_rate_hz = sample_rate_hz;
  single.axes[axis] = a;
  try {
    single.validate("axis " + axis);
  } catch (const Error& e) {
    out.errors.push_back(std::string("the fitted profile is invalid: ") + e.what());
    return out;
  }
  out.profile = std::move(a);
  return out;
}

RefitResult refit_capture(const capture::Capture& capture, const std::string& sha256,
                          const RefitOptions& options) {
  options.validate();
  RefitResult result;
  result.capture_file = capture.source;
  result.capture_sha256 = sha256;
  result.warnings = capture.warnings;

  // Axes: those with sweep or impulse runs (and datasheet entries), filtered by options.axes.
  std::set<std::string> names;
  for (const auto& run : capture.runs) {
    if ((run.kind == capture::RunKind::kSweep || run.kind == capture::RunKind::kImpulse) &&
        !run.axis.empty()) {
      names.insert(run.axis);
    }
  }
  for (const auto& wanted : options.axes) {
    if (!names.count(wanted)) {
      AxisRefit missing;
      missing.axis = wanted;
      missing.errors.push_back(capture.source + ": no sweep or impulse run for axis " + wanted);
      result.axes.push_back(std::move(missing));
    }
  }

  // The runtime's sample rate.
  double sample_rate_hz = 0.0;
  if (options.sample_rate_hz) {
    sample_rate_hz = *options.sample_rate_hz;
  } else {
    for (const auto& name : names) {
      if (!options.axes.empty() && !options.axes.count(name)) continue;
      std::vector<std::string> ignored;
      const auto* impulse = choose_run(capture, name, capture::RunKind::kImpulse, ignored);
      if (!impulse) continue;
      if (sample_rate_hz == 0.0) {
        sample_rate_hz = impulse->sample_rate_hz;
      } else if (std::abs(sample_rate_hz - impulse->sample_rate_hz) > 1e-9 * sample_rate_hz) {
        throw InputError("the impulse runs have different sample rates (" +
                             std::to_string(sample_rate_hz) + " and " +
                             std::to_string(impulse->sample_rate_hz) + " Hz)",
                         capture.source, "give the runtime's rate with --sample-rate");
      }
    }
    if (sample_rate_hz == 0.0) sample_rate_hz = 10000.0;  // no impulse run: no compensator anyway
  }

  for (const auto& name : names) {
    if (!options.axes.empty() && !options.axes.count(name)) continue;
    std::vector<std::string> selection_warnings;
    const auto* sweep = choose_run(capture, name, capture::RunKind::kSweep, selection_warnings);
    const auto* impulse = choose_run(capture, name, capture::RunKind::kImpulse, selection_warnings);
    AxisRefit axis = refit_axis(capture, name, sweep, impulse, sample_rate_hz, options);
    axis.warnings.insert(axis.warnings.begin(), selection_warnings.begin(),
                         selection_warnings.end());
    result.axes.push_back(std::move(axis));
  }

  profile::Profile p;
  p.sample_rate_hz = sample_rate_hz;
  for (const auto& axis : result.axes) {
    if (axis.ok()) p.axes[axis.axis] = *axis.profile;
  }
  if (!p.axes.empty()) {
    nlohmann::json failed = nlohmann::json::object();
    for (const auto& axis : result.axes) {
      if (!axis.ok()) failed[axis.axis] = axis.errors;
    }
    p.provenance = {{"tool", "drivecal refit"},
                    {"version", kVersion},
                    {"date_utc", provenance::utc_now_iso8601()},
                    {"capture_file", capture.source},
                    {"capture_sha256", sha256},
                    {"machine", capture.machine},
                    {"failed_axes", failed}};
    p.validate("refit of " + capture.source);
    result.profile = std::move(p);
  }
  return result;
}

nlohmann::ordered_json profile_document(const RefitResult& result) {
  if (!result.profile) {
    throw InputError("no axis could be fitted", result.capture_file, "no profile to write");
  }
  nlohmann::ordered_json document = profile::profile_to_json(*result.profile);
  for (const auto& a : result.axes) {
    if (!a.ok() || !a.compensator || !a.compensator->measured) continue;
    auto& validation = document["axes"][a.axis]["validation"];
    validation["measured_bandwidth_hz"] = a.compensator->measured->bandwidth_hz;
    validation["measured_band_max_hz"] = a.compensator->measured->reliable_max_hz;
  }
  return document;
}

void write_profile(const RefitResult& result, const std::string& file_name) {
  profile::write_profile_text(profile_document(result).dump(2) + "\n", file_name);
}

RefitResult refit_capture(const std::filesystem::path& capture_file, const RefitOptions& options) {
  options.validate();
  const auto start = clock::now();
  const std::string sha256 = provenance::sha256_file(capture_file);
  const capture::Capture capture = capture::read_capture(capture_file);
  const double read_s = seconds_since(start);
  RefitResult result = refit_capture(capture, sha256, options);
  result.read_s = read_s;
  return result;
}

}  // namespace drivecal::refit
