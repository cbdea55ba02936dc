#pragma once
/// \file
/// Reading `clutches[]` (docs/scenario-format.md "`clutches[]`"), called from parse_scenario().

#include "models/input/json_reader.hpp"
#include "models/scenario.hpp"

namespace torsim::models {

/// Reads root's optional "clutches" into sc.clutches. Needs sc.shafts read (a clutch sits on a
/// shaft, whose stiffness is the engaged clutch's).
/// \throws InputError naming the file, JSON path, expected and found value.
void read_clutches(const json::Object& root, Scenario& sc);

}  // namespace torsim::models
