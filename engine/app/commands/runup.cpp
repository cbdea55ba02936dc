/// \file
/// `torsim runup`: time domain (CVODE) speed ramp FROM → TO (docs/cli.md, docs/time-domain.md).

#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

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

void print_runup(const models::Model& m, const engine::RunupResult& r) {
  fmt::print("model: {} — run {} {:.0f} → {:.0f} rpm in {:.6g} s, {} working cycles\n\n", m.name,
             r.speeds.back() > r.speeds.front() ? "up" : "down",
             units::rad_per_s_to_rpm(r.speeds.front()), units::rad_per_s_to_rpm(r.speeds.back()),
             r.duration, r.speeds.size());
  fmt::print("  {:<28} {:>18} {:>10}\n", "shaft", "peak vib. N·m", "at rpm");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    fmt::print("  {:<28} {:>18.6g} {:>10.1f}\n", m.shafts[i].id, r.shafts[i].peak,
               units::rad_per_s_to_rpm(r.shafts[i].peak_speed));
  }
  print_solver(r.solver);
}

struct RunupCommand final : ScenarioCommand {
  RunupArgs args;
  std::string csv_path;

  const char* name() const override { return "runup"; }
  const char* description() const override { return "time domain (CVODE) speed ramp FROM → TO"; }
  void add_options(CLI::App& sub) override {
    args.td.add(&sub);
    sub.add_option("--from", args.from_rpm, "start speed [rpm]")
        ->required()
        ->check(CLI::PositiveNumber);
    sub.add_option("--to", args.to_rpm, "end speed [rpm] (below --from: run-down)")
        ->required()
        ->check(CLI::PositiveNumber);
    sub.add_option("--rate", args.rate_rpm, "speed change [rpm/s]")
        ->required()
        ->check(CLI::PositiveNumber);
    sub.add_option("--csv", csv_path, "write the time history (shaft torques, disc speeds) here");
    sub.add_option("--samples-per-cycle", args.samples_per_cycle,
                   "samples per window for the half-ranges (default 720)")
        ->check(CLI::Range(16, 100000));
    sub.add_option("--window-revolutions", args.window_revolutions,
                   "window of the half-ranges [reference revolutions] (default: the engine's "
                   "working cycle, one revolution without an engine)")
        ->check(CLI::PositiveNumber);
  }
  std::vector<SpeedOption> speed_options() const override {
    return {{"--from", args.from_rpm}, {"--to", args.to_rpm}};
  }
  int run(const CommandInput& in) const override {
    const models::Model& model = in.model;
    const models::Study& study = in.study;
    StreamedFile csv(csv_path);
    // SIGINT/SIGTERM stop the run-up after the working cycle in progress.
    install_interrupt_handlers();
    ProgressLine line;
    auto progress = [&](double fraction, double speed) {
      if (const int signal = interrupt_signal(); signal != 0) {
        line.finish();
        throw Interrupted(fmt::format(
            "interrupted by signal {} during the run-up at {:.1f} rpm ({:.0f} % done): {}", signal,
            units::rad_per_s_to_rpm(speed), 100.0 * fraction,
            csv_path.empty() ? std::string("no result printed")
                             : fmt::format("{} holds the time history of the finished working "
                                           "cycles; no result printed",
                                           csv.incomplete())));
      }
      line.update([&] {
        const double seconds = std::chrono::duration<double>(line.elapsed()).count();
        return fmt::format("runup: {:.1f} rpm, {:.0f} %, {} left", units::rad_per_s_to_rpm(speed),
                           100.0 * fraction,
                           fraction > 0 ? progress_duration(seconds * (1 - fraction) / fraction)
                                        : std::string("?"));
      });
    };
    const engine::RunupResult result = runup_command(model, study, args, csv, progress);
    csv.commit();
    line.finish();
    for (const std::string& w : result.warnings) fmt::print(stderr, "torsim: warning: {}\n", w);
    if (in.json) {
      std::cout << engine::runup_to_json(model, result).dump(2) << '\n';
    } else {
      print_runup(model, result);
    }
    return kExitOk;
  }
};

}  // namespace

RunupResult runup_command(const models::Model& model, const models::Study& study,
                          const RunupArgs& args, StreamedFile& csv,
                          std::function<void(double fraction, double speed)> progress) {
  engine::RunupOptions options;
  options.from = units::rpm_to_rad_per_s(args.from_rpm);
  options.to = units::rpm_to_rad_per_s(args.to_rpm);
  options.rate = units::rpm_to_rad_per_s(args.rate_rpm);
  options.initial = args.td.initial(model);
  options.time_domain = args.td.options(study);
  options.samples_per_cycle = args.samples_per_cycle;
  options.window_revolutions = args.window_revolutions > 0
                                   ? args.window_revolutions
                                   : study.analyses.runup_window_revolutions;
  // The options' problems named by their flags (docs/cli.md).
  OptionFlags flags;
  args.td.add_flags(flags, study);
  flags.flag("from", "--from");
  flags.flag("to", "--to");
  flags.flag("rate", "--rate");
  flags.flag("samples_per_cycle", "--samples-per-cycle");
  if (args.window_revolutions > 0 || study.analyses.runup_window_revolutions <= 0) {
    flags.flag("window_revolutions", "--window-revolutions");
  } else {
    flags.from("window_revolutions", {study.source_file, "/analyses/runup_window_revolutions"},
               "--window-revolutions");
  }
  flags.check(options.validate(model), "RunupOptions");
  options.csv = csv.open();
  options.progress = std::move(progress);
  return flags.run([&] { return engine::run_runup(model, options); });
}

std::unique_ptr<ScenarioCommand> make_runup_command() {
  return std::make_unique<RunupCommand>();
}

}  // namespace torsim::engine
