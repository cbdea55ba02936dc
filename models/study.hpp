#pragma once
/// \file
/// The study of a shaft line: what is asked of the installation, as opposed to what it *is*
/// (models/model.hpp). Read from the same scenario file as the model (its keys "operating",
/// "limits" and "analyses"), kept apart so that the physics (Model, built once by build_model())
/// and the analyses that run on it do not depend on them. The commands, the jobs and the
/// outputs take the Study (or the part of it they need) next to the Model; the analyses get
/// what they need of it through their options (engine/analysis/…).
///
/// Model vs Study: inertias, stiffnesses, damping, the engine and its excitation, events, the
/// initial state and the reference and load discs (resolved to disc indices, the assembly
/// needs them) belong to the Model. The speed range and rated speed, the limits the results are
/// assessed against and the options of the analyses (speed step, highest engine order, modes
/// reported, the time-domain settings of `torsim run`) belong to the Study.

#include <optional>
#include <set>
#include <string>

#include "models/scenario.hpp"

namespace torsim::models {

struct Study {
  std::string source_file;  ///< the scenario file (named in error messages).
  /// The speed range and rated speed (the scenario key "operating"); none: commands that need a
  /// speed range or rated speed ask for it (speed_grid.hpp).
  std::optional<OperatingSpec> operating;
  LimitsSpec limits;      ///< what the assessment checks the results against.
  AnalysesSpec analyses;  ///< how the analyses are run (torsim's own options).
};

/// The study part of a scenario (its "operating", "limits" and "analyses", copied unchanged).
Study study_of(const Scenario& scenario);

/// The ids of the shafts with coupling limits (`limits.couplings`): the lumped damped ones
/// report their transmitted torque in both domains even when their stiffness is not 0
/// (engine::reports_transmitted_torque, ForcedOptions::limited_couplings).
std::set<std::string> limited_couplings(const LimitsSpec& limits);

}  // namespace torsim::models
