#pragma once
// `drivecal refit` (issue 3 §5, docs/refit.md): from a capture file to the machine profile.
//
// Per feed axis of the capture:
//   sweep run   → identify::identify_sweep: J_e, static friction per direction, σ0, σ1
//   impulse run → frf::estimate_frf: G = T_m/T_c (H1, H2, γ²), the hits and their decisions
//               → modal::fit_modal_model: modes, servo terms, G(0) = 1
//               → compensator::design_compensator at the profile's sample rate
// and the axis's profile entry with provenance (runs used, fit diagnostics, per-hit decisions).
// An axis that fails keeps its reason and does not stop the others; the runs used are the last
// complete run of each kind for the axis (an incomplete run only when no complete one exists,
// with a warning). Works on any contract-conformant capture: nothing depends on who wrote it.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivecal/capture/capture.hpp"
#include "drivecal/compensator/compensator_design.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "drivecal/frf/frf_options.hpp"
#include "drivecal/identify/sweep_identification.hpp"
#include "drivecal/modal/modal_fit.hpp"
#include "drivecal/modal/modal_fit_options.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::refit {

// One axis's constant load torque: automatic (estimated when the sweep shows it), none (never
// estimated), or a known value in N·m (contract sign of T_c), subtracted before every fit.
struct LoadTorqueSetting {
  identify::LoadTorqueMode mode = identify::LoadTorqueMode::automatic;
  std::optional<double> known_Nm;  // set: the value is given and `mode` is ignored
  // "auto", "none" or a number (N·m); InputError naming `where` otherwise.
  static LoadTorqueSetting parse(const std::string& text, const std::string& where);
};

struct RefitOptions {
  std::set<std::string> axes;  // empty: every axis the capture has runs for
  // The runtime's sample rate the compensator is built for (profile sample_rate_hz); none: the
  // sample rate of the impulse runs (all must agree, else an error asks for this option).
  std::optional<double> sample_rate_hz;
  identify::IdentifyOptions identify;
  // Per axis, what to do about a constant load torque T_L (docs/friction-identification.md,
  // "Constant load torque"); an axis not listed takes identify.friction.load_torque (automatic).
  std::map<std::string, LoadTorqueSetting> load_torque;
  frf::FrfOptions frf;
  modal::ModalFitOptions modal;
  compensator::CompensatorOptions compensator;  // sample_time_s is set from the sample rate
  // Noise floor used when the impulse record shows no noise before the hits (a noise-free
  // synthetic record): one-sided PSD of the disturbance torque, (N·m)²/Hz, relative to the
  // squared RMS of the response to the hits over the Nyquist band.
  double noise_floor_relative = 1e-6;
  void validate() const;  // InputError naming the field
};

// Wall time per stage of one axis.
struct StageTimes {
  double read_s = 0, sweep_s = 0, frf_s = 0, modal_s = 0, compensator_s = 0;
  double total() const { return sweep_s + frf_s + modal_s + compensator_s; }
};

struct AxisRefit {
  std::string axis;
  std::string sweep_run;    // empty: none found
  std::string impulse_run;  // empty: none found
  std::optional<identify::SweepIdentification> sweep;
  std::optional<frf::FrfResult> frf;
  std::optional<modal::ModalFitResult> modal;
  std::optional<compensator::CompensatorResult> compensator;
  std::optional<profile::AxisProfile> profile;  // set when every part succeeded
  // One-line reasons naming the run and dataset ("cap.h5: /runs/impulse_X_1: ..."), in order.
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
  StageTimes times;
  bool ok() const { return profile.has_value(); }
};

struct RefitResult {
  std::string capture_file;
  std::string capture_sha256;
  double read_s = 0.0;  // reading and validating the capture
  std::vector<AxisRefit> axes;
  std::vector<std::string> warnings;  // of the capture as a whole
  // Every axis that succeeded; none when no axis did.
  std::optional<profile::Profile> profile;
  bool all_ok() const;
  // The summary a commissioning engineer reads: one row per axis with J_e, friction, modes,
  // bandwidth (compensated / uncompensated), hits accepted, and the reason for a failed axis.
  std::string summary_table() const;
  // Every error as one line ("axis Y: ..."), for stderr.
  std::vector<std::string> error_lines() const;
};

// Fits one axis from the given runs (either may be null: that part then fails with the reason).
AxisRefit refit_axis(const capture::Capture& capture, const std::string& axis,
                     const capture::Run* sweep, const capture::Run* impulse, double sample_rate_hz,
                     const RefitOptions& options);

// Reads the capture and refits every (selected) axis. Throws IoError / InputError only when the
// file cannot be read or is not a capture, or the options are invalid; per-axis failures are in
// the result.
RefitResult refit_capture(const std::filesystem::path& capture_file,
                          const RefitOptions& options = {});

// The same on a capture already read (`sha256` goes into the provenance as given).
RefitResult refit_capture(const capture::Capture& capture, const std::string& sha256,
                          const RefitOptions& options = {});

// The profile document `drivecal refit` writes: profile::profile_to_json of result.profile plus
// the extension fields of each axis's validation (docs/profile-format.md): measured_bandwidth_hz
// (the compensator on the measured FRF, docs/compensator.md "Validation on the measured FRF") and
// measured_band_max_hz (where the coherence ends that check). InputError without a profile.
nlohmann::ordered_json profile_document(const RefitResult& result);
// Writes it through a temporary in the same directory and a rename (as
// profile::write_profile_file).
void write_profile(const RefitResult& result, const std::string& file_name);

}  // namespace drivecal::refit
