# drivecal refit on a three-axis virtual-tnc-like capture (issue 3 §6): per axis a sweep at 1 kHz
# (lib/acquire's sweep program on sim::Machine) and a 10-hit impulse record at 10 kHz with the
# axis traversing; target ≤ 10 s wall on a 2-core machine. The capture is made once, untimed.
add_executable(bench_refit
  bench_refit.cpp
  ${PROJECT_SOURCE_DIR}/tests/identify/sim_sweep_capture.cpp)
target_include_directories(bench_refit PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_refit PRIVATE drivecal::refit drivecal::sim drivecal::acquire
                      benchmark::benchmark drivecal_warnings)
