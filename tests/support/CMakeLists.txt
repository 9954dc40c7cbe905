# Test support shared by the client's and the server's tests and benchmarks: runs virtual-tnc as
# a child process and talks to its operator port (tests/support/virtual_tnc_process.hpp).
add_library(drivecal_test_support STATIC virtual_tnc_process.cpp)
target_include_directories(drivecal_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drivecal_test_support PUBLIC drivecal::core PRIVATE drivecal_warnings
                                                   Threads::Threads)
target_compile_features(drivecal_test_support PUBLIC cxx_std_20)
# virtual-tnc is an app target (apps/ is added before tests/); without it built_virtual_tnc()
# returns nullopt and the integration tests skip themselves.
if(TARGET virtual-tnc)
  target_compile_definitions(drivecal_test_support
                             PRIVATE DRIVECAL_VIRTUAL_TNC_EXECUTABLE="$<TARGET_FILE:virtual-tnc>")
  add_dependencies(drivecal_test_support virtual-tnc)
endif()

# The replaced global operator new that counts heap allocations (allocation_counter.hpp), for
# tests of real-time paths. An object library, so that the replacement is linked into the test
# binary itself.
add_library(drivecal_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(drivecal_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drivecal_allocation_counter PRIVATE drivecal_warnings)
target_compile_features(drivecal_allocation_counter PUBLIC cxx_std_20)
