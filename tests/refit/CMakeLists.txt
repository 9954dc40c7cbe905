# The refit pipeline on an independent plant: the sweep of tests/identify's synthetic drive and
# the impulse record of tests/frf's modal system (neither shares code with lib/sim).
drivecal_test(refit_test
  SOURCES
    refit_independent_test.cpp
    independent_capture.cpp
    drive_plant.cpp
    refit_fixture.cpp
    ${PROJECT_SOURCE_DIR}/tests/identify/synthetic_plant.cpp
    ${PROJECT_SOURCE_DIR}/tests/frf/synthetic.cpp
  DEPS drivecal::refit drivecal::provenance)
target_include_directories(refit_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
