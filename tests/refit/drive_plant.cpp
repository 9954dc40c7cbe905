#include "drive_plant.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

namespace drivecal::refit::testing {

namespace {
// State order.
enum : int { kThetaM, kOmegaM, kThetaS, kOmegaS, kX2, kV2, kX3, kV3, kI, kZ, kStates };
}  // namespace

void ClosedLoopDrive::state_space(Eigen::MatrixXd& A, Eigen::VectorXd& B,
                                  Eigen::RowVectorXd& C) const {
  const double p = lead_mm / 1000.0 / (2.0 * std::numbers::pi);
  const double eta = efficiency;
  const double J_e = motor_inertia_kgm2 + screw_inertia_kgm2 + table_mass_kg * p * p / eta;
  const double K_pv = 2.0 * std::numbers::pi * velocity_loop_hz * J_e / torque_constant_Nm_per_A;
  const double K_iv = K_pv * 2.0 * std::numbers::pi * velocity_integral_hz;
  const double w_c = 2.0 * std::numbers::pi * current_loop_hz;
  A = Eigen::MatrixXd::Zero(kStates, kStates);
  B = Eigen::VectorXd::Zero(kStates);
  C = Eigen::RowVectorXd::Zero(kStates);
  Eigen::RowVectorXd T_k = Eigen::RowVectorXd::Zero(kStates);  // coupling torque
  T_k(kThetaM) = coupling_stiffness_Nm_per_rad;
  T_k(kThetaS) = -coupling_stiffness_Nm_per_rad;
  T_k(kOmegaM) = coupling_damping_Nms_per_rad;
  T_k(kOmegaS) = -coupling_damping_Nms_per_rad;
  Eigen::RowVectorXd F = Eigen::RowVectorXd::Zero(kStates);  // nut force
  F(kThetaS) = nut_stiffness_N_per_m * p;
  F(kX2) = -nut_stiffness_N_per_m;
  F(kX3) = nut_stiffness_N_per_m;
  F(kOmegaS) = nut_damping_Ns_per_m * p;
  F(kV2) = -nut_damping_Ns_per_m;
  F(kV3) = nut_damping_Ns_per_m;
  Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(kStates);  // velocity error
  e(kThetaM) = -position_gain_per_s;
  e(kOmegaM) = -1.0;

  A(kThetaM, kOmegaM) = 1.0;
  A(kThetaS, kOmegaS) = 1.0;
  A(kX2, kV2) = 1.0;
  A(kX3, kV3) = 1.0;
  A.row(kOmegaM) = -T_k / motor_inertia_kgm2;
  A(kOmegaM, kI) += torque_constant_Nm_per_A / motor_inertia_kgm2;
  A(kOmegaM, kOmegaM) -= motor_damping_Nms_per_rad / motor_inertia_kgm2;
  A.row(kOmegaS) = (T_k - (p / eta) * F) / screw_inertia_kgm2;
  A.row(kV2) = F / table_mass_kg;
  A(kV2, kV2) -= guide_damping_Ns_per_m / table_mass_kg;
  B(kV2) = -1.0 / table_mass_kg;
  A.row(kV3) = -F / frame_mass_kg;
  A(kV3, kX3) -= frame_stiffness_N_per_m / frame_mass_kg;
  A(kV3, kV3) -= frame_damping_Ns_per_m / frame_mass_kg;
  A.row(kI) = w_c * K_pv * e;
  A(kI, kZ) += w_c * K_iv;
  A(kI, kI) -= w_c;
  A.row(kZ) = e;
  C(kI) = torque_constant_Nm_per_A;
}

std::complex<double> ClosedLoopDrive::disturbance_frf(double frequency_hz) const {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  state_space(A, B, C);
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * frequency_hz);
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(kStates, kStates) - A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(B.cast<std::complex<double>>());
  const double p = lead_mm / 1000.0 / (2.0 * std::numbers::pi);
  return (C.cast<std::complex<double>>() * x)(0) / (p / efficiency);
}

std::vector<std::pair<double, double>> ClosedLoopDrive::modes(double max_damping_ratio) const {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  state_space(A, B, C);
  const Eigen::VectorXcd poles = A.eigenvalues();
  std::vector<std::pair<double, double>> out;
  for (const auto& lambda : poles) {
    if (lambda.imag() <= 0.0) continue;
    const double omega = std::abs(lambda);
    const double zeta = -lambda.real() / omega;
    if (zeta < max_damping_ratio) out.emplace_back(omega / (2.0 * std::numbers::pi), zeta);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<double> ClosedLoopDrive::simulate_torque_Nm(const std::vector<double>& force_N,
                                                        double sample_rate_hz) const {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  state_space(A, B, C);
  // ZOH: exp([[A, B], [0, 0]]·T) = [[Φ, Γ], [0, 1]].
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(kStates + 1, kStates + 1);
  M.topLeftCorner(kStates, kStates) = A / sample_rate_hz;
  M.topRightCorner(kStates, 1) = B / sample_rate_hz;
  const Eigen::MatrixXd E = M.exp();
  const Eigen::MatrixXd Phi = E.topLeftCorner(kStates, kStates);
  const Eigen::VectorXd Gamma = E.topRightCorner(kStates, 1);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kStates);
  std::vector<double> y(force_N.size());
  for (std::size_t k = 0; k < force_N.size(); ++k) {
    y[k] = C * x;
    x = Phi * x + Gamma * force_N[k];
  }
  return y;
}

}  // namespace drivecal::refit::testing
