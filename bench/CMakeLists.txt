# Benchmarks: programs run by hand, not part of ctest (timings on shared machines are no tests).
# Their medians go into the issue notes; see bench/README.md.
add_executable(bench_forced bench_forced.cpp)
target_include_directories(bench_forced PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_forced PRIVATE torsim::engine fmt::fmt torsim_warnings)
target_compile_definitions(bench_forced PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                TORSIM_EXE="$<TARGET_FILE:torsim>")
add_dependencies(bench_forced torsim)

# Further benchmark programs, one file each (one writer per file).
file(GLOB torsim_bench_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS torsim_bench_parts)
  include(${part})
endforeach()

# bench_sweep: torsim sweep on threads and MPI ranks.
add_executable(bench_sweep bench_sweep.cpp)
target_include_directories(bench_sweep PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_sweep PRIVATE fmt::fmt nlohmann_json::nlohmann_json torsim_warnings)
target_compile_definitions(bench_sweep PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               TORSIM_EXE="$<TARGET_FILE:torsim>")
if(TORSIM_HAVE_MPI)
  target_compile_definitions(bench_sweep PRIVATE TORSIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(bench_sweep torsim)
