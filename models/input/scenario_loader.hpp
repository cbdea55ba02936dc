#pragma once
/// \file
/// Reading a scenario file (docs/scenario-format.md, docs/scenario-format.md).

#include <string>

#include "models/input/input_file.hpp"  // kMaxScenarioBytes
#include "models/scenario.hpp"

namespace torsim::models {

/// Reads, parses and validates a scenario file; converts every value to SI.
/// \throws InputError naming the file, JSON path, expected and found value.
Scenario load_scenario(const std::string& path);

/// Same, from text already in memory; `file` is used in messages.
Scenario parse_scenario(const std::string& text, const std::string& file);

}  // namespace torsim::models
