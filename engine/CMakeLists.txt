# engine/: the analyses, the assessment, the output, the jobs and the torsim command, one
# library per folder (the layers of the top-level CMakeLists.txt; docs/architecture.md).
#
# The scan's hot loops have x86-64-v3 clones (models/numerics/simd.hpp). No contraction of
# a·b + c into fused multiply-adds anywhere in engine/: the compiler contracts a vectorized loop
# body and its scalar remainder differently, so results would depend on buffer alignment (run
# to run, rank to rank) and on the machine. Without it every x86-64 machine gives the same bits.
function(torsim_engine_library name)
  add_library(torsim_${name} STATIC ${ARGN})
  add_library(torsim::${name} ALIAS torsim_${name})
  target_link_libraries(torsim_${name} PRIVATE $<BUILD_INTERFACE:torsim_warnings>)
  target_compile_options(torsim_${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
endfunction()

add_subdirectory(analysis)
add_subdirectory(assessment)
add_subdirectory(jobs)
add_subdirectory(output)
add_subdirectory(app)

# Everything a test or a benchmark links: the libraries of every layer, with the sweep's
# thread backend (engine/jobs/CMakeLists.txt).
add_library(torsim_engine INTERFACE)
add_library(torsim::engine ALIAS torsim_engine)
target_link_libraries(torsim_engine INTERFACE torsim::app torsim::sweep_local)
