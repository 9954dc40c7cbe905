# drivecal-monitor: the compact runtime (docs/monitor.md). Links no Ceres, NLopt or OpenCV
# (tests/monitor/link_test.cpp checks the executable with ldd).
drivecal_app(drivecal-monitor SOURCES main.cpp DEPS drivecal::monitor CLI11::CLI11)
