#pragma once
/// \file
/// The MPI backend of `torsim sweep` (docs/sweep.md), built when CMake finds Debian's OpenMPI
/// (option TORSIM_MPI). Under `mpirun -np N torsim sweep ...` rank 0 reads and validates the
/// sweep, owns the output directory and the checkpoint, computes cases on one thread and hands
/// out case indices on request to the other ranks (dynamic load balancing: a rank asks for the
/// next case when it has sent the result of the last one). Results are merged in case order by
/// the same code as the threaded run, so the files are byte-identical to it.
///
/// MPI is initialised only here, and only when the process was started by mpirun (its
/// environment says so), so that no other command pays for MPI_Init.

#include <string>

#include "engine/sweep_run.hpp"

namespace torsim::engine {

/// True when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_RANK in the environment).
bool launched_by_mpirun();

/// True when this torsim was built with the MPI backend.
bool mpi_backend_available();

struct MpiSweepOutcome {
  bool root = true;  ///< rank 0 (prints the summary); other ranks print nothing.
  int ranks = 1;
  SweepRunInfo info;  ///< rank 0 only.
};

/// Runs the sweep across the ranks of MPI_COMM_WORLD. Every rank calls it.
/// \throws (rank 0) InputError, NumericalError, Interrupted as run_sweep; other ranks return
///   quietly when rank 0 rejected the input (root = false, info empty).
MpiSweepOutcome run_sweep_mpi(const std::string& sweep_file, const SweepOptions& options);

}  // namespace torsim::engine
