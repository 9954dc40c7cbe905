#pragma once
// The static friction map per direction from plateau means (docs/friction-identification.md,
// "Static friction map"), method-notes §3:
//
//   T_ss(v) = (T_C + (T_S − T_C)·exp(−(v/v_s)²))·sgn(v) + σ2·v        (S1, lugre.hpp L4)
//
// fitted to the plateau mean torques of one direction weighted by their standard errors. The
// Stribeck velocity makes the problem non-convex; for fixed v_s it is linear in (T_C, T_S − T_C,
// σ2), so a global search over log v_s (NLopt DIRECT-L) of the profiled weighted sum of squares
// gives the start, and Ceres refines all four with bounds (T_C > 0, T_S ≥ T_C, v_s > 0, σ2 ≥ 0).
//
// Constant load torque (docs/friction-identification.md, "Constant load torque"): a torque T_L
// the drive carries at every speed (a vertical axis's net weight) adds to both directions' plateau
// torques alike; a sweep cannot tell it from a difference of the two Coulomb levels. When the
// plateaus show a direction offset larger than friction asymmetry plausibly explains, T_L is
// estimated under the convention that both directions have one Coulomb level:
//
//   T(v) = T_L + T_ss,dir(v),   T_C+ = T_C−                                          (S2)

#include <string>
#include <vector>

#include "drivecal/identify/estimate.hpp"
#include "drivecal/identify/segmentation.hpp"
#include "drivecal/physics/lugre.hpp"

namespace drivecal::identify {

// What the fit does about a constant load torque T_L (S2).
enum class LoadTorqueMode {
  automatic,  // estimated when the matched plateaus' offset ratio exceeds load_detection_ratio
  none,       // never estimated: an offset stays in the two directions' Coulomb levels
};

struct StaticFrictionOptions {
  LoadTorqueMode load_torque = LoadTorqueMode::automatic;
  // The detection statistic r = |T_0| / T̄ over plateau pairs of equal speed in both directions,
  // T_0 the mean half-sum of their torques (the offset common to both directions) and T̄ the mean
  // half-difference (the friction): above this, T_L is estimated. 0.1 = the Coulomb levels of
  // the two directions would differ by more than 1.1/0.9 − 1 ≈ 22 %, which a preloaded ball
  // screw's friction does not (the test drives: r ≤ 0.04), while the net weight of a vertical
  // axis whose counterbalance leaves a tenth of the friction already does.
  double load_detection_ratio = 0.1;
  int min_plateaus = 5;  // per direction: fewer and the direction is not identified
  // Floor on each plateau's standard error, as a fraction of the direction's median |T|, so that
  // the weights reflect model error (position-dependent friction, ripple) rather than only noise.
  double uncertainty_floor_fraction = 0.002;
  // Search range of v_s: [slowest plateau speed / stribeck_search_below, fastest plateau speed].
  double stribeck_search_below = 4.0;
  int global_evaluations = 200;  // NLopt DIRECT-L budget of the 1-D search over log v_s
  int max_iterations = 200;      // Ceres
  int curve_points = 200;        // samples of the fitted curve for plots
  // Throws InputError naming the violated field ("StaticFrictionOptions.<field>").
  void validate() const;
};

// One plateau in the fit, with the fitted value.
struct FrictionPoint {
  double velocity_rad_per_s = 0.0;  // signed
  double torque_Nm = 0.0;           // plateau mean (signed)
  double torque_std_Nm = 0.0;       // weight used (after the floor)
  double fitted_Nm = 0.0;           // T_ss(v)
  double residual_Nm = 0.0;         // torque − fitted
};

struct CurvePoint {
  double velocity_rad_per_s = 0.0;
  double torque_Nm = 0.0;
};

struct DirectionFrictionFit {
  int direction = 0;  // +1 or −1
  bool identified = false;
  std::string reason;                // why not identified
  Estimate coulomb_Nm;               // T_C (magnitude)
  Estimate static_Nm;                // T_S (magnitude)
  Estimate stribeck_velocity_rad_s;  // v_s
  Estimate viscous_Nms_per_rad;      // σ2
  double rms_residual_Nm = 0.0;      // unweighted RMS of the plateau residuals
  // Reduced χ² of the weighted fit; the covariance is scaled by max(1, χ²_red) (Birge ratio)
  // so that model error the standard errors do not cover widens the uncertainty.
  double reduced_chi_squared = 0.0;
  int plateaus = 0;
  std::vector<FrictionPoint> points;  // in order of |v|
  std::vector<CurvePoint> curve;      // T_ss over the plateau speed range (log-spaced, signed)
  std::vector<std::string> warnings;

  // As LuGre parameters (σ0, σ1 left at the given values).
  physics::LuGreParameters lugre(double sigma0_Nm_per_rad, double sigma1_Nms_per_rad) const;
};

// The constant load torque T_L (S2): estimated here, given by the user, or none.
struct LoadTorqueEstimate {
  enum class Source { none, estimated, given };
  Source source = Source::none;
  Estimate load_torque_Nm{0.0, 0.0};  // T_L, contract sign of T_c (0 ± 0 with source none)
  // Detection statistic r = |T_0|/T̄ (NaN when fewer than two plateau pairs match) and T_0.
  double offset_ratio = 0.0;
  double offset_Nm = 0.0;
  int matched_pairs = 0;
  std::string decision;  // one line: what was decided and why
  bool present() const noexcept { return source != Source::none; }
};

struct StaticFrictionFit {
  DirectionFrictionFit positive;  // v > 0
  DirectionFrictionFit negative;  // v < 0 (magnitudes: T_C, T_S > 0 oppose the motion)
  // With load.source == estimated the two direction fits are of the plateau torques minus T_L.
  LoadTorqueEstimate load;

  bool any_identified() const noexcept { return positive.identified || negative.identified; }
  // The direction identified for v's sign, or the other one if that is the only one.
  const DirectionFrictionFit& for_direction(int direction) const noexcept;
  // Directional LuGre parameters: each direction its own static map (a missing direction takes
  // the other one's), σ0 and σ1 shared.
  physics::DirectionalLuGreParameters lugre(double sigma0_Nm_per_rad,
                                            double sigma1_Nms_per_rad) const;
  std::string report() const;
};

// The detection statistic of (S2) on the plateaus: pairs of one plateau per direction at equal
// speed (the negative direction interpolated linearly in |v| within its speed range).
LoadTorqueEstimate load_torque_offset(const std::vector<Plateau>& plateaus);

// Fits both directions from the plateaus, with T_L per options.load_torque. Never throws for bad
// data (a direction is then not identified, with the reason); throws InputError for invalid
// options.
StaticFrictionFit fit_static_friction(const std::vector<Plateau>& plateaus,
                                      const StaticFrictionOptions& options = {});

}  // namespace drivecal::identify
