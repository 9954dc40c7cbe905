#pragma once
// The runtime's force estimation for the whole machine: one AxisForceEstimator per feed axis,
// the spindle torque, and the kinematic mapping to the tool tip (docs/estimation.md). One step()
// per scope sample; noexcept, no allocation (tests/estimation checks it with a malloc guard).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/estimation/axis_force_estimator.hpp"
#include "drivecal/estimation/kinematics.hpp"
#include "drivecal/estimation/spindle_torque_estimator.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::estimation {

struct ForceEstimatorOptions {
  // The profile's axes in the order of the scope samples and of the kinematics (at most kMaxAxes).
  std::vector<std::string> axis_names = {"X", "Y", "Z"};
  // The scope stream's sample rate; must be the profile's sample_rate_hz (within 10⁻⁶).
  double sample_rate_hz = 10000.0;
  AxisEstimatorOptions axis;
  // The spindle (the profile has no spindle section); absent: no spindle estimate.
  std::optional<SpindleParameters> spindle;
  SpindleEstimatorOptions spindle_options;

  void validate(const std::string& where = "options") const;
};

struct ScopeSample {
  std::array<AxisSample, kMaxAxes> axes{};  // in ForceEstimatorOptions::axis_names order
  std::array<double, kMaxAxes> position{};  // axis positions for pose-dependent kinematics
  SpindleSample spindle;
};

struct ForceEstimate {
  int axis_count = 0;
  std::array<AxisEstimate, kMaxAxes> axes{};
  Eigen::Vector3d tool_tip_force_N = Eigen::Vector3d::Zero();  // compensated, on the workpiece
  Eigen::Vector3d tool_tip_uncompensated_force_N = Eigen::Vector3d::Zero();
  bool has_spindle = false;
  SpindleEstimate spindle;
};

class ForceEstimator {
 public:
  // InputError when the stream's rate differs from the profile's (where "<source>: field
  // 'sample_rate_hz'"), an axis is missing from the profile ("axes.<name>"), an axis's own checks
  // fail (AxisForceEstimator), or the kinematics expects another number of axes. `kinematics`
  // null: CartesianKinematics with signs +1 (requires three axes).
  ForceEstimator(const profile::Profile& profile, const ForceEstimatorOptions& options,
                 std::unique_ptr<const Kinematics> kinematics = nullptr,
                 const std::string& source = "profile");

  // Processes one scope sample; the reference stays valid until the next step().
  const ForceEstimate& step(const ScopeSample& sample) noexcept;
  void reset() noexcept;

  int axis_count() const noexcept { return static_cast<int>(axes_.size()); }
  const AxisForceEstimator& axis(int k) const { return axes_.at(static_cast<std::size_t>(k)); }
  const Kinematics& kinematics() const noexcept { return *kinematics_; }
  const std::vector<std::string>& axis_names() const noexcept { return names_; }

 private:
  std::vector<std::string> names_;
  std::vector<AxisForceEstimator> axes_;
  std::optional<SpindleTorqueEstimator> spindle_;
  std::unique_ptr<const Kinematics> kinematics_;
  ForceEstimate result_;
  AxisForces forces_, uncompensated_;
};

}  // namespace drivecal::estimation
