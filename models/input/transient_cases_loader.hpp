#pragma once
/// \file
/// Reading `analyses.transient_cases[]` (docs/scenario-format.md "analyses", docs/run.md
/// "Transient cases"), called from parse_scenario() once the events, ice sequences, governor
/// and operating speeds are read.

#include "models/input/json_reader.hpp"
#include "models/scenario.hpp"

namespace torsim::models {

/// The case kinds the loader accepts, as written ("ice", "short_circuit", "load_step").
const std::vector<std::string>& transient_case_kinds();

/// Reads `analyses` (the object at /analyses) key "transient_cases" into
/// sc.analyses.transient_cases. `root` is the scenario object: its `events` array resolves the
/// references (indices as written there, mapped to Scenario::events, which holds the tabulated
/// events first and the built-in ones after them). Needs sc.events, sc.ice and sc.operating read.
/// \throws InputError naming the file, JSON path, expected and found value.
void read_transient_cases(const json::Object& root, const json::Object& analyses, Scenario& sc);

}  // namespace torsim::models
