// Profile::validate (docs/profile-format.md, "Validation").
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::profile {
namespace {

std::string format_number(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

// Raises InputError with where = "<source>: field '<path>'".
class Checker {
 public:
  explicit Checker(std::string source) : source_(std::move(source)) {}

  void require(bool ok, const std::string& path, const std::string& what,
               const std::string& hint = {}) const {
    if (!ok) fail(path, what, hint);
  }
  [[noreturn]] void fail(const std::string& path, const std::string& what,
                         const std::string& hint = {}) const {
    throw InputError(what, source_ + ": field '" + path + "'", hint);
  }

  void finite(double x, const std::string& path) const {
    require(std::isfinite(x), path, "value is not finite");
  }
  void positive(double x, const std::string& path, double max) const {
    finite(x, path);
    require(x > 0.0 && x <= max, path,
            "value " + format_number(x) + " is outside (0, " + format_number(max) + "]");
  }
  void non_negative(double x, const std::string& path) const {
    finite(x, path);
    require(x >= 0.0, path, "value " + format_number(x) + " is negative");
  }
  void optional_non_negative(const std::optional<double>& x, const std::string& path) const {
    if (x) non_negative(*x, path);
  }

  // The LuGre rules of physics::LuGreParameters::validate, reported in this file's format.
  void friction(const physics::LuGreParameters& p, const std::string& path) const {
    try {
      p.validate(path);
    } catch (const InputError& e) {
      fail(e.where(), e.what_part(), e.hint());
    }
  }
  void friction_std(const physics::LuGreParameters& p, const std::string& path) const {
    non_negative(p.coulomb_Nm, path + ".coulomb_Nm");
    non_negative(p.static_Nm, path + ".static_Nm");
    non_negative(p.stribeck_velocity_rad_s, path + ".stribeck_velocity_rad_s");
    non_negative(p.viscous_Nms_per_rad, path + ".viscous_Nms_per_rad");
    non_negative(p.sigma0_Nm_per_rad, path + ".sigma0_Nm_per_rad");
    non_negative(p.sigma1_Nms_per_rad, path + ".sigma1_Nms_per_rad");
  }

  void matrix(const Eigen::MatrixXd& m, const std::string& path, Eigen::Index rows,
              Eigen::Index cols, const std::string& hint) const {
    if (m.rows() != rows || m.cols() != cols) {
      fail(path,
           "is " + std::to_string(m.rows()) + "×" + std::to_string(m.cols()) + ", expected " +
               std::to_string(rows) + "×" + std::to_string(cols),
           hint);
    }
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        finite(m(i, j), path + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
    }
  }

 private:
  std::string source_;
};

// Largest eigenvalue modulus of a square matrix; NaN when the eigenvalues cannot be computed.
double spectral_radius(const Eigen::MatrixXd& a) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return std::nan("");
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

constexpr double kMaxDatasheetValue = 1e4;  // N·m/A, mm: generous bounds against unit slips
constexpr double kMaxInertiaKgm2 = 1e4;
constexpr double kMaxModeFrequencyHz = 1e6;

void validate_compensator(const Checker& check, const Compensator& c, double sample_rate_hz,
                          const std::string& path) {
  check.positive(c.sample_time_s, path + ".sample_time_s", 1.0);
  const double product = c.sample_time_s * sample_rate_hz;
  check.require(std::abs(product - 1.0) <= kSampleTimeTolerance, path + ".sample_time_s",
                "sample time " + format_number(c.sample_time_s) +
                    " s does not match sample_rate_hz " + format_number(sample_rate_hz) +
                    " (expected " + format_number(1.0 / sample_rate_hz) + " s)",
                "the compensator must be built for the rate the runtime samples at");
  const Eigen::Index n = c.A.rows();
  check.require(n >= 1 && n <= kMaxCompensatorStates, path + ".A",
                "has " + std::to_string(n) + " rows, expected 1 to " +
                    std::to_string(kMaxCompensatorStates) + " states");
  check.matrix(c.A, path + ".A", n, n, "A is square, one row and column per state");
  check.matrix(c.B, path + ".B", n, 1, "B has one row per state and one column (the input u)");
  check.matrix(c.C, path + ".C", 1, n, "C has one row (the output T_a) and one column per state");
  check.matrix(c.D, path + ".D", 1, 1, "D is 1×1");
  const double rho = spectral_radius(c.A);
  check.require(std::isfinite(rho), path + ".A", "its eigenvalues cannot be computed");
  check.require(
      rho <= 1.0 - kStabilityMargin, path + ".A",
      "spectral radius " + format_number(rho) + " is not below 1: the compensator is unstable",
      "the compensator must be a strictly stable discrete system");
  if (c.process_noise_Nm2) check.non_negative(*c.process_noise_Nm2, path + ".process_noise_Nm2");
  if (c.measurement_noise_Nm2) {
    check.non_negative(*c.measurement_noise_Nm2, path + ".measurement_noise_Nm2");
  }
}

void validate_axis(const Checker& check, const AxisProfile& a, double sample_rate_hz,
                   const std::string& path) {
  check.positive(a.torque_constant_Nm_per_A, path + ".torque_constant_Nm_per_A",
                 kMaxDatasheetValue);
  check.positive(a.screw_lead_mm, path + ".screw_lead_mm", kMaxDatasheetValue);
  check.positive(a.efficiency, path + ".efficiency", 1.0);
  check.positive(a.inertia_kgm2, path + ".inertia_kgm2", kMaxInertiaKgm2);
  check.optional_non_negative(a.inertia_std_kgm2, path + ".inertia_std_kgm2");
  check.friction(a.friction, path + ".friction");
  if (a.friction_std) check.friction_std(*a.friction_std, path + ".friction_std");
  if (a.friction_negative) check.friction(*a.friction_negative, path + ".friction_negative");
  if (a.friction_negative_std) {
    check.friction_std(*a.friction_negative_std, path + ".friction_negative_std");
  }
  if (a.load_torque_Nm) check.finite(*a.load_torque_Nm, path + ".load_torque_Nm");
  check.optional_non_negative(a.load_torque_std_Nm, path + ".load_torque_std_Nm");
  const auto second_order = [&](const std::vector<Mode>& terms, const std::string& key) {
    for (std::size_t k = 0; k < terms.size(); ++k) {
      const Mode& m = terms[k];
      const std::string mode_path = path + "." + key + "[" + std::to_string(k) + "]";
      check.positive(m.frequency_hz, mode_path + ".frequency_hz", kMaxModeFrequencyHz);
      check.positive(m.damping_ratio, mode_path + ".damping_ratio", kMaxDampingRatio);
      check.finite(m.residue, mode_path + ".residue");
      check.finite(m.residue_s, mode_path + ".residue_s");
    }
  };
  second_order(a.modes, "modes");
  second_order(a.damped_pairs, "damped_pairs");
  for (std::size_t k = 0; k < a.real_poles.size(); ++k) {
    const std::string pole_path = path + ".real_poles[" + std::to_string(k) + "]";
    check.positive(a.real_poles[k].frequency_hz, pole_path + ".frequency_hz", kMaxModeFrequencyHz);
    check.finite(a.real_poles[k].residue, pole_path + ".residue");
  }
  check.finite(a.direct_term, path + ".direct_term");
  validate_compensator(check, a.compensator, sample_rate_hz, path + ".compensator");
  const double nyquist_hz = 0.5 * sample_rate_hz;
  check.non_negative(a.validation.bandwidth_hz, path + ".validation.bandwidth_hz");
  check.require(a.validation.bandwidth_hz <= nyquist_hz * (1.0 + kSampleTimeTolerance),
                path + ".validation.bandwidth_hz",
                "bandwidth " + format_number(a.validation.bandwidth_hz) +
                    " Hz is above the Nyquist frequency " + format_number(nyquist_hz) + " Hz");
  check.optional_non_negative(a.validation.uncompensated_bandwidth_hz,
                              path + ".validation.uncompensated_bandwidth_hz");
  check.optional_non_negative(a.validation.noise_rms_gain, path + ".validation.noise_rms_gain");
  check.require(a.provenance.is_object(), path + ".provenance", "expected a JSON object");
}

}  // namespace

void Profile::validate(const std::string& source) const {
  const Checker check(source);
  check.finite(sample_rate_hz, "sample_rate_hz");
  check.require(sample_rate_hz >= kMinSampleRateHz && sample_rate_hz <= kMaxSampleRateHz,
                "sample_rate_hz",
                "value " + format_number(sample_rate_hz) + " is outside [" +
                    format_number(kMinSampleRateHz) + ", " + format_number(kMaxSampleRateHz) + "]");
  check.require(!axes.empty(), "axes", "the profile has no axis");
  for (const auto& [name, axis] : axes) {
    check.require(!name.empty(), "axes", "an axis has an empty name");
    validate_axis(check, axis, sample_rate_hz, "axes." + name);
  }
  if (spindle) {
    check.positive(spindle->torque_constant_Nm_per_A, "spindle.torque_constant_Nm_per_A",
                   kMaxDatasheetValue);
    if (spindle->inertia_kgm2) {
      check.positive(*spindle->inertia_kgm2, "spindle.inertia_kgm2", kMaxInertiaKgm2);
    }
    if (spindle->friction) check.friction(*spindle->friction, "spindle.friction");
  }
  check.require(provenance.is_object(), "provenance", "expected a JSON object");
}

}  // namespace drivecal::profile
