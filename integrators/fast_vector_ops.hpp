#pragma once
/// \file
/// Optimised replacements for the serial N_Vector operations that CVODE spends its time in.
///
/// Why: Debian's libsundials (6.4.1) is built without optimisation (its serial vector kernels
/// keep every loop variable on the stack; a profile of a genset run showed N_VWSqrSumLocal_Serial
/// alone at 20–37 % of the run). The operations below are the same arithmetic, compiled with the
/// project's flags, installed into the ops table of the state vector before CVodeInit; every
/// vector CVODE clones from it inherits them (N_VCloneEmpty copies the ops table).

#include <nvector/nvector_serial.h>

namespace torsim::integrators {

/// Replaces the standard, fused and vector-array operations of a serial N_Vector with
/// compiled loops of identical semantics (SUNDIALS 6.4 N_Vector API).
void install_fast_vector_ops(N_Vector v);

}  // namespace torsim::integrators
