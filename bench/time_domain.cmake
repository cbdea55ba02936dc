# Time-domain benchmark, included by bench/CMakeLists.txt.
add_executable(bench_time_domain ${CMAKE_CURRENT_LIST_DIR}/bench_time_domain.cpp)
target_include_directories(bench_time_domain PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_time_domain PRIVATE torsim::engine fmt::fmt torsim_warnings)
target_compile_definitions(bench_time_domain PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     TORSIM_EXE="$<TARGET_FILE:torsim>")
add_dependencies(bench_time_domain torsim)
