#pragma once
/// \file
/// The referred (equivalent) system: the mass-elastic data of a geared line referred to the speed
/// of the reference disc, and the equivalent length of stepped shafts at a reference diameter
/// (Tiwari's course notes, "System with a Stepped Shaft" eq. 20 and "Geared Systems"
/// eqs. 37-41). A class submission lists the line this way.
///
/// With s = ω_element/ω_reference (Station::speed_factor, signed: negative behind an odd number
/// of meshes), the equivalent gearless line has the same kinetic and strain energy when every
/// inertia is J·s² and every stiffness k·s² (the notes divide by n² with n = 1/s). Its natural
/// frequencies are those of the geared model.

#include <optional>
#include <vector>

#include "models/model.hpp"

namespace torsim::models {

/// A disc referred to the reference speed.
struct ReferredDisc {
  double speed_ratio = 1;       ///< s = ω_disc/ω_ref, signed [-].
  double inertia_referred = 0;  ///< J·s² [kg·m²].
};

/// A shaft (coupling, crank-throw spring) referred to the reference speed.
struct ReferredShaft {
  double speed_ratio = 1;         ///< s of its end stations (a shaft never spans a gear) [-].
  double stiffness_referred = 0;  ///< k·s² [N·m/rad].
  double inertia_referred = 0;  ///< distributed inertia ρ·I_p·L·s² (FE shafts), else 0 [kg·m²].
  /// With sections only: d_ref, the first section's outer diameter [m].
  std::optional<double> reference_diameter;
  /// With sections only: l_e = Σ l_i·I_p(d_ref)/I_p,i, the length of a solid shaft of diameter
  /// d_ref with the shaft's own stiffness k = G·I_p(d_ref)/l_e [m]; not referred (no s²).
  std::optional<double> equivalent_length;
};

/// One row of the mass-elastic table: a disc or a shaft, by index into Model::discs/shafts.
struct MassElasticRow {
  bool is_disc = true;
  int index = 0;
};

/// The mass-elastic table referred to the reference disc's speed.
struct ReferredSystem {
  int reference_disc = 0;             ///< Model::reference_disc.
  std::vector<ReferredDisc> discs;    ///< per disc, model order.
  std::vector<ReferredShaft> shafts;  ///< per shaft, model order.
  /// Σ J·s² over discs plus the shafts' referred distributed inertia; equals
  /// Model::total_inertia() [kg·m²].
  double total_inertia = 0;
  /// The order a submission lists them: every disc (model order) followed by the shafts whose
  /// "from" end it is (model order); each disc and shaft exactly once.
  std::vector<MassElasticRow> rows;
};

/// Equivalent length l_e = Σ l_i·(π d_ref⁴/32)/I_p,i [m] of sections in series at the reference
/// diameter d_ref [m] (Tiwari eq. 20; I_p,i = π(d_o⁴ − d_i⁴)/32 for a hollow section).
double equivalent_length(const std::vector<ShaftSection>& sections, double reference_diameter);

/// The model's mass-elastic data referred to the speed of Model::reference_disc.
ReferredSystem referred_system(const Model& model);

}  // namespace torsim::models
