# The runtime's per-sample force estimation (docs/estimation.md; seed paper eqs. 1, 2, 5). Part of
# the compact runtime: depends on profile, physics, core and Eigen only, never on Ceres, NLopt or
# OpenCV (issue 5; tests/estimation checks the linked libraries).
drivecal_module(estimation
  SOURCES src/acceleration_differentiator.cpp src/axis_force_estimator.cpp
          src/compensator_filter.cpp src/force_estimator.cpp src/kinematics.cpp
          src/spindle_torque_estimator.cpp src/validation.cpp
  PUBLIC_DEPS drivecal::profile drivecal::physics drivecal::core Eigen3::Eigen)
