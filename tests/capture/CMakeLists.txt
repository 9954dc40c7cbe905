# Tests of the capture module. HDF5 is linked directly to craft malformed files; /usr/bin/python3
# with h5py serves as an independent oracle (check_capture.py).
drivecal_test(capture_test
  SOURCES
    capture_writer_test.cpp
    capture_reader_test.cpp
    crash_safety_test.cpp
    h5py_oracle_test.cpp
    run_copy_test.cpp
    test_support.cpp
  DEPS drivecal::capture HDF5::HDF5 nlohmann_json::nlohmann_json)
