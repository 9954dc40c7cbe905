#include "estimation/estimation_fixture.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "drivecal/physics/drive.hpp"
#include "drivecal/physics/lugre.hpp"

namespace drivecal::estimation::testing {
namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = physics::kTwoPi;

struct ContinuousSystem {
  Eigen::MatrixXd A, B, C, D;
};

// (D1): exp([[A, B], [0, 0]]·T).
DiscreteSystem zero_order_hold(const ContinuousSystem& c, double T) {
  const Eigen::Index n = c.A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = c.A * T;
  M.topRightCorner(n, 1) = c.B * T;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, 1), c.C, c.D, T};
}

// (R1) for one second-order term (α + β s)/(s² + 2ζω s + ω²).
void add_pair(ContinuousSystem& s, Eigen::Index at, double f_hz, double zeta, double alpha,
              double beta) {
  const double w = kTwoPi * f_hz;
  s.A(at, at + 1) = w;
  s.A(at + 1, at) = -w;
  s.A(at + 1, at + 1) = -2.0 * zeta * w;
  s.B(at + 1, 0) = w;
  s.C(0, at) = alpha / (w * w);
  s.C(0, at + 1) = beta / w;
}

}  // namespace

DiscreteSystem disturbance_model(const profile::AxisProfile& axis, double T) {
  const Eigen::Index pairs =
      static_cast<Eigen::Index>(axis.modes.size() + axis.damped_pairs.size());
  const Eigen::Index n = 2 * pairs + static_cast<Eigen::Index>(axis.real_poles.size());
  ContinuousSystem s{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, 1),
                     Eigen::MatrixXd::Zero(1, n),
                     Eigen::MatrixXd::Constant(1, 1, axis.direct_term)};
  Eigen::Index at = 0;
  for (const auto* list : {&axis.modes, &axis.damped_pairs}) {
    for (const profile::Mode& m : *list) {
      add_pair(s, at, m.frequency_hz, m.damping_ratio, m.residue, m.residue_s);
      at += 2;
    }
  }
  for (const profile::RealPole& p : axis.real_poles) {  // (R2)
    const double pole = kTwoPi * p.frequency_hz;
    s.A(at, at) = -pole;
    s.B(at, 0) = pole;
    s.C(0, at) = p.residue / pole;
    ++at;
  }
  return zero_order_hold(s, T);
}

profile::Compensator design_compensator(const DiscreteSystem& g, const DesignOptions& o) {
  // (K2): x = [x_G; T_c], Φ = [[A_d, B_d], [0, 1]], H = [C_d, D_d], Γ = e_{n+1}; r = 1.
  const Eigen::Index n = g.A.rows(), m = n + 1;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(m, m);
  Phi.topLeftCorner(n, n) = g.A;
  Phi.topRightCorner(n, 1) = g.B;
  Phi(n, n) = 1.0;
  Eigen::RowVectorXd H(m);
  H << g.C.row(0), g.D(0, 0);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(m, m);
  Q(n, n) = o.process_to_measurement_noise;
  const double r = 1.0;
  // Riccati recursion of the a-priori covariance to its fixed point (E1).
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(m, m);
  bool converged = false;
  for (int it = 0; it < 2000000 && !converged; ++it) {
    const Eigen::VectorXd PHt = P * H.transpose();
    const double s = H.dot(PHt) + r;
    Eigen::MatrixXd next = Phi * (P - PHt * PHt.transpose() / s) * Phi.transpose() + Q;
    next = 0.5 * (next + next.transpose());
    converged = (next - P).norm() <= 1e-12 * next.norm();
    P = next;
  }
  if (!converged) throw std::runtime_error("test Riccati recursion did not converge");
  const Eigen::VectorXd L = P * H.transpose() / (H.dot(P * H.transpose()) + r);
  const Eigen::MatrixXd I_LH = Eigen::MatrixXd::Identity(m, m) - L * H;
  Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(m);
  e(n) = 1.0;
  // (K4)
  Eigen::MatrixXd A = Phi * I_LH, B = Phi * L, C = e * I_LH;
  double D = e.dot(L);

  if (o.band_limit_hz > 0.0) {
    // (F1) as two second-order sections in series, continuous, then ZOH; unity at 0 Hz.
    const double w1 = kTwoPi * o.band_limit_hz, w2 = 1.5 * w1;
    ContinuousSystem f{Eigen::MatrixXd::Zero(4, 4), Eigen::MatrixXd::Zero(4, 1),
                       Eigen::MatrixXd::Zero(1, 4), Eigen::MatrixXd::Zero(1, 1)};
    // section 1: ẍ1 + (w1/Q) ẋ1 + w1² x1 = w1² u;   section 2 driven by x1.
    f.A(0, 1) = 1.0;
    f.A(1, 0) = -w1 * w1;
    f.A(1, 1) = -w1 / o.band_limit_q;
    f.B(1, 0) = w1 * w1;
    f.A(2, 3) = 1.0;
    f.A(3, 2) = -w2 * w2;
    f.A(3, 3) = -std::sqrt(2.0) * w2;
    f.A(3, 0) = w2 * w2;
    f.C(0, 2) = 1.0;
    const DiscreteSystem fd = zero_order_hold(f, g.sample_time_s);
    // Series: filter input = Kalman output y = C x + D u.
    Eigen::MatrixXd As = Eigen::MatrixXd::Zero(m + 4, m + 4);
    As.topLeftCorner(m, m) = A;
    As.bottomLeftCorner(4, m) = fd.B * C;
    As.bottomRightCorner(4, 4) = fd.A;
    Eigen::MatrixXd Bs(m + 4, 1);
    Bs << B, fd.B * D;
    Eigen::MatrixXd Cs = Eigen::MatrixXd::Zero(1, m + 4);
    Cs.rightCols(4) = fd.C;
    A = As;
    B = Bs;
    C = Cs;
    D = 0.0;
  }
  profile::Compensator c;
  c.sample_time_s = g.sample_time_s;
  c.A = A;
  c.B = B;
  c.C = C;
  c.D = Eigen::MatrixXd::Constant(1, 1, D);
  c.process_noise_Nm2 = o.process_to_measurement_noise;
  c.measurement_noise_Nm2 = r;
  return c;
}

