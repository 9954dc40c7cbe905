# The virtual machining model (lib/machining, docs/virtual-machining.md): the shipped part
# programs, closed-form and hand-built checks of the simulated states, the process file, the
# errors, and `drivecal virtual` end to end (when the drivecal executable is built).
drivecal_test(machining_test
  SOURCES
    machining_fixture.cpp
    part_programs_test.cpp
    virtual_machining_test.cpp
    virtual_errors_test.cpp
    virtual_command_test.cpp
  DEPS drivecal::machining drivecal::process drivecal::cutting drivecal::workpiece drivecal::nc)
if(TARGET drivecal)
  add_dependencies(machining_test drivecal)
  target_compile_definitions(machining_test PRIVATE
    DRIVECAL_EXECUTABLE="$<TARGET_FILE:drivecal>")
endif()
