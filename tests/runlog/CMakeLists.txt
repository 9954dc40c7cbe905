# Tests of the run log (docs/run-log-format.md): round trip, real-time push without allocation
# (tests/support allocation counter), a killed writer (fork + SIGKILL), malformed files, the
# block summary, and h5py (/usr/bin/python3) as an independent oracle (check_run_log.py).
drivecal_test(runlog_test
  SOURCES
    allocation_test.cpp
    block_summary_test.cpp
    h5py_oracle_test.cpp
    kill_safety_test.cpp
    reader_validation_test.cpp
    run_log_writer_test.cpp
    test_support.cpp
    $<TARGET_OBJECTS:drivecal_allocation_counter>
  DEPS drivecal::runlog HDF5::HDF5 Threads::Threads)
target_include_directories(runlog_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
