drivecal_module(acquire
  SOURCES
    src/sweep_program.cpp
    src/sweep_plan.cpp
    src/axis_limits.cpp
    src/impulse_program.cpp
    src/impulse_plan.cpp
    src/traverse_monitor.cpp
    src/scope_layout.cpp
    src/datasheet.cpp
    src/local_virtual_tnc.cpp
    src/operator_link.cpp
    src/progress.cpp
    src/capture_job.cpp
    src/capture_summary.cpp
    src/inspect.cpp
  PUBLIC_DEPS drivecal::nc drivecal::core drivecal::capture drivecal::lsv2client drivecal::frf
  PRIVATE_DEPS drivecal::asio)
