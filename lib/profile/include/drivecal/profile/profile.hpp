#pragma once
// The machine profile: what `drivecal refit` writes and the runtime loads
// (../shared/contract.md, "Machine profile (JSON), format version 1"; docs/profile-format.md).
// Plain structs in SI units (screw lead in mm, as in the contract); profile_io.hpp reads and writes
// them as JSON. Every field documented here maps to one JSON key of the same name.

#include <Eigen/Core>
#include <complex>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/physics/lugre.hpp"

namespace drivecal::profile {

inline constexpr const char* kFormatName = "drivecal-profile";
inline constexpr int kFormatVersion = 1;

// Limits the validation enforces (docs/profile-format.md, "Validation").
inline constexpr double kMinSampleRateHz = 1.0;
inline constexpr double kMaxSampleRateHz = 1e6;
inline constexpr double kMaxDampingRatio = 100.0;  // overdamped pairs (ζ > 1) are allowed
inline constexpr int kMaxCompensatorStates = 256;  // bounds the stability check's cost
// |sample_time_s · sample_rate_hz − 1| must be below this: the compensator is built for the rate
// the runtime samples at.
inline constexpr double kSampleTimeTolerance = 1e-6;
// The compensator's state matrix must have spectral radius ≤ 1 − this (strictly stable).
inline constexpr double kStabilityMargin = 1e-12;

// One mode of the fitted disturbance FRF (seed paper eq. 4, contract "modes"):
//   G_k(s) = (residue + residue_s·s) / (s² + 2ζω s + ω²),  ω = 2π·frequency_hz.
struct Mode {
  double frequency_hz = 0.0;   // contract: natural frequency f_k > 0
  double damping_ratio = 0.0;  // contract: ζ_k in (0, kMaxDampingRatio]
  double residue = 0.0;        // contract: α_k in (rad/s)² (G is dimensionless, N·m per N·m)
  double residue_s = 0.0;  // extension: β_k in rad/s, the numerator's s coefficient (0: absent)
};

// A first-order term of the fitted FRF (extension "real_poles"): residue / (s + 2π·frequency_hz).
struct RealPole {
  double frequency_hz = 0.0;  // corner frequency p/2π > 0 (the pole at s = −2π·frequency_hz)
  double residue = 0.0;       // r in rad/s
};

// The Kalman compensator as a discrete LTI system (contract "compensator"):
//   x[k+1] = A x[k] + B u[k],  y[k] = C x[k] + D u[k]
// u: the disturbance torque of eq. 1 (T_m − J_e dΩ/dt − T_f) in N·m; y: the estimated load torque
// T_a in N·m; one step every sample_time_s. A is n×n, B n×1, C 1×n, D 1×1 with n ≥ 1.
struct Compensator {
  double sample_time_s = 1e-4;  // contract; must equal 1/Profile::sample_rate_hz
  Eigen::MatrixXd A, B, C, D;   // contract
  // Extensions (docs/compensator.md): the noise model the gain was designed with.
  std::optional<double> process_noise_Nm2;      // q: variance of the load-torque random-walk step
  std::optional<double> measurement_noise_Nm2;  // r: variance of the disturbance-torque noise

