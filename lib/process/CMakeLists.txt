# The virtual process file (docs/process-format.md): header, blocks and states of a part program
# simulated by `drivecal virtual`; writer, validating reader and the runtime's locator. The
# runtime links this module: no OpenCV, Ceres, NLopt, nor lib/cutting (plain numbers).
drivecal_module(process
  SOURCES
    src/layout.cpp
    src/process_header.cpp
    src/process_locator.cpp
    src/process_reader.cpp
    src/process_state.cpp
    src/process_writer.cpp
    src/table_io.cpp
    src/validation.cpp
  PUBLIC_DEPS drivecal::core Eigen3::Eigen HDF5::HDF5
  PRIVATE_DEPS drivecal::hdf5)
