#pragma once
// ceres::Covariance for a list of scalar parameter blocks (private).

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace drivecal::identify::detail {

// The covariance matrix of the given parameter blocks (each of size 1) at the solution, from the
// Jacobian of the problem's residuals as they are scaled (sparse QR; nullopt if the Jacobian is
// rank deficient).
std::optional<Eigen::MatrixXd> covariance(ceres::Problem& problem,
                                          const std::vector<double*>& blocks);

}  // namespace drivecal::identify::detail

namespace drivecal::identify::detail {

// Cluster-robust ("sandwich") covariance of least squares whose residuals are independent between
// clusters but arbitrarily correlated within one (Liang & Zeger 1986):
//
//   C = G/(G − 1) · H⁻¹ (Σ_c g_c g_cᵀ) H⁻¹,   H = JᵀJ,   g_c = J_cᵀ r_c
//
// with J the Jacobian of all residuals w.r.t. `blocks` (every free parameter, each of size 1) at
// the solution, J_c, r_c the rows of cluster c, G the number of clusters. Returns the leading
// `keep` × `keep` block; nullopt if H is singular or G < 2. Unlike the covariance scaled by a
// residual variance, it needs no model of the residuals' correlation.
std::optional<Eigen::MatrixXd> cluster_robust_covariance(
    ceres::Problem& problem, const std::vector<double*>& blocks,
    const std::vector<std::vector<ceres::ResidualBlockId>>& clusters, int keep);

}  // namespace drivecal::identify::detail
