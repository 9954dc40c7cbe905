# libFuzzer target for the limits reader (docs/afc-limits.md, "Fuzzing"); scripts/fuzz.sh builds
# and runs it, seeded from fuzz/limits_reader/corpus/. Built only in a clang build with
# -DDRIVECAL_BUILD_FUZZERS=ON, e.g.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build/fuzz -G Ninja -DDRIVECAL_BUILD_FUZZERS=ON \
#     -DDRIVECAL_BUILD_TESTS=OFF -DDRIVECAL_BUILD_BENCHMARKS=OFF
#   cmake --build build/fuzz --target fuzz_limits_reader
#   build/fuzz/fuzz/limits_reader/fuzz_limits_reader -max_total_time=20 fuzz/limits_reader/corpus
if(CMAKE_CXX_COMPILER_ID MATCHES Clang AND TARGET drivecal_afc)
  # The module's sources are compiled again with coverage instrumentation.
  get_target_property(afc_sources drivecal_afc SOURCES)
  get_target_property(afc_dir drivecal_afc SOURCE_DIR)
  list(TRANSFORM afc_sources PREPEND ${afc_dir}/)
  add_executable(fuzz_limits_reader fuzz_limits_reader.cpp ${afc_sources})
  target_include_directories(fuzz_limits_reader PRIVATE ${afc_dir}/include ${afc_dir}/src)
  target_link_libraries(fuzz_limits_reader PRIVATE drivecal::core nlohmann_json::nlohmann_json
                                                   drivecal_warnings)
  target_compile_options(fuzz_limits_reader PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_limits_reader PRIVATE -fsanitize=fuzzer,address)
endif()