std::complex<double> response(const DiscreteSystem& s, double frequency_hz) {
  const Complex z = std::exp(Complex(0.0, kTwoPi * frequency_hz * s.sample_time_s));
  const Eigen::Index n = s.A.rows();
  const Eigen::MatrixXcd R = z * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<Complex>();
  const Eigen::VectorXcd x = R.partialPivLu().solve(s.B.cast<Complex>().col(0));
  return (s.C.cast<Complex>().row(0) * x)(0) + s.D(0, 0);
}

double compensated_bandwidth_hz(const profile::Compensator& c, const DiscreteSystem& g) {
  const double nyquist = 0.5 / g.sample_time_s;
  double last = 0.1;
  for (double f = 0.1; f < nyquist; f *= 1.002) {
    const double m = std::abs(c.frequency_response(f) * response(g, f));
    if (std::abs(m - 1.0) > 0.1) return last;
    last = f;
  }
  return nyquist;
}

DesignOptions realistic_design() {
  DesignOptions o;
  o.process_to_measurement_noise = 10.0;  // 265 Hz, noise RMS gain 3.3
  o.band_limit_hz = 500.0;
  o.band_limit_q = 1.0;
  return o;
}

profile::AxisProfile seed_like_axis(double sample_rate_hz, const DesignOptions& options) {
  profile::AxisProfile a;
  a.torque_constant_Nm_per_A = 1.2;
  a.screw_lead_mm = 10.0;
  a.efficiency = 0.9;
  a.inertia_kgm2 = 0.004;
  a.friction = physics::LuGreParameters{};  // the contract's example values
  physics::LuGreParameters negative;
  negative.coulomb_Nm = 0.7;
  negative.static_Nm = 0.9;
  negative.viscous_Nms_per_rad = 0.0025;
  a.friction_negative = negative;
  const double f[] = {40.0, 64.0, 175.0}, zeta[] = {0.05, 0.06, 0.08}, share[] = {1.5, -0.6, 0.1};
  for (int k = 0; k < 3; ++k) {
    const double w = kTwoPi * f[k];
    a.modes.push_back({f[k], zeta[k], share[k] * w * w, 0.0});
  }
  const double T = 1.0 / sample_rate_hz;
  const DiscreteSystem g = disturbance_model(a, T);
  a.compensator = design_compensator(g, options);
  a.validation.bandwidth_hz = compensated_bandwidth_hz(a.compensator, g);
  a.validation.uncompensated_bandwidth_hz = 10.8;
  return a;
}

