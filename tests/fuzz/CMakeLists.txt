# libFuzzer targets, built only with -DTORSIM_FUZZ=ON and clang (cmake/fuzz.sh).
add_executable(fuzz_scenario fuzz_scenario.cpp)
target_include_directories(fuzz_scenario PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_scenario PRIVATE torsim::input)
target_compile_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)

# The command line: argv vectors into engine::run_cli.
add_executable(fuzz_cli fuzz_cli.cpp)
target_include_directories(fuzz_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_cli PRIVATE torsim::engine)
target_compile_options(fuzz_cli PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_cli PRIVATE -fsanitize=fuzzer)
