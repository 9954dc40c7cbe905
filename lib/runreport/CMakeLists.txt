# `drivecal report RUN.h5 -o DIR` (docs/run-report.md): PNG plots of a drivecal-monitor run log
# (measured vs virtual load along the path, spindle torque, override, events) and index.md.
# Workbench only: the runtime (drivecal-monitor) does not link it.
drivecal_module(runreport
  SOURCES src/run_report.cpp src/report_command.cpp src/run_series.cpp
  PUBLIC_DEPS drivecal::core drivecal::runlog
  PRIVATE_DEPS drivecal::report)