  int state_count() const { return static_cast<int>(A.rows()); }
  // C (zI − A)⁻¹ B + D at z = e^{j2πf·sample_time_s}.
  std::complex<double> frequency_response(double frequency_hz) const;
};

// Figures of merit of the compensator (contract "validation").
struct Validation {
  // contract: highest frequency up to which |C(e^{jωT})·G(jω)| stays within ±10 % of 1 on the
  // fitted model; 0 ≤ bandwidth_hz ≤ sample_rate_hz/2.
  double bandwidth_hz = 0.0;
  // extension: the same criterion on |G(jω)| alone (no compensation), ≥ 0.
  std::optional<double> uncompensated_bandwidth_hz;
  // extension: RMS gain from white measurement noise on u to the estimate y (≥ 0).
  std::optional<double> noise_rms_gain;
};

struct AxisProfile {
  // Datasheet values (contract), as the capture reported them.
  double torque_constant_Nm_per_A = 0.0;  // K_t > 0
  double screw_lead_mm = 0.0;             // l > 0
  double efficiency = 0.0;                // η in (0, 1]
  // Identified equivalent inertia at the motor (contract) and its standard deviation (extension).
  double inertia_kgm2 = 0.0;  // J_e > 0
  std::optional<double> inertia_std_kgm2;
  // LuGre friction (contract "friction"): applies for v ≥ 0, and for v < 0 too unless
  // friction_negative is given (extension: the parameter set for v < 0).
  physics::LuGreParameters friction;
  std::optional<physics::LuGreParameters> friction_std;           // contract-optional, each ≥ 0
  std::optional<physics::LuGreParameters> friction_negative;      // extension
  std::optional<physics::LuGreParameters> friction_negative_std;  // extension, each ≥ 0
  // Extension: a constant load torque (N·m, sign of the contract's T_c) the drive carries at all
  // times and that is not process load, e.g. the net weight of a vertical axis after its
  // counterbalance (docs/friction-identification.md, "Constant load torque"). The runtime removes
  // it with the friction; a reader that ignores it sees it as a constant load torque, which is
  // what it physically is. Absent: none.
  std::optional<double> load_torque_Nm;
  std::optional<double> load_torque_std_Nm;  // extension, ≥ 0
  // Fitted disturbance FRF (docs/profile-format.md, "Disturbance FRF"):
  //   G(s) = Σ modes + Σ damped_pairs + Σ real_poles + direct_term
  // `modes` are the contract's structural modes (may be empty); the others are extensions: heavily
  // damped pairs (servo-loop poles, ζ may exceed 1), first-order terms and the upper residual.
  std::vector<Mode> modes;
  std::vector<Mode> damped_pairs;
  std::vector<RealPole> real_poles;
  double direct_term = 0.0;
  Compensator compensator;
  Validation validation;
  // Free JSON object (extension): per-axis fit diagnostics, hit decisions, ...
  nlohmann::json provenance = nlohmann::json::object();

  // G(j2πf) of the fitted model (every term above).
  std::complex<double> disturbance_frf(double frequency_hz) const;
  // friction for v ≥ 0 and friction_negative (or friction) for v < 0.
  physics::DirectionalLuGreParameters directional_friction() const;
};

// The spindle drive (extension "spindle", optional; docs/profile-format.md): what the runtime needs
// for the spindle torque T_s = K_t,s·i_s − J_s·dω/dt − T_f,s(ω) (docs/estimation.md, "Spindle").
// Format version 1 has no spindle section in the contract; a profile without it gives no spindle
// torque unless the runtime is told the values (drivecal-monitor --spindle-torque-constant).
struct SpindleProfile {
  double torque_constant_Nm_per_A = 0.0;             // K_t,s > 0 (datasheet)
  std::optional<double> inertia_kgm2;                // J_s > 0: rotor, spindle, holder and tool
  std::optional<physics::LuGreParameters> friction;  // bearing friction (LuGre)
};

struct Profile {
  double sample_rate_hz = 10000.0;          // contract: the runtime's sample rate, in [1 Hz, 1 MHz]
  std::map<std::string, AxisProfile> axes;  // contract: at least one axis, by name ("X", ...)
  std::optional<SpindleProfile> spindle;    // extension: the spindle drive (absent: unknown)
  // Free JSON object (extension): tool version, input file and its hash, date, ...
  nlohmann::json provenance = nlohmann::json::object();

  // Throws InputError whose `where` is "<source>: field '<path>'" for the first violated rule of
  // docs/profile-format.md ("Validation"): ranges, finite values, matrix dimensions, a strictly
  // stable compensator, sample_time_s = 1/sample_rate_hz, bandwidth ≤ Nyquist.
  void validate(const std::string& source = "profile") const;
  // The axis named `name`; InputError naming the axes present when there is none.
  const AxisProfile& axis(const std::string& name) const;
};

}  // namespace drivecal::profile
