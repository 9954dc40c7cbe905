# End-to-end scenarios: the executables as processes (README.md here).
if(TARGET drivecal AND TARGET virtual-tnc)
  drivecal_test(scenario_test SOURCES capture_scenario_test.cpp process.cpp
                DEPS drivecal::capture drivecal::acquire LABELS scenario)
  target_compile_definitions(scenario_test PRIVATE
    DRIVECAL_EXECUTABLE="$<TARGET_FILE:drivecal>"
    VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>"
    CHECK_CAPTURE_PY="${PROJECT_SOURCE_DIR}/tests/capture/check_capture.py")
  add_dependencies(scenario_test drivecal virtual-tnc)
  if(TARGET drivecal::refit)
    # Commissioning X end to end: captures, refit, the profile against the machine's truth.
    drivecal_test(refit_scenario_test
      SOURCES refit_scenario_test.cpp process.cpp
              ${PROJECT_SOURCE_DIR}/tests/identify/sim_sweep_capture.cpp
      DEPS drivecal::profile drivecal::compensator drivecal::sim drivecal::acquire
      LABELS scenario)
    target_include_directories(refit_scenario_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(refit_scenario_test PRIVATE
      DRIVECAL_EXECUTABLE="$<TARGET_FILE:drivecal>"
      VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>")
    add_dependencies(refit_scenario_test drivecal virtual-tnc)
  endif()
endif()
