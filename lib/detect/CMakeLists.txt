# Tool breakage, tip loss and wear detection from the estimated spindle torque and tool-tip force
# against the virtual process model (docs/detection.md; issue 5 §4). Part of the compact runtime:
# core and Eigen only (no process, no cutting: the monitor fills plain numbers).
drivecal_module(detect
  SOURCES src/baseline_detector.cpp src/breakage_detector.cpp src/detection_event.cpp
          src/idle_torque_learner.cpp src/options_check.cpp src/tooth_period_accumulator.cpp
          src/wear_tracker.cpp
  PUBLIC_DEPS drivecal::core Eigen3::Eigen)
