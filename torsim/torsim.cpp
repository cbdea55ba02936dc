/// \file
/// torsim's C++ entry (torsim/torsim.hpp): the loading of engine/app/cli.cpp and the commands'
/// analyses (engine/app/commands/command_analyses.hpp), without options parsing and text.

#include "torsim/torsim.hpp"

#include <utility>

#include "engine/app/commands/time_domain_cli.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/plausibility.hpp"

namespace torsim {

namespace {

/// The model, study and warnings of a loaded scenario, as engine/app/cli.cpp builds them.
LoadedScenario loaded(models::Scenario scenario) {
  models::Model model = models::build_model(scenario);
  models::Study study = models::study_of(scenario);
  std::vector<std::string> warnings = models::plausibility_warnings(scenario);
  return {std::move(scenario), std::move(model), std::move(study), std::move(warnings)};
}

}  // namespace

LoadedScenario load(const std::string& path) {
  return loaded(models::load_scenario(path));
}

LoadedScenario load_text(const std::string& text, const std::string& name) {
  return loaded(models::parse_scenario(text, name));
}

LoadedScenario load_json(const nlohmann::json& scenario, const std::string& name) {
  return load_text(scenario.dump(), name);
}

engine::ModesResult modes(const LoadedScenario& s, const engine::ModesArgs& args) {
  return engine::modes_command(s.model, s.study, args);
}

engine::ForcedResult forced(const LoadedScenario& s, const engine::ForcedArgs& args) {
  return engine::forced_command(s.model, s.study, args);
}

engine::CampbellResult campbell(const LoadedScenario& s) {
  return engine::campbell_command(s.model, s.study);
}

engine::SimulateResult simulate(const LoadedScenario& s, const engine::SimulateArgs& args) {
  engine::StreamedFile no_csv("");
  engine::SimulateResult r = engine::simulate_command(s.model, s.study, args, no_csv);
  no_csv.commit();
  return r;
}

engine::RunupResult runup(const LoadedScenario& s, const engine::RunupArgs& args) {
  engine::StreamedFile no_csv("");
  engine::RunupResult r = engine::runup_command(s.model, s.study, args, no_csv, {});
  no_csv.commit();
  return r;
}

}  // namespace torsim
