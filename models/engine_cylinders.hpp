#pragma once
/// \file
/// The cylinder list of an engine: every cylinder with its name, bank, throw and firing angle.
/// The one place that says which cylinders there are; the loader (names in firing_order,
/// firing_angles_deg and misfire), the assembly (throw inertias), the excitation (gas and inertia
/// torques per cylinder on its throw), Campbell, the misfire cases of `run` and `sweep` and the
/// report all take the cylinders from here.
///
/// Order and numbers. Cylinders are listed bank by bank (the order of `engine.banks`), within a
/// bank throw by throw (the order of `engine.throws`); a cylinder's number is its 1-based
/// position in this list. Without `engine.banks` (one bank, an in-line engine) this is the
/// numbering of `throws`, cylinder j on throw j, as before V-engines.
///
/// Names. With `engine.banks`: bank name + 1-based throw position ("A1", "B6"). Without: the
/// number ("1" … "z").
///
/// Geometry (side-by-side con-rods, docs/scenario-format.md "engine.banks"). A cylinder on a
/// bank at angle β reaches TDC when the crank has turned β past the TDC of the same throw on a
/// bank at angle 0, so its piston motion is the in-line one at θ − β: x_β(θ) = x(θ − β) with x
/// the slider crank of excitation/slider_crank.hpp, θ from that throw's TDC in the bank at 0.
/// Its whole torque (gas and reciprocating inertia) is then the single cylinder's curve at its
/// own angle from its firing TDC, θ_ref − δ_c, δ_c its firing angle; the loader checks that
/// δ_c ≡ throw angle + β (mod 360°), so that δ_c mod 360° is the cylinder's own TDC.

#include <cstddef>
#include <string>
#include <vector>

#include "models/scenario.hpp"

namespace torsim::models {

/// One cylinder of the engine.
struct CylinderData {
  std::string name;         ///< "A1" (with banks) or "1" (without).
  int number = 0;           ///< 1-based position in the cylinder list (file doc).
  int bank = 0;             ///< index into the banks (0 without `engine.banks`).
  std::string bank_name;    ///< "A" without `engine.banks`.
  int throw_index = 0;      ///< 0-based position of its throw in EngineSpec::throws.
  double bank_angle = 0;    ///< β [rad], in [0, 2π).
  double firing_angle = 0;  ///< δ [rad] after cylinder 1's firing TDC, in [0, cycle).
};

/// Whether cylinders have names ("A1", with `engine.banks`) rather than numbers; outputs then
/// name a cylinder by its name where they would give its number.
inline bool has_named_cylinders(const EngineSpec& engine) {
  return !engine.banks.empty();
}
/// Number of banks (1 without `engine.banks`).
std::size_t bank_count(const EngineSpec& engine);
/// Number of cylinders N = banks × throws.
std::size_t cylinder_count(const EngineSpec& engine);
/// Name of the cylinder of bank `bank` (0-based) on throw `throw_index` (0-based) (file doc).
std::string cylinder_name(const EngineSpec& engine, std::size_t bank, std::size_t throw_index);

/// The names of all cylinders in the list's order (file doc); needs no firing angles (the loader
/// resolves names with it before it has them).
std::vector<std::string> cylinder_names(const EngineSpec& engine);

/// The cylinder list (file doc). Needs engine.firing_angles of size cylinder_count(engine).
std::vector<CylinderData> engine_cylinders(const EngineSpec& engine);

}  // namespace torsim::models
