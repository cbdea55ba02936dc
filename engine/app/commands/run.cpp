/// \file
/// `torsim run`: the whole job — modes, Campbell, forced scan, time domain, assessment,
/// report (docs/run.md).

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/app/commands/command.hpp"
#include "engine/app/commands/command_analyses.hpp"
#include "engine/app/commands/progress.hpp"
#include "engine/jobs/interrupt.hpp"
#include "engine/jobs/run_job.hpp"
#include "engine/output/results_json.hpp"
#include "engine/output/run_files.hpp"
#include "models/core/units.hpp"
#include "models/model.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

void print_run(const models::Model& model, const std::string& out_dir, const RunJobResults& r) {
  fmt::print("model: {} — run written to {} ({} files)\n", model.name, out_dir, r.files.size());
  fmt::print("  assessment: {}\n", r.verdict.headline());
  for (const engine::VerdictFailure& f : r.verdict.failures) {
    // An infinite ratio (a limit of 0, e.g. hammering without mean torque) is "unbounded".
    fmt::print("    FAIL {} {} ({}): ratio {}{}\n", f.kind, f.element, f.case_name,
               std::isfinite(f.worst_ratio) ? fmt::format("{:.3g}", f.worst_ratio)
                                            : std::string("unbounded"),
               std::isfinite(f.at_speed)
                   ? fmt::format(" at {:.1f} rpm", units::rad_per_s_to_rpm(f.at_speed))
                   : std::string());
  }
  for (const std::string& n : r.notes) fmt::print("  note: {}\n", n);
  fmt::print("  report: {}/report.html\n", out_dir);
}

struct RunCommand final : ScenarioCommand {
  std::string out_dir;
  bool strict = false, no_time_domain = false, misfire = false, no_plots = false;
  double runup_rate_rpm = 0;
  int threads = 0;

  RunArgs args() const {
    RunArgs a;
    a.out_dir = out_dir;
    a.time_domain = !no_time_domain;
    a.misfire = misfire;
    a.plots = !no_plots;
    a.runup_rate_rpm = runup_rate_rpm;
    a.threads = threads;
    return a;
  }

  const char* name() const override { return "run"; }
  const char* description() const override {
    return "the whole job: modes, Campbell, forced scan, time domain, assessment, report";
  }
  void add_options(CLI::App& sub) override {
    sub.add_option("--out", out_dir, "output directory (created)")->required();
    sub.add_flag("--strict", strict, "exit 1 when a check fails");
    sub.add_flag("--no-time-domain", no_time_domain,
                 "skip the steady state at rated speed and the run-up (time domain)");
    sub.add_flag("--misfire", misfire, "also assess each cylinder misfiring in turn");
    sub.add_flag("--no-plots", no_plots, "do not draw the report's plots (no gnuplot)");
    sub.add_option("--threads", threads,
                   "threads of the forced scans (default 0: all cores); results are identical")
        ->check(CLI::Range(0, 1024));
    sub.add_option("--runup-rate", runup_rate_rpm,
                   "run-up rate [rpm/s] (default: the operating range in 20 s)")
        ->check(CLI::PositiveNumber);
  }
  int run(const CommandInput& in) const override {
    install_interrupt_handlers();  // keep finished results on SIGINT/SIGTERM (docs/run.md)
    RunJobOptions o = run_job_options(args(), in.warnings);
    ProgressLine line;
    o.progress = [&](const std::string& doing) {
      line.update([&] {
        return fmt::format(
            "run: {} ({} so far)", doing,
            progress_duration(std::chrono::duration<double>(line.elapsed()).count()));
      });
    };
    const RunJobResults r = run_job_to_files(in.model, in.study, o);
    line.finish();
    // The stages' warnings (the input's are on stderr already).
    for (std::size_t i = o.warnings.size(); i < r.warnings.size(); ++i)
      fmt::print(stderr, "torsim: warning: {}\n", r.warnings[i]);
    // The verdict of every case the job computed (normal firing and misfire cases).
    const bool pass = r.verdict.pass();
    if (in.json) {
      std::cout << run_to_json(out_dir, r).dump(2) << '\n';
    } else {
      print_run(in.model, out_dir, r);
    }
    return strict && !pass ? kExitLimitExceeded : kExitOk;
  }
};

}  // namespace

RunJobOptions run_job_options(const RunArgs& args, const std::vector<std::string>& warnings) {
  RunJobOptions o;
  o.out_dir = args.out_dir;
  o.time_domain = args.time_domain;
  o.misfire_cases = args.misfire;
  o.plots = args.plots;
  o.runup_rate = units::rpm_to_rad_per_s(args.runup_rate_rpm);
  o.threads = args.threads;
  o.warnings = warnings;
  return o;
}

Json run_to_json(const std::string& out_dir, const RunJobResults& r) {
  Json j;
  j["out"] = out_dir;
  j["pass"] = r.verdict.pass();
  j["verdict"] = r.verdict.status_name();
  j["files"] = r.files;
  j["notes"] = r.notes;
  return j;
}

std::unique_ptr<ScenarioCommand> make_run_command() {
  return std::make_unique<RunCommand>();
}

}  // namespace torsim::engine
