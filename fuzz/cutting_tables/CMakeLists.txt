# libFuzzer target for the tool- and material-table readers (docs/tools-format.md,
# docs/materials-format.md); scripts/fuzz.sh builds and runs it. The cutting sources are compiled
# into the target so that libFuzzer's coverage instrumentation reaches the readers and the model.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  set(cutting_dir ${PROJECT_SOURCE_DIR}/lib/cutting)
  add_executable(fuzz_cutting_tables fuzz_cutting_tables.cpp ${cutting_dir}/src/tool.cpp
                                     ${cutting_dir}/src/material.cpp
                                     ${cutting_dir}/src/milling_force.cpp)
  target_include_directories(fuzz_cutting_tables PRIVATE ${cutting_dir}/include)
  target_link_libraries(fuzz_cutting_tables PRIVATE drivecal::core Eigen3::Eigen
                                                    nlohmann_json::nlohmann_json drivecal_warnings)
  target_compile_options(fuzz_cutting_tables PRIVATE -fsanitize=fuzzer,address,undefined
                                                     -fno-sanitize-recover=all)
  target_link_options(fuzz_cutting_tables PRIVATE -fsanitize=fuzzer,address,undefined
                                                     -fno-sanitize-recover=all)
endif()
