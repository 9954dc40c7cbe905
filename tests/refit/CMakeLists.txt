# The refit pipeline on an independent plant: the sweep of tests/identify's synthetic drive and
# the impulse record of tests/frf's modal system (neither shares code with lib/sim); and the
# compensator's bandwidth on the true FRF of that plant and of virtual-tnc's simulated machine
# (lib/sim, linked for its impulse records and analytic FRF only).
drivecal_test(refit_test
  SOURCES
    refit_independent_test.cpp
    refit_bandwidth_test.cpp
    independent_capture.cpp
    drive_plant.cpp
    refit_fixture.cpp
    virtual_tnc_impulse.cpp
    ${PROJECT_SOURCE_DIR}/tests/identify/synthetic_plant.cpp
    ${PROJECT_SOURCE_DIR}/tests/frf/synthetic.cpp
  DEPS drivecal::refit drivecal::provenance drivecal::sim)
target_include_directories(refit_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
