# Unit tests of drivecal::tncserver (with a fake machine where the simulation does not matter)
# and integration tests against the virtual-tnc executable (raw LSV-2 over asio).
drivecal_test(tncserver_test
  SOURCES
    file_system_test.cpp
    plc_test.cpp
    scope_test.cpp
    session_test.cpp
    simulation_runner_test.cpp
    operator_console_test.cpp
    tables_test.cpp
    cutting_test.cpp
    spindle_angle_test.cpp
  DEPS drivecal::tncserver)
target_include_directories(tncserver_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET drivecal_test_support)
  drivecal_test(tncserver_integration_test
    SOURCES integration_test.cpp
    DEPS drivecal::lsv2 drivecal::asio drivecal_test_support
    LABELS integration)
  target_include_directories(tncserver_integration_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(tncserver_integration_test virtual-tnc)
  # virtual-tnc --job: a slot cut end to end, the dynamometer read over LSV-2.
  drivecal_test(tncserver_cutting_integration_test
    SOURCES cutting_integration_test.cpp
    DEPS drivecal::lsv2 drivecal::asio drivecal_test_support nlohmann_json::nlohmann_json
    LABELS integration)
  target_include_directories(tncserver_cutting_integration_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(tncserver_cutting_integration_test virtual-tnc)
endif()
