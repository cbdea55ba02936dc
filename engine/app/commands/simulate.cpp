/// \file
/// `torsim simulate`: time domain (CVODE) at constant speed until steady state or for
/// --duration (docs/cli.md, docs/time-domain.md).

#include <algorithm>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/app/commands/command.hpp"
#include "engine/app/commands/command_analyses.hpp"
#include "engine/app/commands/progress.hpp"
#include "engine/app/commands/time_domain_cli.hpp"
#include "engine/jobs/interrupt.hpp"
#include "engine/output/results_json.hpp"
#include "models/core/units.hpp"
#include "models/model.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

void print_simulate(const models::Model& m, const engine::SimulateResult& r) {
  fmt::print("model: {} — time domain at {:.1f} rpm, {} working cycles ({:.6g} s), {}{}\n\n",
             m.name, units::rad_per_s_to_rpm(r.speed), r.cycles, r.duration,
             r.sample_interval > 0
                 ? fmt::format("whole run (sampled every {:.4g} s)", r.sample_interval)
                 : "last cycle",
             r.converged ? "" : fmt::format(" (NOT converged: change {:.3g})", r.cycle_change));
  const bool peaks = !r.shafts.empty() && r.shafts.front().peak_torque >= 0;
  const bool transmitted =
      std::any_of(r.shafts.begin(), r.shafts.end(),
                  [](const engine::ShaftSteady& s) { return s.transmitted_torque >= 0; });
  fmt::print("  {:<28} {:>16} {:>16} {:>12}{}{}\n", "shaft", "vib. torque N·m", "mean torque N·m",
             "stress MPa", peaks ? fmt::format(" {:>16}", "peak |T| N·m") : "",
             transmitted ? fmt::format(" {:>16}", "transmitted N·m") : "");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const engine::ShaftSteady& s = r.shafts[i];
    fmt::print("  {:<28} {:>16.6g} {:>16.6g} {:>12}{}{}\n", m.shafts[i].id, s.vibratory_torque,
               s.mean_torque, s.stress >= 0 ? fmt::format("{:.4g}", s.stress * 1e-6) : "-",
               peaks ? fmt::format(" {:>16.6g}", s.peak_torque) : "",
               !transmitted                ? ""
               : s.transmitted_torque >= 0 ? fmt::format(" {:>16.6g}", s.transmitted_torque)
                                           : fmt::format(" {:>16}", "-"));
  }
  fmt::print("\n  {:<28} {:>16} {:>18}\n", "disc", "ampl. mrad", "cyclic irregularity");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    fmt::print("  {:<28} {:>16.5g} {:>18.5g}\n", m.discs[i].id, r.discs[i].amplitude * 1e3,
               r.discs[i].cyclic_irregularity);
  }
  print_solver(r.solver);
}

struct SimulateCommand final : ScenarioCommand {
  SimulateArgs args;
  std::string csv_path;

  const char* name() const override { return "simulate"; }
  const char* description() const override {
    return "time domain (CVODE) at constant speed until steady state or for --duration";
  }
  void add_options(CLI::App& sub) override {
    args.td.add(&sub);
    sub.add_option("--speed-rpm", args.speed_rpm, "reference-disc speed (default: rated speed)")
        ->check(CLI::PositiveNumber);
    sub.add_option("--duration", args.duration, "integrate exactly this long [s]")
        ->check(CLI::PositiveNumber);
    sub.add_option("--cycle-tolerance", args.cycle_tolerance,
                   "steady when the half-ranges of consecutive working cycles agree to this "
                   "(relative, default 1e-4)")
        ->check(CLI::Range(1e-12, 1.0));
    sub.add_option("--csv", csv_path,
                   "write the time history (shaft torques, disc speeds) of every cycle here");
    sub.add_option("--max-cycles", args.max_cycles, "give up after this many cycles (default 2000)")
        ->check(CLI::Range(2, 100000000));
  }
  std::vector<SpeedOption> speed_options() const override {
    return {{"--speed-rpm", args.speed_rpm}};
  }
  int run(const CommandInput& in) const override {
    const models::Model& model = in.model;
    const models::Study& study = in.study;
    StreamedFile csv(csv_path);
    // SIGINT/SIGTERM stop the run at the next progress call (every few working cycles).
    install_interrupt_handlers();
    ProgressLine line;
    const double end = args.duration;
    auto progress = [&](double t) {
      if (const int signal = interrupt_signal(); signal != 0) {
        line.finish();
        throw Interrupted(fmt::format(
            "interrupted by signal {} during the simulation at t = {:.4g} s: {}", signal, t,
            csv_path.empty() ? std::string("no result printed")
                             : fmt::format("{} holds the time history up to there; no result "
                                           "printed",
                                           csv.incomplete())));
      }
      line.update([&] {
        return end > 0 ? fmt::format("simulate: t = {:.4g} s of {:.4g} s ({:.0f} %)", t, end,
                                     100 * t / end)
                       : fmt::format("simulate: t = {:.4g} s, steady state not yet reached", t);
      });
    };
    const engine::SimulateResult result = simulate_command(model, study, args, csv, progress);
    line.finish();
    csv.commit();
    if (in.json) {
      std::cout << engine::simulate_to_json(model, result, &study.limits).dump(2) << '\n';
    } else {
      print_simulate(model, result);
    }
    return kExitOk;
  }
};

}  // namespace

SimulateResult simulate_command(const models::Model& model, const models::Study& study,
                                const SimulateArgs& args, StreamedFile& csv,
                                std::function<void(double time)> progress) {
  engine::SimulateOptions options;
  // A line driven by events (or clutches) only may stand still: without --speed-rpm it does.
  const bool event_only = !model.engine && model.excitations.empty() &&
                          (!model.events.empty() || !model.clutches.empty());
  options.speed = args.speed_rpm > 0 ? units::rpm_to_rad_per_s(args.speed_rpm)
                  : event_only       ? 0.0
                                     : engine::rated_speed(study, "simulate without --speed-rpm");
  options.duration = args.duration;
  options.cycle_tolerance = args.cycle_tolerance;
  options.max_cycles = args.max_cycles;
  options.initial = args.td.initial(model);
  options.time_domain = args.td.options(study);
  // The options' problems named by their flags (docs/cli.md).
  OptionFlags flags;
  args.td.add_flags(flags, study);
  if (args.speed_rpm > 0) {
    flags.flag("speed", "--speed-rpm");
  } else {
    flags.from("speed", {study.source_file, "/operating/rated_speed_rpm"}, "--speed-rpm");
  }
  flags.flag("duration", "--duration");
  flags.flag("cycle_tolerance", "--cycle-tolerance");
  flags.flag("max_cycles", "--max-cycles");
  flags.check(options.validate(model), "SimulateOptions");
  options.csv = csv.open();
  options.progress = std::move(progress);
  return flags.run([&] { return engine::run_simulate(model, options); });
}

std::unique_ptr<ScenarioCommand> make_simulate_command() {
  return std::make_unique<SimulateCommand>();
}

}  // namespace torsim::engine
