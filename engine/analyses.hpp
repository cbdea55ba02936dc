#pragma once
/// \file
/// The analyses as the commands run them: the model's excitation wired into the forced
/// response, the speed grid and synthesis window chosen from the scenario.

#include <optional>
#include <string>
#include <vector>

#include "engine/campbell.hpp"
#include "engine/forced.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// A speed grid [rad/s]: FROM..TO by STEP, TO included when it falls on the grid.
struct SpeedGrid {
  double from = 0;
  double to = 0;
  double step = 0;
  std::vector<double> speeds() const;
};

/// Parses "FROM:TO:STEP" in rpm (the --speeds option).
/// \throws InputError (path "--speeds") for anything else.
SpeedGrid parse_speed_grid(const std::string& text);

/// The operating range of the scenario with analyses.speed_step (default 400 speeds).
/// \throws InputError when the scenario has no "operating" key.
SpeedGrid default_speed_grid(const models::Model& model, const char* command);

/// The rated speed of the scenario [rad/s].
/// \throws InputError when the scenario has no "operating" key.
double rated_speed(const models::Model& model, const char* command);

/// Forced response to the model's whole excitation (engine with its misfires, generic
/// excitations) over the given speeds; `misfiring` overrides engine.misfire when given.
/// `keep_phasors` keeps the complex shaft-torque harmonics (ForcedOptions::keep_phasors);
/// `threads` as ForcedOptions::threads (0: all cores; the sweep runs each case on 1);
/// `keep_orders` as ForcedOptions::keep_orders (the assessment and the report need the
/// per-order amplitudes; `torsim forced` prints none of them and skips them).
ForcedResult run_forced(const models::Model& model, const std::vector<double>& speeds,
                        const std::optional<std::vector<int>>& misfiring = std::nullopt,
                        bool keep_phasors = false, int threads = 0, bool keep_orders = true);

/// Campbell over the operating range, from the eigen modes.
CampbellResult run_campbell(const models::Model& model);

}  // namespace torsim::engine
