# Design study of the time-domain representation of loss factors, included by
# bench/CMakeLists.txt; docs/time-domain.md quotes its output.
add_executable(bench_hysteretic_design ${CMAKE_CURRENT_LIST_DIR}/bench_hysteretic_design.cpp)
target_include_directories(bench_hysteretic_design PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_hysteretic_design PRIVATE torsim::engine fmt::fmt torsim_warnings)
target_compile_definitions(bench_hysteretic_design PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
