/// \file
/// `torsim campbell`: critical speeds in the operating range (docs/cli.md).

#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/app/commands/command.hpp"
#include "engine/app/commands/command_analyses.hpp"
#include "engine/jobs/study_options.hpp"
#include "engine/output/results_json.hpp"
#include "models/core/units.hpp"
#include "models/model.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

void print_campbell(const models::Model& m, const engine::CampbellResult& r) {
  fmt::print("model: {} — critical speeds in {:.0f}–{:.0f} rpm\n\n", m.name,
             units::rad_per_s_to_rpm(r.speed_min), units::rad_per_s_to_rpm(r.speed_max));
  fmt::print("  {:>4} {:>10} {:>7} {:>10} {:>10} {:>6}  {}\n", "mode", "f Hz", "order", "rpm",
             "rel.exc.", "major", "source");
  for (const engine::CriticalSpeed& c : r.critical_speeds) {
    fmt::print("  {:>4} {:>10.3f} {:>7.2f} {:>10.1f} {:>10.4f} {:>6}  {}\n", c.mode,
               units::rad_per_s_to_hz(c.omega), c.order, units::rad_per_s_to_rpm(c.speed),
               c.relative_excitation, c.major ? "yes" : "", c.source);
  }
}

struct CampbellCommand final : ScenarioCommand {
  const char* name() const override { return "campbell"; }
  const char* description() const override { return "critical speeds in the operating range"; }
  void add_options(CLI::App& /*sub*/) override {}
  int run(const CommandInput& in) const override {
    const engine::CampbellResult result = campbell_command(in.model, in.study);
    if (in.json) {
      std::cout << engine::campbell_to_json(in.model, result).dump(2) << '\n';
    } else {
      print_campbell(in.model, result);
    }
    return kExitOk;
  }
};

}  // namespace

CampbellResult campbell_command(const models::Model& model, const models::Study& study) {
  return engine::run_campbell(model, engine::campbell_options(study, "campbell"));
}

std::unique_ptr<ScenarioCommand> make_campbell_command() {
  return std::make_unique<CampbellCommand>();
}

}  // namespace torsim::engine
