# The refit pipeline (docs/refit.md): a capture file → per axis sweep identification, disturbance
# FRF, modal fit and Kalman compensator → the machine profile with provenance.
find_package(glog REQUIRED)
drivecal_module(refit
  SOURCES
    src/refit.cpp
    src/refit_table.cpp
    src/refit_command.cpp
  PUBLIC_DEPS drivecal::core drivecal::capture drivecal::identify drivecal::frf drivecal::modal
              drivecal::compensator drivecal::profile
  PRIVATE_DEPS drivecal::report drivecal::provenance glog::glog)
