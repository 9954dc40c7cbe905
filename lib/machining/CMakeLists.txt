# The virtual machining model (docs/virtual-machining.md): NC program → interpolated path at
# 100 % override → z-map sweep + engagement + mechanistic forces → process file; the
# `drivecal virtual` command and its report (PLplot through lib/report, the z-map image with
# OpenCV). Workbench only: the runtime links lib/process, not this module.
find_package(OpenCV REQUIRED core imgproc imgcodecs)
drivecal_module(machining
  SOURCES
    src/virtual_machining.cpp
    src/machining_report.cpp
    src/virtual_command.cpp
  PUBLIC_DEPS drivecal::core drivecal::nc drivecal::cutting drivecal::workpiece drivecal::process
  PRIVATE_DEPS drivecal::report drivecal::provenance ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
# Where the shipped data files (datasets/) are looked for in a build tree.
target_compile_definitions(drivecal_machining PRIVATE
  DRIVECAL_MACHINING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
