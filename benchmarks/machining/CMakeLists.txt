# drivecal virtual on the shipped pocket (datasets/parts/pocket.nc, 6.6 minutes of
# machining) at the default raster (issue 4 §4): target ≤ 10 s wall on a 2-core machine; the
# time per state reported. Also the Fig. 3 slot for the cost of a D20 full slot.
add_executable(bench_machining bench_machining.cpp)
target_link_libraries(bench_machining PRIVATE drivecal::machining drivecal::process
                      benchmark::benchmark drivecal_warnings)
target_compile_definitions(bench_machining PRIVATE DRIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
