# HDF5 support shared by the file modules (capture, process, the runtime's run log): RAII handles,
# error-stack silencing, typed attributes, and the guard against damaged global heap collections
# (docs/capture-format.md, "Fuzzing and libhdf5"). Links HDF5 publicly: only the modules' sources
# include it, never their public headers.
drivecal_module(hdf5
  SOURCES src/support.cpp src/global_heap_check.cpp
  PUBLIC_DEPS drivecal::core HDF5::HDF5)
