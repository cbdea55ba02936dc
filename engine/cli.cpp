/// \file
/// The torsim command line (docs/cli.md): parsing, dispatch and text output. Exceptions
/// pass through to main() (STYLE.md 9).

#include "engine/cli.hpp"

#include <cstdio>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/analyses.hpp"
#include "engine/modes.hpp"
#include "engine/results_json.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/errors.hpp"
#include "models/model.hpp"
#include "models/scenario_loader.hpp"
#include "models/units.hpp"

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

void print_excitation(const excitation::CylinderHarmonics& h, double engine_mean) {
  fmt::print(
      "excitation of one cylinder at {:.1f} rpm (crank {:.1f} rpm){}; peak-pressure scale {:.4g}\n",
      units::rad_per_s_to_rpm(h.reference_speed), units::rad_per_s_to_rpm(h.crank_speed),
      h.misfire ? ", misfiring" : "", h.gas_scale);
  fmt::print("  mean torque {:.6g} N·m per cylinder, {:.6g} N·m for the engine\n\n", h.mean_torque,
             engine_mean);
  fmt::print("  {:>6} {:>12} {:>12} {:>12} {:>10}\n", "order", "gas N·m", "inertia N·m",
             "total N·m", "phase °");
  for (std::size_t k = 0; k < h.orders.size(); ++k) {
    fmt::print("  {:>6.1f} {:>12.5g} {:>12.5g} {:>12.5g} {:>10.2f}\n", h.orders[k],
               std::abs(h.gas[k]), std::abs(h.inertia[k]), std::abs(h.total[k]),
               std::arg(h.total[k]) / units::kDegToRad);
  }
}

void print_forced(const models::Model& m, const engine::ForcedResult& r) {
  fmt::print(
      "model: {} — forced response, {} speeds {:.0f}–{:.0f} rpm, {} orders, synthesis over {:g} "
      "rev{}\n\n",
      m.name, r.speeds.size(), units::rad_per_s_to_rpm(r.speeds.front()),
      units::rad_per_s_to_rpm(r.speeds.back()), r.orders.size(), r.revolutions_per_cycle,
      r.periodic ? "" : " (orders not commensurate: extremes approximate)");
  fmt::print("  {:<28} {:>16} {:>10} {:>12} {:>14}\n", "shaft", "max vib. N·m", "at rpm",
             "stress MPa", "Σ|T_q| N·m");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const engine::ShaftResponse& s = r.shafts[i];
    Eigen::Index at = 0;
    s.vibratory_torque.maxCoeff(&at);
    const std::string stress =
        s.stress.size() > 0 ? fmt::format("{:.4g}", s.stress[at] * 1e-6) : "-";
    fmt::print("  {:<28} {:>16.6g} {:>10.1f} {:>12} {:>14.6g}\n", m.shafts[i].id,
               s.vibratory_torque[at],
               units::rad_per_s_to_rpm(r.speeds[static_cast<std::size_t>(at)]), stress,
               s.amplitude_sum[at]);
  }
  fmt::print("\n  {:<28} {:>16} {:>10} {:>18}\n", "disc", "max ampl. mrad", "at rpm",
             "cyclic irregularity");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    const engine::DiscResponse& d = r.discs[i];
    Eigen::Index at = 0;
    d.amplitude.maxCoeff(&at);
    fmt::print("  {:<28} {:>16.5g} {:>10.1f} {:>18.5g}\n", m.discs[i].id, d.amplitude[at] * 1e3,
               units::rad_per_s_to_rpm(r.speeds[static_cast<std::size_t>(at)]),
               d.cyclic_irregularity[at]);
  }
}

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

}  // namespace

int run_cli(int argc, char** argv) {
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

  CLI::App* excitation_cmd = app.add_subcommand(
      "excitation", "per-cylinder gas, inertia and total harmonic torques at one speed");
  add_common(excitation_cmd);
  double speed_rpm = 0;
  bool misfire = false;
  excitation_cmd
      ->add_option("--speed-rpm", speed_rpm, "reference-disc speed (default: rated speed)")
      ->check(CLI::PositiveNumber);
  excitation_cmd->add_flag("--misfire", misfire, "the misfiring (compression-only) cylinder");

  CLI::App* forced =
      app.add_subcommand("forced", "frequency-domain steady state over the speed range");
  add_common(forced);
  std::string speeds_text;
  forced->add_option("--speeds", speeds_text,
                     "FROM:TO:STEP in rpm (default: the operating range, 400 speeds)");

  CLI::App* campbell = app.add_subcommand("campbell", "critical speeds in the operating range");
  add_common(campbell);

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
  } else if (excitation_cmd->parsed()) {
    const excitation::EngineExcitation engine_excitation(model);
    const double speed = speed_rpm > 0
                             ? units::rpm_to_rad_per_s(speed_rpm)
                             : engine::rated_speed(model, "excitation without --speed-rpm");
    const excitation::CylinderHarmonics h =
        engine_excitation.cylinder_harmonics(speed, misfire, model.analyses.max_order);
    const double mean = engine_excitation.mean_torque(speed);
    if (json) {
      std::cout << engine::excitation_to_json(h, mean).dump(2) << '\n';
    } else {
      print_excitation(h, mean);
    }
  } else if (forced->parsed()) {
    const engine::SpeedGrid grid = speeds_text.empty() ? engine::default_speed_grid(model, "forced")
                                                       : engine::parse_speed_grid(speeds_text);
    const engine::ForcedResult result = engine::run_forced(model, grid.speeds());
    if (json) {
      std::cout << engine::forced_to_json(model, result).dump(2) << '\n';
    } else {
      print_forced(model, result);
    }
  } else if (campbell->parsed()) {
    const engine::CampbellResult result = engine::run_campbell(model);
    if (json) {
      std::cout << engine::campbell_to_json(model, result).dump(2) << '\n';
    } else {
      print_campbell(model, result);
    }
  }
  return kExitOk;
}

}  // namespace torsim::engine
