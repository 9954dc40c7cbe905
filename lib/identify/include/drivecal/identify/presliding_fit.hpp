#pragma once
// Dynamic LuGre parameters σ0 (bristle stiffness) and σ1 (bristle damping) from the pre-sliding
// segments (docs/friction-identification.md, "Pre-sliding"), method-notes §3: the bristle state z
// is simulated with physics' exact per-step update (lugre.hpp L5–L7) driven by the measured motor
// angle, the static map fixed at its fit, and the mean friction over each step is fitted to the
// measured T_m − J_e·dΩ/dt by Ceres (autodiff through the scalar-templated model):
//
//   r_k = ȳ_k − T̄_f,k(σ0, σ1, F0),     ȳ_k = mean T_m − J_e·â_k over step k      (P1)
//
// Each stroke between two turning points is simulated on its own from its departure to its
// arrival, with F0 = σ0·z(0) its initial friction torque (a nuisance parameter per stroke): the
// rests at the turning points are left out, because there sub-resolution dither (loop noise)
// relaxes the real bristle state (LuGre's drift, σ0·|v|·z/g with v the unseen dither) while a
// model driven by the quantised angle holds it. The global start for σ0 is a DIRECT-L search over
// log σ0 (σ1 = 0); σ1 starts from the linear least squares given σ0.
//
// A quantised angle record (a staircase at creep speed: ≥ 10 % of consecutive stroke samples
// repeat) is fitted twice, as recorded and reconstructed from its level crossings
// (level_crossing.hpp); the fit that explains the torque better (per-stroke Gaussian likelihood)
// is reported. Smoothing a staircase puts errors into the regressor of σ1 that attenuate σ1 and
// hide its uncertainty.
//
// Uncertainty: statistical ⊕ method. Statistical: the larger of the covariance scaled by the
// residual variance and the residuals' integrated autocorrelation time, and the cluster-robust
// covariance with the strokes as clusters. Method: the change of the result at half the step rate
// (how well the record resolves the bristle transitions), the evidence-weighted spread between the
// two angle reconstructions, and for a quantised record the resolution check (the fitted model's
// torque on the fitted angle, recorded again in counts and refitted: how the measurement chain
// scales σ1). σ1 is weakly identifiable (its term σ1·dz/dt is small at pre-sliding speeds): its
// standard deviation says so. docs/friction-identification.md gives the rules.
//
// Optionally (fit_dither) the drift during slow turning is modelled too: each step becomes two
// exact half steps at v ± v_d (net motion v·H) with a fitted dither amplitude v_d, so the
// relaxation σ0·|v|·z/g sees the dither where the motion is slower than it. It describes dither
// dominated records better but trades σ0 against σ1 and v_d; off by default.

#include <optional>
#include <string>
#include <vector>

#include "drivecal/identify/estimate.hpp"
#include "drivecal/identify/segmentation.hpp"
#include "drivecal/identify/static_friction_fit.hpp"
#include "drivecal/identify/sweep_signals.hpp"

