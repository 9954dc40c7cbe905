# The runtime monitor (docs/monitor.md; issue 5): tracking on the virtual process, the scope set-up,
# the per-sample pipeline, the 10 Hz control stage and the session that runs them against a
# control. Part of the compact runtime: never Ceres, NLopt, OpenCV, lib/sim, lib/workpiece or
# lib/machining (tests/monitor/link_test.cpp checks the linked libraries).
drivecal_module(monitor
  SOURCES src/process_tracker.cpp src/monitor_scope.cpp src/monitor_event.cpp
          src/sample_processor.cpp src/control_links.cpp src/monitor_session.cpp
          src/monitor_command.cpp
  PUBLIC_DEPS drivecal::estimation drivecal::profile drivecal::process drivecal::detect
              drivecal::chatter drivecal::afc drivecal::runlog drivecal::acquire
              drivecal::lsv2client drivecal::core Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS drivecal::provenance)
