# Tests of the process module (docs/process-format.md). HDF5 is linked directly to craft
# malformed files; /usr/bin/python3 with h5py serves as an independent oracle (check_process.py).
drivecal_test(process_test
  SOURCES
    h5py_oracle_test.cpp
    process_locator_test.cpp
    process_reader_test.cpp
    process_writer_test.cpp
    test_support.cpp
  DEPS drivecal::process HDF5::HDF5 nlohmann_json::nlohmann_json)
