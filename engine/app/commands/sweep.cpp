/// \file
/// `torsim sweep`: parameter sweep of a scenario — cases, worst cases, tolerance envelopes,
/// report (docs/sweep.md).

#include <atomic>
#include <chrono>
#include <iostream>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/app/commands/command.hpp"
#include "engine/app/commands/progress.hpp"
#include "engine/jobs/interrupt.hpp"
#include "engine/jobs/sweep_mpi.hpp"
#include "engine/jobs/sweep_run.hpp"
#include "engine/output/results_json.hpp"
#include "engine/output/sweep_report.hpp"

namespace torsim::engine {

namespace {

void print_sweep(const std::string& out_dir, const SweepRunInfo& info, int ranks) {
  fmt::print("sweep: {} cases written to {} ({} computed now, {} from the checkpoint{})\n",
             info.cases, out_dir, info.computed, info.resumed,
             ranks > 0 ? fmt::format(", {} MPI ranks", ranks) : std::string());
  fmt::print("  {} of {} cases pass every check{}\n", info.cases - info.failing, info.cases,
             info.failing ? " — LIMITS EXCEEDED" : "");
  for (const std::string& n : info.notes) fmt::print("  note: {}\n", n);
  fmt::print("  report: {}/report.html\n", out_dir);
}

}  // namespace

void SweepCommand::add_options(CLI::App& sub) {
  sub.add_option("sweep", sweep_path_, "sweep file (JSON, docs/sweep.md)")->required();
  sub.add_flag("--json", json_, "machine-readable result on stdout, nothing else");
  sub.add_option("--out", out_dir_, "output directory (created; holds the checkpoint)")->required();
  sub.add_option("--threads", threads_,
                 "cases in parallel on this machine (default: all cores); under mpirun each "
                 "rank computes one case at a time")
      ->check(CLI::Range(1, 4096));
  sub.add_flag("--fresh", fresh_,
               "discard a checkpoint of another sweep in --out instead of refusing it");
  sub.add_flag("--strict", strict_, "exit 1 when a case fails a check");
  sub.add_flag("--no-plots", no_plots_, "do not draw the envelopes (no gnuplot)");
}

int SweepCommand::run(char** argv) const {
  // Under mpirun, the MPI backend is the sibling executable torsim-mpi
  // (engine/jobs/sweep_mpi.hpp): this one does not load libmpi. Before anything else happens in
  // this process.
  if (launched_by_mpirun() && !mpi_backend_available()) exec_mpi_backend(argv);
  install_interrupt_handlers();  // finished cases stay in the checkpoint (docs/sweep.md)
  SweepOptions o;
  o.out_dir = out_dir_;
  o.write_outputs = write_sweep_outputs;
  o.threads = threads_;
  o.fresh = fresh_;
  o.plots = !no_plots_;
  ProgressLine line;
  std::atomic<std::size_t> computed_here{0};
  o.progress = [&](std::size_t finished, std::size_t total) {
    const std::size_t here = ++computed_here;
    line.update([&] {
      const double seconds = std::chrono::duration<double>(line.elapsed()).count();
      const double rate = seconds > 0 ? static_cast<double>(here) / seconds : 0;
      return fmt::format("sweep: {} of {} cases, {:.3g} cases/s, {} left", finished, total, rate,
                         rate > 0 ? progress_duration(static_cast<double>(total - finished) / rate)
                                  : std::string("?"));
    });
  };
  SweepRunInfo info;
  int ranks = 0;
  if (launched_by_mpirun()) {
    MpiSweepOutcome outcome = run_sweep_mpi(sweep_path_, o);
    if (!outcome.root) return kExitOk;
    ranks = outcome.ranks;
    info = std::move(outcome.info);
  } else {
    info = run_sweep(load_sweep(sweep_path_), o);
  }
  line.finish();
  if (json_) {
    nlohmann::ordered_json j;
    j["out"] = out_dir_;
    j["cases"] = info.cases;
    j["failing_cases"] = info.failing;
    j["pass"] = info.failing == 0;
    j["resumed_cases"] = info.resumed;
    j["computed_cases"] = info.computed;
    j["mpi_ranks"] = ranks;
    j["files"] = info.files;
    j["notes"] = info.notes;
    std::cout << j.dump(2) << '\n';
  } else {
    print_sweep(out_dir_, info, ranks);
  }
  return strict_ && info.failing > 0 ? kExitLimitExceeded : kExitOk;
}

}  // namespace torsim::engine
