# sweep() + engagement() per 5 ms step of a pocket for a D20 end mill on the default 0.25 mm
# raster (issue 4 §4: the pocket program in ≤ 10 s, i.e. about ≤ 50 µs per step).
add_executable(bench_workpiece bench_workpiece.cpp)
target_link_libraries(bench_workpiece PRIVATE drivecal::workpiece benchmark::benchmark
                      drivecal_warnings)
