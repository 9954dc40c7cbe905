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

# drivecal-monitor end to end (issue 5 §8): the fixture commissions virtual-tnc's three axes with
# drivecal (captures, refit) once; every monitor scenario uses that profile.
if(TARGET drivecal AND TARGET virtual-tnc AND TARGET drivecal-monitor)
  add_test(NAME MonitorScenarioProfile
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_monitor_profile.sh
                   $<TARGET_FILE:drivecal> $<TARGET_FILE:virtual-tnc>
                   ${PROJECT_BINARY_DIR}/scenarios/monitor-profile)
  set_tests_properties(MonitorScenarioProfile PROPERTIES
    FIXTURES_SETUP monitor_profile LABELS scenario TIMEOUT 600)
  add_executable(monitor_scenario_test monitor_scenario_test.cpp process.cpp tcp_proxy.cpp)
  target_link_libraries(monitor_scenario_test PRIVATE drivecal::acquire drivecal::lsv2client
    drivecal::process drivecal::runlog drivecal::asio nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main drivecal_warnings)
  target_compile_definitions(monitor_scenario_test PRIVATE
    DRIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRIVECAL_BINARY_DIR="${PROJECT_BINARY_DIR}"
    DRIVECAL_EXECUTABLE="$<TARGET_FILE:drivecal>"
    DRIVECAL_MONITOR_EXECUTABLE="$<TARGET_FILE:drivecal-monitor>"
    VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>")
  add_dependencies(monitor_scenario_test drivecal drivecal-monitor virtual-tnc)
  # One at a time: each runs a virtual-tnc at twice real time and the monitor's threads; beside
  # other scenarios on a 2-core machine a tooth breakage was once missed (the spindle torque
  # estimate's error 16 % instead of 3 %; not reproduced in 6 serial runs, cause not found).
  gtest_discover_tests(monitor_scenario_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS scenario FIXTURES_REQUIRED monitor_profile TIMEOUT 900 RUN_SERIAL TRUE)
endif()
