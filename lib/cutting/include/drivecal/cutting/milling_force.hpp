#pragma once
// Mechanistic milling forces integrated over flutes, axial slices and helix lag
// (Altintas, Manufacturing Automation, ch. 2; docs/cutting-model.md).
//
// Conventions (docs/cutting-model.md): the spindle turns clockwise seen from above (M3), so a
// tooth's angle θ decreases with time; tooth j's edge at height z lies at
//   θ_j(z) = θ_spindle + j·2π/N + z·tan β / R     (helix lag, docs/cutting-model.md eq. 3)
// (R = D/2): tooth j+1 trails tooth j by one pitch and sweeps tooth j's path 2π/(N·Ω) later.
// (θ as in engagement.hpp). The feed per tooth is a vector in the XY plane; the uncut chip
// thickness of tooth j is
//   h_j = m_j·(f_t · u_j) + (r_j − r_{j−m_j})                                  (runout, breakage)
// with u_j the edge's radial unit vector, m_j the number of pitches back to the previous tooth
// that still cuts (1 normally, 2 when the tooth in front is broken) and r_j the tooth's
// effective radius (runout). Only teeth inside an engaged interval of their slice with h_j > 0
// cut. Forces are those ON THE TOOL, machine frame, in N.

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "drivecal/cutting/engagement.hpp"
#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"

namespace drivecal::cutting {

constexpr std::size_t kMaxFlutes = 16;

// What the edges are like now (virtual-tnc changes it during a run; the virtual model keeps
// the defaults). Plain data, no allocation.
struct EdgeState {
  std::array<bool, kMaxFlutes> broken{};  // tooth j no longer cuts (chip taken by tooth j+1)
  bool tip_lost = false;                  // the whole cutting part is gone: no tooth cuts
  double edge_factor = 1.0;               // multiplies K_*e (flank wear: rubbing grows)
  double cutting_factor = 1.0;            // multiplies K_*c
};

struct ForceSample {
  Eigen::Vector3d force_N{0.0, 0.0, 0.0};  // on the tool, machine frame
  double torque_Nm = 0.0;                  // spindle torque resisting the rotation (>= 0 cutting)
  double power_W = 0.0;                    // torque · spindle speed
  double max_chip_thickness_m = 0.0;
  int cutting_teeth = 0;
};

// Aggregates over one revolution sampled at samples_per_tooth points per tooth period.
struct RevolutionForces {
  Eigen::Vector3d mean_force_N{0.0, 0.0, 0.0};  // per revolution mean
  Eigen::Vector3d peak_force_N{0.0, 0.0, 0.0};  // per revolution max |F_i| per component (signed
                                                // value at the max magnitude)
  double mean_resultant_N = 0.0;                // mean of |F_xy|
  double peak_resultant_N = 0.0;                // max of |F_xy|
  double mean_torque_Nm = 0.0;
  double peak_torque_Nm = 0.0;
  double mean_power_W = 0.0;
  std::array<double, kMaxFlutes> tooth_mean_torque_Nm{};    // mean over each tooth period
  std::array<double, kMaxFlutes> tooth_mean_resultant_N{};  // mean |F_xy| over each tooth period
  // Process gain: ∂(mean |F_xy|)/∂f_t and ∂(mean torque)/∂f_t at this engagement (N/m, Nm/m),
  // what the adaptive feed control uses.
  double resultant_gain_N_per_m = 0.0;
  double torque_gain_Nm_per_m = 0.0;
};

class MillingForceModel {
 public:
  MillingForceModel(const Tool& tool, const CuttingCoefficients& coefficients);
  // Instantaneous forces at spindle angle theta_spindle_rad (tooth 0's edge at the tip).
  // spindle_speed_rad_per_s > 0 for power only. noexcept, no allocation.
  ForceSample at(const Engagement& engagement, double theta_spindle_rad,
                 const Eigen::Vector2d& feed_per_tooth_m, double spindle_speed_rad_per_s,
                 const EdgeState& edges = {}) const noexcept;
  // One revolution starting at theta0_rad, clockwise. samples_per_tooth >= 4 (clamped to
  // [4, 4096]); samples at the midpoints θ0 − (k + ½)·2π/(N·S) (docs/cutting-model.md eq. 10).
  // Tooth period p holds the spindle angles (θ0 − (p+1)·2π/N, θ0 − p·2π/N]. The process gains
  // are analytic derivatives of the sampled means (eq. 11).
  RevolutionForces revolution(const Engagement& engagement, const Eigen::Vector2d& feed_per_tooth_m,
                              double spindle_speed_rad_per_s, int samples_per_tooth = 32,
                              double theta0_rad = 0.0, const EdgeState& edges = {}) const noexcept;
  const Tool& tool() const noexcept;
  const CuttingCoefficients& coefficients() const noexcept;

 private:
  Tool tool_;
  CuttingCoefficients coefficients_;
};

}  // namespace drivecal::cutting
