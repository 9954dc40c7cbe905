#pragma once
// From the feed axes' forces to the force at the tool tip (docs/estimation.md, "Kinematics").
//
// The interface takes every axis's force (eq. 2, the contract's sign: the external force on the
// axis's moving body, positive toward the axis's negative direction) and the axis positions, and
// returns the Cartesian force ON THE WORKPIECE in the machine frame (what a table dynamometer
// measures; −(force on the tool)), in N. A three-axis machine needs no positions; a five-axis
// machine's implementation uses the rotary axes' angles to rotate the linear axes' forces (and
// the rotary axes' torques, passed in force_N as N·m, if it uses them).
//
// tool_tip_force_N() is called once per sample: it must be noexcept and allocate nothing.

#include <Eigen/Core>
#include <array>
#include <string>

namespace drivecal::estimation {

// The most feed axes one estimator handles (fixed-size per-sample structs).
inline constexpr int kMaxAxes = 6;

struct AxisForces {
  int count = 0;                            // axes in use, in the estimator's axis order
  std::array<double, kMaxAxes> force_N{};   // F per axis (eq. 2), contract sign
  std::array<double, kMaxAxes> position{};  // axis positions (mm linear, rad rotary); may be unset
};

class Kinematics {
 public:
  virtual ~Kinematics() = default;
  // How many axes it expects (the estimator checks this at construction).
  virtual int axis_count() const noexcept = 0;
  // The force on the workpiece, machine frame, N.
  virtual Eigen::Vector3d tool_tip_force_N(const AxisForces& forces) const noexcept = 0;
  // One line for reports, e.g. "three-axis Cartesian (X, Y, Z; signs +1 +1 +1)".
  virtual std::string describe() const = 0;
};

// The three-axis Cartesian machine: axis k carries component k, F_wp,k = s_k·F_k. With machine-tool
// conventions (table axes X, Y moving the workpiece, head axis Z moving the tool) the contract's
// axis force is the force on the workpiece along the axis for every axis, s = (+1, +1, +1) (the
// sign virtual-tnc uses). A machine whose axis moves the other body than the convention assumes
// (e.g. a table Z) or whose drive counts the other way takes s_k = −1 for it.
class CartesianKinematics final : public Kinematics {
 public:
  // InputError (where "kinematics.signs[k]") unless every sign is +1 or −1.
  explicit CartesianKinematics(const std::array<double, 3>& signs = {1.0, 1.0, 1.0});

  int axis_count() const noexcept override { return 3; }
  Eigen::Vector3d tool_tip_force_N(const AxisForces& forces) const noexcept override {
    return {signs_[0] * forces.force_N[0], signs_[1] * forces.force_N[1],
            signs_[2] * forces.force_N[2]};
  }
  std::string describe() const override;
  const std::array<double, 3>& signs() const noexcept { return signs_; }

 private:
  std::array<double, 3> signs_;
};

}  // namespace drivecal::estimation
