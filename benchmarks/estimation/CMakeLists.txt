# Per-sample cost of the runtime's force estimation (issue 5 §8): three feed axes with 11-state
# compensators and the spindle at 10 kHz; target ≤ 1 µs per sample.
add_executable(bench_estimation
  bench_estimation.cpp
  ${PROJECT_SOURCE_DIR}/tests/estimation/estimation_fixture.cpp)
target_include_directories(bench_estimation PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_estimation PRIVATE drivecal::estimation benchmark::benchmark
                      drivecal_warnings)
