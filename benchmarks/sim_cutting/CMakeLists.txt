# Machine::step with the cutting process active (docs/virtual-tnc.md, "Cutting process").
add_executable(bench_sim_cutting bench_sim_cutting.cpp)
target_link_libraries(bench_sim_cutting PRIVATE drivecal::sim benchmark::benchmark
                                                drivecal_warnings)
