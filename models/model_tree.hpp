#pragma once
/// \file
/// The elimination tree of a model's reduced coordinates (models/numerics/tree_solver.hpp),
/// from the coupling pattern of its matrices.

#include <optional>

#include "models/model.hpp"
#include "models/numerics/tree_solver.hpp"

namespace torsim::models {

/// Which couplings define the pattern: the undamped problem needs K and M only; the damped
/// (forced, time-domain) problems also C and H.
enum class TreePattern { kUndamped, kDamped };

/// The tree rooted at the reference disc's coordinate. Returns nullopt, with `loop_shaft` set
/// to a shaft closing a loop (-1 when none is found), when the pattern is not a forest.
std::optional<TreeStructure> tree_structure(const Model& model, TreePattern pattern,
                                            int* loop_shaft = nullptr);

}  // namespace torsim::models
