# drivecal::detect (docs/detection.md): breakage and tip loss against the virtual model, the
# baseline detector without it, and the wear tracker, on synthetic cuts made from known per-tooth
# loads (synthetic_cut.hpp) with the estimate's lag, bandwidth and noise.
drivecal_test(detect_test
  SOURCES synthetic_cut.cpp tooth_period_accumulator_test.cpp breakage_detector_test.cpp
          baseline_detector_test.cpp wear_tracker_test.cpp allocation_test.cpp
  DEPS drivecal::detect drivecal_allocation_counter)
target_include_directories(detect_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
