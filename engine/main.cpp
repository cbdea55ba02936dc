/// \file
/// The torsim command (docs/cli.md). Exceptions are caught here and nowhere else outside
/// the CVODE boundary (STYLE.md 9): InputError -> exit 2, NumericalError -> exit 3.

#include <cstdio>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/modes.hpp"
#include "engine/results_json.hpp"
#include "models/errors.hpp"
#include "models/model.hpp"
#include "models/scenario_loader.hpp"
#include "models/units.hpp"

namespace {

using namespace torsim;

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 3;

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

void print_modes(const models::Model& m, const engine::ModesResult& r) {
  fmt::print("model: {} — natural frequencies ({})\n\n", m.name,
             r.method == engine::ModesMethod::kEigen ? "eigen" : "holzer");
  fmt::print("  {:>4} {:>14} {:>14} {:>12}  nodes\n", "mode", "f Hz", "ω rad/s", "cpm");
  for (std::size_t i = 0; i < r.modes.size(); ++i) {
    const engine::Mode& mode = r.modes[i];
    std::string nodes = mode.rigid_body ? "rigid body" : "";
    for (const engine::ModeNode& n : mode.nodes) {
      if (!nodes.empty()) nodes += ", ";
      nodes += m.shafts[static_cast<std::size_t>(n.shaft)].id;
      nodes += n.position >= 0 ? fmt::format(" @ {:.4g} m", n.position)
                               : fmt::format(" @ {:.3f}", n.flexibility_fraction);
    }
    fmt::print("  {:>4} {:>14.6f} {:>14.6f} {:>12.2f}  {}\n", i + 1,
               units::rad_per_s_to_hz(mode.omega), mode.omega,
               units::rad_per_s_to_hz(mode.omega) * 60.0, nodes);
  }
  fmt::print("\n  mode shapes (own coordinates, max |a| = 1):\n  {:<24}", "disc");
  for (std::size_t i = 0; i < r.modes.size(); ++i) fmt::print(" {:>9}", i + 1);
  fmt::print("\n");
  for (std::size_t d = 0; d < m.discs.size(); ++d) {
    fmt::print("  {:<24}", m.discs[d].id);
    for (const engine::Mode& mode : r.modes)
      fmt::print(" {:>9.5f}", mode.shape[static_cast<Eigen::Index>(d)]);
    fmt::print("\n");
  }
}

int run(int argc, char** argv) {
  CLI::App app{"torsim: torsional vibration of reciprocating-engine installations"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "torsim 0.1.0");

  std::string scenario_path;
  bool json = false;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("scenario", scenario_path, "scenario file (JSON, docs/scenario-format.md)")
        ->required();
    sub->add_flag("--json", json, "machine-readable result on stdout, nothing else");
  };

  CLI::App* check = app.add_subcommand("check", "validate and summarise the model");
  add_common(check);

  CLI::App* modes = app.add_subcommand("modes", "natural frequencies, mode shapes and nodes");
  add_common(modes);
  std::string method = "eigen";
  int count = 0;
  modes->add_option("--method", method, "eigen (default) or holzer")
      ->check(CLI::IsMember({"eigen", "holzer"}));
  modes
      ->add_option("--count", count,
                   "number of modes, lowest first (default: all, or analyses.mode_count)")
      ->check(CLI::NonNegativeNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  const models::Scenario scenario = models::load_scenario(scenario_path);
  const models::Model model = models::build_model(scenario);

  if (check->parsed()) {
    if (json) {
      std::cout << engine::check_to_json(model).dump(2) << '\n';
    } else {
      print_check(model);
    }
  } else if (modes->parsed()) {
    engine::ModesOptions options;
    options.method =
        method == "holzer" ? engine::ModesMethod::kHolzer : engine::ModesMethod::kEigen;
    options.count = count > 0 ? count : model.analyses.mode_count;
    const engine::ModesResult result = engine::compute_modes(model, options);
    if (json) {
      std::cout << engine::modes_to_json(model, result).dump(2) << '\n';
    } else {
      print_modes(model, result);
    }
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const torsim::InputError& e) {
    std::fprintf(stderr, "torsim: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const torsim::NumericalError& e) {
    std::fprintf(stderr, "torsim: numerical failure: %s\n", e.what());
    return kExitNumerical;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torsim: internal error: %s\n", e.what());
    return kExitNumerical;
  }
}
