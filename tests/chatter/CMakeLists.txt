# drivecal::chatter (docs/chatter.md). chatter_test: synthetic signals and the allocation check
# (its binary replaces the global operator new and the C allocator to count heap allocations,
# FFTW's included). chatter_sim_test: which of virtual-tnc's drive signals carry its scripted
# chatter, and detection on them (lib/sim in-process; a test dependency only, the module itself
# depends on core and FFTW).
drivecal_test(chatter_test
  SOURCES chatter_options_test.cpp chatter_detector_test.cpp allocation_test.cpp
  DEPS drivecal::chatter drivecal_allocation_counter)

drivecal_test(chatter_sim_test
  SOURCES chatter_sim_test.cpp
  DEPS drivecal::chatter drivecal::sim)
target_include_directories(chatter_sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
