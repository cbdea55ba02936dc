#pragma once
/// \file
/// Holzer's transfer-matrix method for chains and branched (geared) trees.

#include "engine/analysis/modes/modes.hpp"

namespace torsim::engine {

/// Natural frequencies by Holzer's method in its Riccati (dynamic-stiffness) form.
///
/// Transferring the state (θ, T) from every free or fixed end toward a root with the
/// point matrix [1 0; −ω²J 1] and field matrix [1 1/k; 0 1] (Tiwari eqs. 28-32; gear
/// branches by the branch conditions of eqs. 42-53) is carried here as the ratio
/// z = T/θ of each subtree, which never overflows; with distributed-inertia elements the
/// field matrix is the consistent-mass element's. The sign of each ratio step (a pivot of
/// K − ω²M eliminated from the leaves) counts the natural frequencies below ω (Sturm
/// property; Wittrick and Williams 1971). Bisection on that count brackets every natural
/// frequency in order — close and repeated ones included — and refines it to
/// kHolzerRelativeTolerance. Mode shapes follow by inverse iteration on the same
/// transfer recursion.
/// \throws InputError when the shafts close a loop (the method needs a tree).
ModesResult compute_modes_holzer(const models::Model& model, const ModesOptions& options);

/// Relative width to which each ω² is bracketed.
inline constexpr double kHolzerRelativeTolerance = 1e-15;

/// Number of natural frequencies of the model with ω² < lambda (rigid-body modes included).
int count_frequencies_below(const models::Model& model, double lambda);

}  // namespace torsim::engine
