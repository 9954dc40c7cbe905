# libFuzzer target for the capture reader (docs/capture-format.md, "Fuzzing"). Built only in a
# clang build with -DDRIVECAL_BUILD_FUZZERS=ON, e.g.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build/fuzz -G Ninja -DDRIVECAL_BUILD_FUZZERS=ON \
#     -DDRIVECAL_BUILD_TESTS=OFF -DDRIVECAL_BUILD_BENCHMARKS=OFF
#   cmake --build build/fuzz --target fuzz_capture_reader
#   build/fuzz/fuzz/capture/fuzz_capture_reader -max_total_time=20 fuzz/capture/corpus
# libhdf5 itself is Debian's uninstrumented build: coverage guidance reaches only drivecal's
# validation, and memory errors inside libhdf5 show up only as crashes (SEGV), not as ASan
# reports.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  # The module's sources are compiled again here with coverage instrumentation, so that
  # libFuzzer sees the branches of the validation (drivecal_capture stays uninstrumented).
  get_target_property(capture_sources drivecal_capture SOURCES)
  get_target_property(capture_dir drivecal_capture SOURCE_DIR)
  list(TRANSFORM capture_sources PREPEND ${capture_dir}/)
  # ... with the shared HDF5 support they are built on (lib/hdf5).
  get_target_property(hdf5_support_sources drivecal_hdf5 SOURCES)
  get_target_property(hdf5_support_dir drivecal_hdf5 SOURCE_DIR)
  list(TRANSFORM hdf5_support_sources PREPEND ${hdf5_support_dir}/)
  add_executable(fuzz_capture_reader fuzz_capture_reader.cpp ${capture_sources}
                                   ${hdf5_support_sources})
  target_include_directories(fuzz_capture_reader PRIVATE ${capture_dir}/include ${capture_dir}/src
                                                    ${hdf5_support_dir}/include)
  target_link_libraries(fuzz_capture_reader PRIVATE drivecal::core HDF5::HDF5 Threads::Threads
                                                    drivecal_warnings)
  target_compile_options(fuzz_capture_reader PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_capture_reader PRIVATE -fsanitize=fuzzer,address)

  # Regenerates the seed corpus: capture_fuzz_seeds fuzz/capture/corpus
  add_executable(capture_fuzz_seeds make_seeds.cpp)
  target_link_libraries(capture_fuzz_seeds PRIVATE drivecal::capture HDF5::HDF5 drivecal_warnings)
endif()
