/// \file
/// The study part of a scenario (models/study.hpp).

#include "models/study.hpp"

namespace torsim::models {

Study study_of(const Scenario& scenario) {
  return {scenario.source_file, scenario.operating, scenario.limits, scenario.analyses};
}

std::set<std::string> limited_couplings(const LimitsSpec& limits) {
  std::set<std::string> ids;
  for (const auto& [id, limit] : limits.couplings) ids.insert(id);
  return ids;
}

}  // namespace torsim::models
