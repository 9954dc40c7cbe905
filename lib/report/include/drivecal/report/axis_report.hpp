#pragma once
// The plots of one axis's identification (docs/report.md): what a commissioning engineer looks
// at to judge it. Each part of the input is optional; a plot whose data is absent (or was not
// identified) is not written but listed in AxisReport::skipped with the reason.
//
//   <AXIS>_frf.png            |G|, phase and coherence of the measured FRF with the modal fit
//   <AXIS>_stabilisation.png  the stabilisation diagram under the measured |H1|
//   <AXIS>_stribeck.png       the static friction map per direction and its plateau residuals
//   <AXIS>_presliding.png     the pre-sliding fit (σ0, σ1): torque over time and over the angle
//   <AXIS>_inertia.png        the ramp fit of J_e
//   <AXIS>_compensation.png   uncompensated and compensated response with the bandwidths, and
//                             the tuning trace

#include <complex>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drivecal/compensator/compensator_design.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "drivecal/identify/sweep_identification.hpp"
#include "drivecal/modal/modal_fit.hpp"

namespace drivecal::report {

struct AxisReportInput {
  std::string axis;  // "X": names the files and titles; letters, digits, '_' and '-' only
  const identify::SweepIdentification* sweep = nullptr;         // null: no sweep plots
  const frf::FrfResult* frf = nullptr;                          // null: no measured FRF
  const modal::ModalFitResult* modal = nullptr;                 // null: no fit, no diagram
  const compensator::CompensatorResult* compensator = nullptr;  // null: no compensation plot
  // Optional reference FRF G(j2πf) (e.g. the true plant in tests or a demo); empty: none. Drawn
  // beside the fit, and the compensator's response on it with its bandwidth.
  std::function<std::complex<double>(double frequency_hz)> reference_frf;
  std::string reference_label = "true plant";
  int width_px = 1200;  // page size of every plot
  int height_px = 900;
};

struct ReportFile {
  std::filesystem::path path;
  std::string title;  // the figure's title, e.g. "X: disturbance FRF G = T_m/T_c"
};

struct AxisReport {
  std::vector<ReportFile> files;     // in the order listed above
  std::vector<std::string> skipped;  // "<name>: <reason>", e.g. "inertia: not identified: ..."
};

// Writes the plots of one axis into `directory` (created if missing). Throws InputError for an
// invalid axis name or page size, IoError (naming the path) when a file cannot be written.
AxisReport write_axis_report(const std::filesystem::path& directory, const AxisReportInput& input);

}  // namespace drivecal::report
