/// \file
/// `torsim check`: validate and summarise the model (docs/cli.md).

#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "engine/app/commands/command.hpp"
#include "engine/output/results_json.hpp"
#include "models/model.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

void print_check(const models::Model& m) {
  fmt::print("model: {}\n", m.name);
  fmt::print(
      "  {} discs, {} shafts, {} gears; {} dynamic coordinates ({} zero-inertia condensed), "
      "{} rigid-body mode(s)\n",
      m.discs.size(), m.shafts.size(), m.gears.size(), m.dynamic_dofs.size(),
      m.massless_dofs.size(), m.rigid_body_modes);
  fmt::print("  total inertia referred to '{}': {:.6g} kg·m²\n",
             m.discs[static_cast<std::size_t>(m.reference_disc)].id, m.total_inertia());
  fmt::print("\n  {:<28} {:>14} {:>12}\n", "disc", "inertia kg·m²", "speed ×ref");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    fmt::print("  {:<28} {:>14.6g} {:>12.6g}\n", m.discs[i].id, m.discs[i].inertia,
               m.stations[i].speed_factor);
  }
  fmt::print("\n  {:<28} {:>16} {:>10}\n", "shaft", "stiffness N·m/rad", "elements");
  for (const models::ShaftData& s : m.shafts) {
    fmt::print("  {:<28} {:>16.6g} {:>10}\n", s.id, s.stiffness, s.element_count);
  }
}

struct CheckCommand final : ScenarioCommand {
  const char* name() const override { return "check"; }
  const char* description() const override { return "validate and summarise the model"; }
  void add_options(CLI::App& /*sub*/) override {}
  int run(const CommandInput& in) const override {
    if (in.json) {
      std::cout << engine::check_to_json(in.model).dump(2) << '\n';
    } else {
      print_check(in.model);
    }
    return kExitOk;
  }
};

}  // namespace

std::unique_ptr<ScenarioCommand> make_check_command() {
  return std::make_unique<CheckCommand>();
}

}  // namespace torsim::engine
