# drivecal-monitor: the compact runtime (docs/monitor.md). Links no Ceres, NLopt or OpenCV
# (tests/monitor/link_test.cpp checks the executable with ldd).
# Installed as component monitor, the Debian package drivecal-monitor (cmake/Packaging.cmake).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME monitor)
drivecal_app(drivecal-monitor SOURCES main.cpp DEPS drivecal::monitor CLI11::CLI11)
