#include "drivecal/estimation/compensator_filter.hpp"

#include <Eigen/LU>
#include <cstdio>

#include "validation.hpp"

namespace drivecal::estimation {
namespace {

std::string dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

}  // namespace

CompensatorFilter::CompensatorFilter(const profile::Compensator& compensator,
                                     const std::string& source, const std::string& field) {
  using detail::field_where;
  using detail::require;
  const Eigen::MatrixXd& A = compensator.A;
  const Eigen::Index n = A.rows();
  require(n >= 1 && A.cols() == n, field_where(source, field + ".A"),
          "state matrix A is " + dims(A) + ", expected square with at least one state");
  require(compensator.B.rows() == n && compensator.B.cols() == 1, field_where(source, field + ".B"),
          "input matrix B is " + dims(compensator.B) + ", expected " + std::to_string(n) +
              "x1 (one row per state of A)");
  require(compensator.C.rows() == 1 && compensator.C.cols() == n, field_where(source, field + ".C"),
          "output matrix C is " + dims(compensator.C) + ", expected 1x" + std::to_string(n) +
              " (one column per state of A)");
  require(compensator.D.rows() == 1 && compensator.D.cols() == 1, field_where(source, field + ".D"),
          "feed-through D is " + dims(compensator.D) + ", expected 1x1");
  const auto finite = [](const Eigen::MatrixXd& m) { return m.allFinite(); };
  require(finite(A), field_where(source, field + ".A"), "A has a value that is not finite");
  require(finite(compensator.B), field_where(source, field + ".B"),
          "B has a value that is not finite");
  require(finite(compensator.C), field_where(source, field + ".C"),
          "C has a value that is not finite");
  require(finite(compensator.D), field_where(source, field + ".D"),
          "D has a value that is not finite");

  A_ = A;
  B_ = compensator.B.col(0);
  C_ = compensator.C.row(0).transpose();
  D_ = compensator.D(0, 0);
  x_ = Eigen::VectorXd::Zero(n);
  next_ = Eigen::VectorXd::Zero(n);

  const Eigen::MatrixXd I_minus_A = Eigen::MatrixXd::Identity(n, n) - A_;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(I_minus_A);
  require(lu.isInvertible(), field_where(source, field + ".A"),
          "A has an eigenvalue at 1: the compensator has no steady state",
          "the compensator must be a strictly stable discrete system");
  steady_state_per_unit_ = lu.solve(B_);
  dc_gain_ = C_.dot(steady_state_per_unit_) + D_;
}

}  // namespace drivecal::estimation
