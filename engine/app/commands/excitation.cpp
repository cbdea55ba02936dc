/// \file
/// `torsim excitation`: per-cylinder gas, inertia and total harmonic torques at one speed
/// (docs/cli.md).

#include <cmath>
#include <complex>
#include <iostream>
#include <memory>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/app/commands/command.hpp"
#include "engine/app/commands/command_analyses.hpp"
#include "engine/output/results_json.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/units.hpp"
#include "models/model.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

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

struct ExcitationCommand final : ScenarioCommand {
  ExcitationArgs args;

  const char* name() const override { return "excitation"; }
  const char* description() const override {
    return "per-cylinder gas, inertia and total harmonic torques at one speed";
  }
  void add_options(CLI::App& sub) override {
    sub.add_option("--speed-rpm", args.speed_rpm, "reference-disc speed (default: rated speed)")
        ->check(CLI::PositiveNumber);
    sub.add_flag("--misfire", args.misfire, "the misfiring (compression-only) cylinder");
  }
  std::vector<SpeedOption> speed_options() const override {
    return {{"--speed-rpm", args.speed_rpm}};
  }
  int run(const CommandInput& in) const override {
    const ExcitationOutput out = excitation_command(in.model, in.study, args);
    const excitation::CylinderHarmonics& h = out.harmonics;
    const double mean = out.mean_torque;
    if (in.json) {
      std::cout << engine::excitation_to_json(h, mean).dump(2) << '\n';
    } else {
      print_excitation(h, mean);
    }
    return kExitOk;
  }
};

}  // namespace

ExcitationOutput excitation_command(const models::Model& model, const models::Study& study,
                                    const ExcitationArgs& args) {
  const excitation::EngineExcitation engine_excitation(model);
  const double speed = args.speed_rpm > 0
                           ? units::rpm_to_rad_per_s(args.speed_rpm)
                           : engine::rated_speed(study, "excitation without --speed-rpm");
  return {engine_excitation.cylinder_harmonics(speed, args.misfire, study.analyses.max_order),
          engine_excitation.mean_torque(speed)};
}

std::unique_ptr<ScenarioCommand> make_excitation_command() {
  return std::make_unique<ExcitationCommand>();
}

}  // namespace torsim::engine
