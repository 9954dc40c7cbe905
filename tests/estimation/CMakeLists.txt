# drivecal::estimation (docs/estimation.md). The fixture designs the profiles' compensators itself
# (docs/compensator.md §4–§6) so that nothing here links Ceres, NLopt or OpenCV: link_test checks
# that this binary and the probe executable load none of them.
add_executable(estimation_link_probe link_probe.cpp)
target_link_libraries(estimation_link_probe PRIVATE drivecal::estimation drivecal_warnings)

drivecal_test(estimation_test
  SOURCES estimation_fixture.cpp building_blocks_test.cpp axis_force_estimator_test.cpp
          force_estimator_test.cpp allocation_test.cpp link_test.cpp
  DEPS drivecal::estimation)
target_include_directories(estimation_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(estimation_test estimation_link_probe)
target_compile_definitions(estimation_test PRIVATE
  ESTIMATION_LINK_PROBE="$<TARGET_FILE:estimation_link_probe>")
# The malloc guard of allocation_test.cpp: calls to the C allocator from the code linked into
# this binary go through its __wrap_ functions.
target_link_options(estimation_test PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=posix_memalign
  -Wl,--wrap=aligned_alloc)
