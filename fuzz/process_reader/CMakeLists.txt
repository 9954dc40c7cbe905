# libFuzzer target for the process-file reader (docs/process-format.md, "Fuzzing"); scripts/fuzz.sh
# builds and runs it, seeded from fuzz/process_reader/corpus/. Built only in a clang build with
# -DDRIVECAL_BUILD_FUZZERS=ON, e.g.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build/fuzz -G Ninja -DDRIVECAL_BUILD_FUZZERS=ON \
#     -DDRIVECAL_BUILD_TESTS=OFF -DDRIVECAL_BUILD_BENCHMARKS=OFF
#   cmake --build build/fuzz --target fuzz_process_reader
#   build/fuzz/fuzz/process_reader/fuzz_process_reader -max_total_time=20 fuzz/process_reader/corpus
# As for the capture reader, libhdf5 is Debian's uninstrumented build: coverage guidance reaches
# drivecal's validation only.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang AND TARGET drivecal_process)
  # The module's sources are compiled again with coverage instrumentation.
  get_target_property(process_sources drivecal_process SOURCES)
  get_target_property(process_dir drivecal_process SOURCE_DIR)
  list(TRANSFORM process_sources PREPEND ${process_dir}/)
  # ... with the shared HDF5 support they are built on (lib/hdf5).
  get_target_property(hdf5_support_sources drivecal_hdf5 SOURCES)
  get_target_property(hdf5_support_dir drivecal_hdf5 SOURCE_DIR)
  list(TRANSFORM hdf5_support_sources PREPEND ${hdf5_support_dir}/)
  add_executable(fuzz_process_reader fuzz_process_reader.cpp ${process_sources}
                                   ${hdf5_support_sources})
  target_include_directories(fuzz_process_reader PRIVATE ${process_dir}/include ${process_dir}/src
                                                    ${hdf5_support_dir}/include)
  target_link_libraries(fuzz_process_reader PRIVATE drivecal::core Eigen3::Eigen HDF5::HDF5
                                                    drivecal_warnings)
  target_compile_options(fuzz_process_reader PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_process_reader PRIVATE -fsanitize=fuzzer,address)

  # Regenerates the seed corpus: process_fuzz_seeds fuzz/process_reader/corpus
  add_executable(process_fuzz_seeds make_seeds.cpp)
  target_link_libraries(process_fuzz_seeds PRIVATE drivecal::process HDF5::HDF5 drivecal_warnings)
endif()
