drivecal_test(acquire_test
  SOURCES sweep_program_test.cpp impulse_program_test.cpp traverse_monitor_test.cpp
  DEPS drivecal::acquire)

# End to end against a local virtual-tnc that the capture job starts itself (about 20 s).
if(TARGET virtual-tnc)
  drivecal_test(acquire_capture_test
    SOURCES impulse_capture_test.cpp
    DEPS drivecal::acquire drivecal::frf drivecal::sim drivecal_test_support
    LABELS integration)
  target_compile_definitions(acquire_capture_test PRIVATE
    VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>")
  add_dependencies(acquire_capture_test virtual-tnc)
endif()
