# Tests of the Kalman compensator (docs/compensator.md). The DARE test runs /usr/bin/python3 with
# scipy (Debian python3-scipy) as an independent oracle; drivecal::sim is linked here only, for the
# simulated machine's analytic disturbance FRF.
if(TARGET drivecal_compensator)
  drivecal_test(compensator_test
    SOURCES
      state_space_test.cpp
      balanced_reduction_test.cpp
      dare_test.cpp
      kalman_design_test.cpp
      bandwidth_test.cpp
      output_filter_test.cpp
      measured_validation_test.cpp
      compensator_design_test.cpp
      simulated_machine_test.cpp
    DEPS drivecal::compensator drivecal::sim drivecal::modal drivecal::frf)
endif()
