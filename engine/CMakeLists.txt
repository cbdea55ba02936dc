# Every engine/*.cpp except main.cpp (globbed: no per-file edits here, one writer per file).
file(GLOB torsim_engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM torsim_engine_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(torsim_engine ${torsim_engine_sources})
add_library(torsim::engine ALIAS torsim_engine)
target_link_libraries(torsim_engine
  PUBLIC torsim::models torsim::excitation torsim::integrators
  PRIVATE torsim_warnings CLI11::CLI11)

add_executable(torsim main.cpp)
target_link_libraries(torsim PRIVATE torsim::engine torsim_warnings)
set_target_properties(torsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
torsim_startup_link(torsim)  # static PIE (cmake/TorsimStartup.cmake)

# The MPI backend of `torsim sweep` (cmake/TorsimDependencies.cmake, option TORSIM_MPI) is a
# second executable, torsim-mpi, next to torsim: the same program with sweep_mpi.cpp compiled
# against MPI. torsim never loads libmpi (and its 8 shared libraries); `torsim sweep` under
# mpirun replaces itself by torsim-mpi (engine/sweep_mpi.hpp, docs/architecture.md). The MPI
# object defines every function of sweep_mpi.cpp, so the linker never takes the archive's
# MPI-less sweep_mpi.o into torsim-mpi.
if(TORSIM_HAVE_MPI)
  add_executable(torsim-mpi main.cpp sweep_mpi.cpp)
  target_link_libraries(torsim-mpi PRIVATE torsim::engine torsim_warnings MPI::MPI_CXX)
  target_compile_definitions(torsim-mpi PRIVATE TORSIM_HAVE_MPI=1)
  set_target_properties(torsim-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_dependencies(torsim torsim-mpi)  # building torsim builds the backend `torsim sweep` uses
endif()

# The scan's hot loops have x86-64-v3 clones (engine/simd.hpp). No contraction of a·b + c into
# fused multiply-adds: the compiler contracts a vectorized loop body and its scalar remainder
# differently, so results would depend on buffer alignment (run to run, rank to rank) and on
# the machine. Without it every x86-64 machine gives the same bits.
target_compile_options(torsim_engine PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
