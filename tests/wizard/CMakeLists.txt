# drivecal wizard (docs/wizard.md): unit tests of the step machine, the terminals, the answers file
# and the quality gates; the scenarios drive the executable (non-interactive, resumed, and the
# interactive wizard in a real terminal through tmux) against a local virtual-tnc.
if(TARGET drivecal::wizard)
  drivecal_test(wizard_test
    SOURCES answers_test.cpp terminal_test.cpp wizard_state_test.cpp quality_gates_test.cpp
    DEPS drivecal::wizard drivecal::capture HDF5::HDF5)
  if(TARGET drivecal AND TARGET virtual-tnc)
    find_program(DRIVECAL_TMUX tmux)
    add_executable(wizard_scenario_test wizard_scenario_test.cpp
                   ${PROJECT_SOURCE_DIR}/tests/scenarios/process.cpp)
    target_include_directories(wizard_scenario_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/scenarios)
    target_link_libraries(wizard_scenario_test PRIVATE drivecal::wizard drivecal::capture
      drivecal::profile nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
      drivecal_warnings)
    target_compile_definitions(wizard_scenario_test PRIVATE
      DRIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRIVECAL_BINARY_DIR="${PROJECT_BINARY_DIR}"
      DRIVECAL_EXECUTABLE="$<TARGET_FILE:drivecal>"
      VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>"
      TMUX_EXECUTABLE="${DRIVECAL_TMUX}")
    add_dependencies(wizard_scenario_test drivecal virtual-tnc)
    gtest_discover_tests(wizard_scenario_test DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS scenario TIMEOUT 900)
  endif()
endif()
