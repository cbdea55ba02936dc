#pragma once

/// The speeds an analysis scans: from the operating range of the scenario (with
/// analyses.speed_step) or from a FROM:TO:STEP text [rpm]. SI inside: rad/s.

#include <string>
#include <vector>

#include "models/model.hpp"

namespace torsim::models {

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
SpeedGrid default_speed_grid(const Model& model, const char* command);

/// The rated speed of the scenario [rad/s].
/// \throws InputError when the scenario has no "operating" key.
double rated_speed(const Model& model, const char* command);

}  // namespace torsim::models
