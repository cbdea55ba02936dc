# Jobs: the main job of `torsim run` and the parameter sweep, their load cases and interrupts.
torsim_engine_library(jobs
  interrupt.cpp
  load_case.cpp
  passage_case.cpp
  run_job.cpp
  study_options.cpp
  sweep_run.cpp
  transient_cases.cpp)
target_link_libraries(torsim_jobs PUBLIC torsim::assessment torsim::analysis_time torsim::input)

# The sweep's backend over processes (sweep_mpi.hpp), compiled twice and chosen by what links
# it: torsim::sweep_local (no MPI: reports that the backend is not available) into torsim, the
# tests and the benchmarks; torsim::sweep_mpi (the MPI backend, option TORSIM_MPI in
# cmake/TorsimDependencies.cmake) into the second executable torsim-mpi only, so that torsim
# never loads libmpi and its shared libraries. Each executable has exactly one definition.
torsim_engine_library(sweep_local sweep_mpi.cpp)
target_link_libraries(torsim_sweep_local PUBLIC torsim::jobs)
if(TORSIM_HAVE_MPI)
  torsim_engine_library(sweep_mpi sweep_mpi.cpp)
  target_link_libraries(torsim_sweep_mpi PUBLIC torsim::jobs PRIVATE MPI::MPI_CXX)
  target_compile_definitions(torsim_sweep_mpi PRIVATE TORSIM_HAVE_MPI=1)
endif()