namespace drivecal::identify {

struct PreslidingOptions {
  // The fit runs at most at this rate: the record is cut into steps of a whole number of samples
  // (block means of the torque, the angle at the step boundaries).
  double max_fit_rate_hz = 2000.0;
  // Savitzky–Golay window (quadratic, zero phase) on the motor angle before the fit, against
  // position quantisation. The torque is used raw (white noise; the model is nonlinear).
  double smoothing_window_s = 0.005;
  // Search range of σ0 around the scale g/resolution (N·m/rad): the data cannot tell stiffness
  // above the torque per angle count, nor below the torque per largest stroke.
  double sigma0_search_decades = 1.0;  // beyond both ends
  int global_evaluations = 60;    // NLopt DIRECT-L budget over log σ0 (doubled with fit_dither)
  bool fit_dither = false;        // fit the dither amplitude v_d as well (see above)
  int max_iterations = 100;       // Ceres
  int max_series_points = 20000;  // measured/fitted series kept for plots (thinned)
  // Throws InputError naming the violated field ("PreslidingOptions.<field>").
  void validate() const;
};

struct PreslidingSample {
  double t_s = 0.0;          // middle of the fit step
  double angle_rad = 0.0;    // motor angle relative to the stroke start
  double measured_Nm = 0.0;  // ȳ_k
  double fitted_Nm = 0.0;    // mean LuGre friction over the step
};

struct PreslidingFit {
  bool identified = false;
  std::string reason;  // why not identified (e.g. no pre-sliding segment)
  Estimate sigma0_Nm_per_rad;
  Estimate sigma1_Nms_per_rad;
  double correlation = 0.0;  // of σ0 and σ1
  // Parts of the standard deviations (combined in quadrature into the estimates' std).
  double sigma0_statistical_std = 0.0, sigma0_method_std = 0.0;
  double sigma1_statistical_std = 0.0, sigma1_method_std = 0.0;
  // The statistical part is the larger of: the covariance scaled by the residual variance and τ
  // (scaled), and the cluster-robust covariance with the strokes as clusters (stroke).
  double sigma0_scaled_std = 0.0, sigma1_scaled_std = 0.0;
  double sigma0_stroke_std = 0.0, sigma1_stroke_std = 0.0;
  // The method part combines in quadrature: the change at half the step rate, and the spread
  // between the two angle reconstructions weighted by the evidence (reconstruction).
  double sigma0_half_rate_std = 0.0, sigma1_half_rate_std = 0.0;
  double sigma0_reconstruction_std = 0.0, sigma1_reconstruction_std = 0.0;
  double sigma0_resolution_std = 0.0, sigma1_resolution_std = 0.0;
  // Resolution check of a quantised record (docs): the fitted model with σ1 = generated predicts
  // the torque, the angle is recorded again in counts and fitted: σ1 seen, attenuation = seen /
  // generated (1 if not run). The statistical part of σ1 is divided by the attenuation.
  double resolution_sigma1_generated = 0.0, resolution_sigma1_seen = 0.0;
  double sigma1_attenuation = 1.0;
  // Angle reconstruction. A quantised record (this fraction of consecutive stroke samples
  // repeat, at least 10 %) is fitted twice, as recorded and reconstructed from its level
  // crossings (level_crossing.hpp); the fit with the smaller sum of squares is reported, the
  // other one (its σ0, σ1, RMS) with its posterior weight.
  double repeated_angle_fraction = 0.0;
  bool angle_from_level_crossings = false;  // the reported fit uses the reconstruction
  double alternative_angle_weight = 0.0;    // 0: no alternative fitted (or none plausible)
  double alternative_sigma0_Nm_per_rad = 0.0, alternative_sigma1_Nms_per_rad = 0.0;
  double alternative_rms_residual_Nm = 0.0;
  bool sigma0_at_search_limit = false;  // the std of σ0 is then +inf
  // Amplitude v_d of the unseen dither (fit_dither only; a nuisance parameter, rad/s).
  double dither_velocity_rad_per_s = 0.0;
  std::vector<double> initial_friction_Nm;  // F0 per stroke
  double rms_residual_Nm = 0.0;
  double autocorrelation_samples = 1.0;  // τ of the residuals, in fit steps
  double fit_rate_hz = 0.0;
  int segments = 0;
  int strokes = 0;  // fitted strokes (each with its F0)
  int steps = 0;
  // Pre-sliding damping ratio ζ = (σ1 + σ2)/(2·sqrt(σ0·J_e)) and the passivity bound of
  // Åström & Canudas-de-Wit (2008) on it (method-notes §3).
  double damping_ratio = 0.0;
  double passivity_damping_limit = 0.0;
  std::vector<PreslidingSample> series;
  std::vector<std::string> warnings;
  std::string report() const;
};

// `inertia_kgm2`: J_e for the inertia term (0 if unknown: the term is then left out, with a
// warning). Never throws for bad data; InputError for bad options.
PreslidingFit fit_presliding(const SweepSignals& signals, const SweepSegmentation& segmentation,
                             const StaticFrictionFit& friction, std::optional<double> inertia_kgm2,
                             const PreslidingOptions& options = {});

}  // namespace drivecal::identify
