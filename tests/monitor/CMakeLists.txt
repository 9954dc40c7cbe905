# drivecal::monitor (docs/monitor.md). Links no tncserver/sim (virtual-tnc's channel list is
# written out in monitor_fixture.cpp), so link_test can check this binary too.
drivecal_test(monitor_test
  SOURCES synthetic_process.cpp monitor_fixture.cpp process_tracker_test.cpp
          monitor_scope_test.cpp sample_processor_test.cpp monitor_session_test.cpp
          monitor_command_test.cpp link_test.cpp
  DEPS drivecal::monitor drivecal_allocation_counter)
target_include_directories(monitor_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET drivecal-monitor)
  add_dependencies(monitor_test drivecal-monitor)
  target_compile_definitions(monitor_test PRIVATE
    DRIVECAL_MONITOR_EXECUTABLE="$<TARGET_FILE:drivecal-monitor>")
else()
  target_compile_definitions(monitor_test PRIVATE DRIVECAL_MONITOR_EXECUTABLE="drivecal-monitor")
endif()
