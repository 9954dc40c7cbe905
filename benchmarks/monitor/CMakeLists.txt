# Per-sample cost of the monitor's processing stage and the latency from a scope block's arrival
# to the override decision (issue 5 §8): three feed axes with 11-state compensators and the
# spindle at 10 kHz; target ≤ 1 µs per sample.
if(TARGET drivecal::monitor)
  add_executable(bench_monitor
    bench_monitor.cpp
    ${PROJECT_SOURCE_DIR}/tests/estimation/estimation_fixture.cpp
    ${PROJECT_SOURCE_DIR}/tests/monitor/monitor_fixture.cpp
    ${PROJECT_SOURCE_DIR}/tests/monitor/synthetic_process.cpp)
  target_include_directories(bench_monitor PRIVATE ${PROJECT_SOURCE_DIR}/tests
                             ${PROJECT_SOURCE_DIR}/tests/monitor)
  target_compile_definitions(bench_monitor PRIVATE DRIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_monitor PRIVATE drivecal::monitor benchmark::benchmark
                        drivecal_warnings)
endif()
