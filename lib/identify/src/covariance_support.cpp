#include "covariance_support.hpp"

#include <Eigen/LU>
#include <cmath>
#include <utility>

namespace drivecal::identify::detail {

std::optional<Eigen::MatrixXd> covariance(ceres::Problem& problem,
                                          const std::vector<double*>& blocks) {
  ceres::Covariance::Options options;
  // Sparse QR scales to the pre-sliding fit's thousands of residuals and per-stroke nuisance
  // parameters; a rank-deficient Jacobian makes Compute fail instead of being hidden.
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance cov(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (std::size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);
  }
  if (!cov.Compute(pairs, &problem)) return std::nullopt;
  const auto n = static_cast<Eigen::Index>(blocks.size());
  Eigen::MatrixXd c(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j) {
      double value = 0.0;
      cov.GetCovarianceBlock(blocks[static_cast<std::size_t>(i)],
                             blocks[static_cast<std::size_t>(j)], &value);
      c(i, j) = c(j, i) = value;
    }
  }
  if (!c.allFinite()) return std::nullopt;
  return c;
}

}  // namespace drivecal::identify::detail

namespace drivecal::identify::detail {

std::optional<Eigen::MatrixXd> cluster_robust_covariance(
    ceres::Problem& problem, const std::vector<double*>& blocks,
    const std::vector<std::vector<ceres::ResidualBlockId>>& clusters, int keep) {
  const auto n_clusters = static_cast<double>(clusters.size());
  if (clusters.size() < 2 || keep < 1 || static_cast<std::size_t>(keep) > blocks.size()) {
    return std::nullopt;
  }
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = blocks;
  std::vector<int> cluster_rows;  // residual rows per cluster
  for (const auto& c : clusters) {
    int rows = 0;
    for (ceres::ResidualBlockId id : c) {
      options.residual_blocks.push_back(id);
      rows += problem.GetCostFunctionForResidualBlock(id)->num_residuals();
    }
    cluster_rows.push_back(rows);
  }
  options.apply_loss_function = false;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  if (!problem.Evaluate(options, &cost, &residuals, nullptr, &jacobian)) return std::nullopt;
  const auto p = static_cast<Eigen::Index>(blocks.size());
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd score(p);
  int row = 0;
  for (int rows : cluster_rows) {
    score.setZero();
    for (int r = row; r < row + rows; ++r) {
      const int begin = jacobian.rows[static_cast<std::size_t>(r)];
      const int end = jacobian.rows[static_cast<std::size_t>(r) + 1];
      for (int a = begin; a < end; ++a) {
        const int ca = jacobian.cols[static_cast<std::size_t>(a)];
        const double ja = jacobian.values[static_cast<std::size_t>(a)];
        score(ca) += ja * residuals[static_cast<std::size_t>(r)];
        for (int b = begin; b < end; ++b) {
          hessian(ca, jacobian.cols[static_cast<std::size_t>(b)]) +=
              ja * jacobian.values[static_cast<std::size_t>(b)];
        }
      }
    }
    meat += score * score.transpose();
    row += rows;
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(hessian);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::MatrixXd inverse = lu.inverse();
  const Eigen::MatrixXd c = n_clusters / (n_clusters - 1.0) * inverse * meat * inverse.transpose();
  if (!c.allFinite()) return std::nullopt;
  return c.topLeftCorner(keep, keep);
}

}  // namespace drivecal::identify::detail
