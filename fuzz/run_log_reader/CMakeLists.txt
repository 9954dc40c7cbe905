# libFuzzer target for the run log reader (docs/run-log-format.md, "Fuzzing"); seeded from
# fuzz/run_log_reader/corpus/. Built only in a clang build with -DDRIVECAL_BUILD_FUZZERS=ON, e.g.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build/fuzz -G Ninja -DDRIVECAL_BUILD_FUZZERS=ON \
#     -DDRIVECAL_BUILD_TESTS=OFF -DDRIVECAL_BUILD_BENCHMARKS=OFF
#   cmake --build build/fuzz --target fuzz_run_log_reader
#   build/fuzz/fuzz/run_log_reader/fuzz_run_log_reader -max_total_time=20 fuzz/run_log_reader/corpus
# libhdf5 is Debian's uninstrumented build: coverage guidance reaches drivecal's validation only.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang AND TARGET drivecal_runlog)
  # The module's sources are compiled again with coverage instrumentation, with the shared HDF5
  # support they are built on (lib/hdf5).
  get_target_property(runlog_sources drivecal_runlog SOURCES)
  get_target_property(runlog_dir drivecal_runlog SOURCE_DIR)
  list(TRANSFORM runlog_sources PREPEND ${runlog_dir}/)
  get_target_property(hdf5_support_sources drivecal_hdf5 SOURCES)
  get_target_property(hdf5_support_dir drivecal_hdf5 SOURCE_DIR)
  list(TRANSFORM hdf5_support_sources PREPEND ${hdf5_support_dir}/)
  add_executable(fuzz_run_log_reader fuzz_run_log_reader.cpp ${runlog_sources}
                                     ${hdf5_support_sources})
  target_include_directories(fuzz_run_log_reader PRIVATE ${runlog_dir}/include ${runlog_dir}/src
                                                         ${hdf5_support_dir}/include)
  target_link_libraries(fuzz_run_log_reader PRIVATE drivecal::core HDF5::HDF5 Threads::Threads
                                                    drivecal_warnings)
  target_compile_options(fuzz_run_log_reader PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_run_log_reader PRIVATE -fsanitize=fuzzer,address)

  # Regenerates the seed corpus: run_log_fuzz_seeds fuzz/run_log_reader/corpus
  add_executable(run_log_fuzz_seeds make_seeds.cpp)
  target_link_libraries(run_log_fuzz_seeds PRIVATE drivecal::runlog drivecal_warnings)
endif()