profile::Profile three_axis_profile(double sample_rate_hz) {
  profile::Profile p;
  p.sample_rate_hz = sample_rate_hz;
  p.axes["X"] = seed_like_axis(sample_rate_hz);
  profile::AxisProfile y = seed_like_axis(sample_rate_hz);
  y.inertia_kgm2 = 0.0067;
  y.friction.coulomb_Nm = 0.75;
  y.friction.static_Nm = 0.95;
  p.axes["Y"] = y;
  profile::AxisProfile z = seed_like_axis(sample_rate_hz);
  z.torque_constant_Nm_per_A = 1.5;
  z.inertia_kgm2 = 0.0051;
  z.friction.coulomb_Nm = 0.9;
  z.friction.static_Nm = 1.1;
  p.axes["Z"] = z;
  return p;
}

PlantRecord simulate_axis(const profile::AxisProfile& axis, double sample_rate_hz,
                          std::size_t samples, const PlantInputs& in) {
  const double T = 1.0 / sample_rate_hz;
  const DiscreteSystem g = disturbance_model(axis, T);
  const physics::DirectionalLuGreParameters friction = axis.directional_friction();
  const double force_per_torque =
      physics::force_from_torque_N(1.0, axis.screw_lead_mm, axis.efficiency);
  std::mt19937_64 rng(in.seed);
  std::normal_distribution<double> noise(0.0, 1.0);

  PlantRecord r;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(g.A.rows());
  const double v0 = in.velocity_rad_per_s(0.0);
  double z = physics::lugre_steady_state_z(friction.at(v0), v0);
  // Start the structure in the steady state of the first load (no start-up transient).
  const double load0 = in.load_torque_Nm(0.0);
  x = (Eigen::MatrixXd::Identity(x.size(), x.size()) - g.A).partialPivLu().solve(g.B.col(0)) *
      load0;
  const double h = T / in.friction_substeps;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * T;
    if (k > 0) {  // LuGre from t − T to t on the fine grid (velocity at each substep's middle)
      for (int j = 0; j < in.friction_substeps; ++j) {
        const double v = in.velocity_rad_per_s(t - T + (j + 0.5) * h);
        z = physics::lugre_step(friction.at(v), z, v, h).z_next;
      }
    }
    const double v = in.velocity_rad_per_s(t);
    const physics::LuGreParameters& p = friction.at(v);
    const double tf = physics::lugre_friction(p, z, physics::lugre_z_dot(p, z, v), v);
    const double tc = in.load_torque_Nm(t);
    const double u = g.C.row(0).dot(x) + g.D(0, 0) * tc;  // (G_d T_c)[k]
    x = g.A * x + g.B.col(0) * tc;
    const double a = in.acceleration_rad_per_s2(t);
    const double tm = u + axis.inertia_kgm2 * a + tf;
    r.t_s.push_back(t);
    r.current_A.push_back(tm / axis.torque_constant_Nm_per_A + in.current_noise_std_A * noise(rng));
    r.velocity_rad_per_s.push_back(v);
    r.acceleration_rad_per_s2.push_back(a);
    r.load_torque_Nm.push_back(tc);
    r.load_force_N.push_back(tc * force_per_torque);
    r.friction_Nm.push_back(tf);
  }
  return r;
}

SineFit fit_sine(const std::vector<double>& x, double sample_rate_hz, double frequency_hz,
                 std::size_t begin, std::size_t end) {
  const Eigen::Index n = static_cast<Eigen::Index>(end - begin);
  Eigen::MatrixXd M(n, 3);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(begin + static_cast<std::size_t>(i)) / sample_rate_hz;
    M(i, 0) = std::cos(kTwoPi * frequency_hz * t);
    M(i, 1) = std::sin(kTwoPi * frequency_hz * t);
    M(i, 2) = 1.0;
    y(i) = x[begin + static_cast<std::size_t>(i)];
  }
  const Eigen::Vector3d c = M.colPivHouseholderQr().solve(y);
  // x ≈ a cos + b sin = A cos(ωt + φ) with A = |a − jb|, φ = arg(a + jb).
  SineFit f;
  f.amplitude = std::hypot(c(0), c(1));
  f.phase_rad = std::atan2(-c(1), c(0));
  f.offset = c(2);
  return f;
}

}  // namespace drivecal::estimation::testing
