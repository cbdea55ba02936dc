#pragma once
/// \file
/// The JSON results of ../shared/CONTRACT.md ("JSON results"), with units in the keys.

#include <nlohmann/json.hpp>

#include "engine/modes.hpp"
#include "models/model.hpp"

namespace torsim::engine {

using Json = nlohmann::ordered_json;

/// `torsim check`: the model as used, after derivation from geometry and engine data.
Json check_to_json(const models::Model& model);

/// `torsim modes`.
Json modes_to_json(const models::Model& model, const ModesResult& result);

}  // namespace torsim::engine
