#pragma once
// The profile's Kalman compensator run sample by sample (seed paper eq. 5; contract
// "compensator"; docs/compensator.md §6):
//
//   y[k]   = C x[k] + D u[k]                                                        (K5)
//   x[k+1] = A x[k] + B u[k]
//
// u the disturbance torque of eq. 1 in N·m, y the estimated load torque T_a in N·m. The matrices
// are copied at construction into storage sized once; step() is noexcept and allocates nothing
// (matrix–vector products into preallocated vectors).

#include <Eigen/Core>
#include <string>

#include "drivecal/profile/profile.hpp"

namespace drivecal::estimation {

class CompensatorFilter {
 public:
  // Checks the compensator on its own (it may come from a profile built in code): A square with
  // n ≥ 1 states, B n×1, C 1×n, D 1×1, every entry finite, and 1 not an eigenvalue of A (so the
  // steady state exists). InputError whose `where` is "<source>: field '<field>.A'" etc.
  CompensatorFilter(const profile::Compensator& compensator, const std::string& source,
                    const std::string& field);

  // y[k] from u[k], then the state update (K5).
  double step(double u) noexcept {
    const double y = C_.dot(x_) + D_ * u;
    next_.noalias() = A_ * x_;
    next_ += B_ * u;
    x_.swap(next_);
    return y;
  }

  // x = 0.
  void reset() noexcept { x_.setZero(); }
  // x = x_ss(u) = (I − A)⁻¹ B u, the state of a constant input u held for ever: the next output
  // is dc_gain()·u (a bumpless start on a load that is already there).
  void set_steady_state(double u) noexcept { x_ = steady_state_per_unit_ * u; }

  int state_count() const noexcept { return static_cast<int>(x_.size()); }
  // C (I − A)⁻¹ B + D: the gain at 0 Hz (C(1)·G(0) = 1 for a compensator designed on G).
  double dc_gain() const noexcept { return dc_gain_; }
  const Eigen::VectorXd& state() const noexcept { return x_; }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd B_;
  Eigen::VectorXd C_;  // C as a column (the output is C·x)
  double D_ = 0.0;
  Eigen::VectorXd x_, next_, steady_state_per_unit_;
  double dc_gain_ = 0.0;
};

}  // namespace drivecal::estimation
