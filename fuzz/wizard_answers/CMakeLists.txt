# libFuzzer target for the wizard's answers file (docs/wizard.md, "Answers file"); scripts/fuzz.sh
# may run it like the others. The parser's source is compiled into the target so that coverage
# instrumentation reaches it.
if(CMAKE_CXX_COMPILER_ID MATCHES Clang)
  set(wizard_dir ${PROJECT_SOURCE_DIR}/lib/wizard)
  add_executable(fuzz_wizard_answers fuzz_wizard_answers.cpp ${wizard_dir}/src/answers.cpp)
  target_include_directories(fuzz_wizard_answers PRIVATE ${wizard_dir}/include)
  target_link_libraries(fuzz_wizard_answers PRIVATE drivecal::core drivecal_warnings)
  target_compile_options(fuzz_wizard_answers PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_wizard_answers PRIVATE -fsanitize=fuzzer,address)
endif()
