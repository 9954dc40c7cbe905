# Capture files (contract "Capture file (HDF5), format version 1"; docs/capture-format.md).
# HDF5 stays private: the public headers hold no HDF5 types.
drivecal_module(capture
  SOURCES
    src/capture_reader.cpp
    src/capture_writer.cpp
    src/format.cpp
    src/hdf5_support.cpp
    src/run_copy.cpp
    src/run_writer.cpp
    src/specs.cpp
    src/writer_lock.cpp
  PUBLIC_DEPS drivecal::core
  PRIVATE_DEPS drivecal::hdf5 HDF5::HDF5 Threads::Threads)
