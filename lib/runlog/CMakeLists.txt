# The run log of drivecal-monitor (docs/run-log-format.md): an HDF5 writer fed from the real-time
# side through preallocated rings (push() is noexcept and allocation-free; a background thread
# writes and flushes), the validating reader, and the per-block summary (CSV like AFC's log).
# A runtime module: no Ceres, NLopt, OpenCV or PLplot.
find_package(Threads REQUIRED)
drivecal_module(runlog
  SOURCES
    src/block_summary.cpp
    src/run_header.cpp
    src/run_log_reader.cpp
    src/run_log_writer.cpp
    src/standard_tables.cpp
    src/table_spec.cpp
  PUBLIC_DEPS drivecal::core Threads::Threads
  PRIVATE_DEPS drivecal::hdf5)
