#pragma once
/// \file
/// Torsional stiffness and inertia of plain, stepped and hollow shafts and of crank throws.

#include <vector>

#include "models/scenario.hpp"

namespace torsim::models {

/// Polar second moment of area I_p = π(D⁴ − d⁴)/32 [m⁴] of a hollow circular section.
double polar_moment(double outer_diameter, double inner_diameter);

/// Stiffness of one uniform section, k = G·I_p/L [N·m/rad] (Tiwari eq. 1).
double section_stiffness(const ShaftSection& s, double shear_modulus);

/// Stiffness of sections in series, 1/k = Σ 1/k_i [N·m/rad] (Tiwari eq. 20).
double series_stiffness(const std::vector<ShaftSection>& sections, double shear_modulus);

/// Mass moment of inertia of the shaft about its axis, ρ·I_p·L summed [kg·m²].
double shaft_inertia(const std::vector<ShaftSection>& sections, double density);

/// Equivalent length L_e of a crank throw at the journal diameter [m] (docs/references.md §6).
///
/// Carter (1928, BICERA; Timoshenko):
///   L_e = D_j⁴ [ (L_j + 0.8 h)/(D_j⁴ − d_j⁴) + 0.75 L_p/(D_p⁴ − d_p⁴) + 1.5 R/(h B³) ]
/// Ker Wilson:
///   L_e = D_j⁴ [ (L_j + 0.4 D_j)/(D_j⁴ − d_j⁴) + (L_p + 0.4 D_p)/(D_p⁴ − d_p⁴)
///               + (R − 0.2 (D_j + D_p))/(h B³) ]
/// Both are empirical; they scatter by ±10-20 % against measurement or FEA, and the
/// coefficients are tagged [MEM] (unverified) in docs/references.md: engine-maker data override
/// them.
double crank_throw_equivalent_length(const CrankThrowGeometry& g);

/// k = G·π·D_j⁴/(32·L_e) [N·m/rad].
double crank_throw_stiffness(const CrankThrowGeometry& g, double shear_modulus);

}  // namespace torsim::models
