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
///
/// Two executables (docs/architecture.md, "Executables"): `torsim` is built from this file
/// without MPI (TORSIM_HAVE_MPI undefined) and never loads libmpi, so that no command pays for
/// loading and relocating OpenMPI's libraries; `torsim-mpi`, next to it and built only when
/// CMake finds MPI, is the same program with this file compiled against MPI. `torsim sweep`
/// under mpirun replaces itself (execv, same process and rank) by `torsim-mpi`
/// (exec_mpi_backend). Both variants define the same functions, so the MPI object given to the
/// `torsim-mpi` link line keeps the archive's variant out.

#include <string>

#include "engine/jobs/sweep_run.hpp"

namespace torsim::engine {

/// True when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_RANK in the environment).
bool launched_by_mpirun();

/// True when this executable was built with the MPI backend (torsim-mpi).
bool mpi_backend_available();

/// Replaces this process by `torsim-mpi` from the directory of the running executable
/// (/proc/self/exe) with the same arguments and environment. Returns only when there is no
/// such executable (torsim built without MPI) or it cannot be started; run_sweep_mpi then
/// reports the error.
void exec_mpi_backend(char** argv);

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
