#pragma once
/// \file
/// Craig–Bampton reduction of the FE shafts of the time domain (TimeDomainOptions::fe_reduction,
/// docs/time-domain.md "Reduced FE shafts"): which shafts reduce, their constraint and
/// fixed-interface modes, and the reduced matrices TᵀAT on their tree (ShaftLineSystem).

#include <optional>
#include <vector>

#include <Eigen/SparseCore>

#include "engine/analysis/time/shaft_line_system.hpp"
#include "models/model.hpp"
#include "models/numerics/tree_solver.hpp"

namespace torsim::engine {

/// Craig–Bampton reduction of the FE shafts (docs/time-domain.md, "Reduced FE shafts"). For the
/// inner nodes I of a shaft between end coordinates B (one or two; a grounded end has none):
///
///   q_I = Ψ q_B + Φ η,   Ψ = −K_II⁻¹ K_IB (constraint modes: the static shape),
///   K_II φ_k = ω_k² M_II φ_k, φ_kᵀ M_II φ_k = 1 (fixed-interface modes, ω_k ≤ cutoff kept)
///
/// (Craig & Bampton, AIAA J. 6 (1968) 1313). Then q_model = T q with q = (kept model coordinates,
/// η of every reduced shaft), and M_r = TᵀMT, C_r = TᵀCT, K_r = TᵀKT: η_k has unit mass, stiffness
/// ω_k² and no stiffness coupling to q_B (KΨ + K_IB = 0); its mass couples it to the two ends.
/// The shaft's damping is stiffness-proportional (c_e/k_e equal for all its elements, and the
/// loss factor's c_eq ∝ k), so C_r has the same pattern: checked, else the shaft stays full.
struct CbReduction {
  int kept = 0;                           // kept model coordinates (lead the coordinates)
  std::vector<int> index;                 // model dof → coordinate, −1: condensed inner node
  std::vector<int> model_dof;             // coordinate → model dof, −1: modal coordinate
  Eigen::SparseMatrix<double> transform;  // T (model dofs × coordinates)
  // Residual-flexibility recovery of the inner nodes (the omitted modes' quasi-static response
  // to the ends' inertia and damping loads): q_model = T q + R_a q̈ + R_v q̇ (model dofs ×
  // coordinates, nonzero in the ends' columns only).
  Eigen::SparseMatrix<double> recover_a, recover_v;
  struct Modal {
    int shaft = 0, number = 0;
    double omega = 0;
    int a = -1, b = -1;  // model dofs of the shaft's ends (b −1: grounded end)
  };
  std::vector<Modal> modal;  // coordinate kept + i
  std::vector<ReducedShaft> shafts;
};

/// Dropped entries of the reduced matrices (rounding of exact CB zeros) must be this small
/// relative to √(A_ii·A_jj).
constexpr double kCbZero = 1e-9;

/// The reduction of every FE shaft that qualifies (linear, with inertia, inner nodes on no other
/// station, stiffness-proportional damping); modes up to `cutoff` [rad/s] kept. nullopt: none.
std::optional<CbReduction> craig_bampton(const models::Model& m,
                                         const Eigen::SparseMatrix<double>& mass,
                                         const Eigen::SparseMatrix<double>& damping,
                                         const Eigen::SparseMatrix<double>& stiffness,
                                         double cutoff);

/// The matrices TᵀAT of a CB reduction and the reduced tree (kept coordinates, modes as attached
/// leaves).
struct CbReducedMatrices {
  models::TreeStructure tree;
  Eigen::SparseMatrix<double> mass, damping, stiffness;
};

/// TᵀAT of the CB reduction and the reduced tree (kept coordinates, modes as attached leaves),
/// rooted at the reference disc; nullopt (keep the full model) when an entry outside that
/// pattern is more than rounding (kCbZero).
std::optional<CbReducedMatrices> reduce_matrices(const CbReduction& cb, const models::Model& model,
                                                 const Eigen::SparseMatrix<double>& mass,
                                                 const Eigen::SparseMatrix<double>& damping,
                                                 const Eigen::SparseMatrix<double>& stiffness);

}  // namespace torsim::engine
