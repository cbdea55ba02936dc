/// \file
/// Benchmark of the frequency-domain forced scan: not a test, run by hand with
/// `build/release/bench/bench_forced [repetitions]`.
///
///  1. Whole process: `torsim forced FILE --json` on bench/models/genset6.json and
///     shaftline80.json (400 speeds × 24 orders, synthesis of every shaft torque, disc angle
///     and disc speed included), spawned `repetitions` times; the spawn of /bin/true is the
///     process floor of this machine. Medians, because the machine is shared and noisy.
///  2. In process: compute_forced on free-free chains of 10, 100 and 1000 discs with 24 orders
///     of unit torque at the first disc, 400 speeds, one thread: the cost per speed should grow
///     linearly with the number of discs (tree LDLᵀ solves, synthesis per element).

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/bench_support.hpp"
#include "engine/analysis/frequency/forced.hpp"
#include "models/core/units.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"

using torsim::bench::chain_json;
using torsim::bench::Clock;
using torsim::bench::median;
using torsim::bench::spawn_stats;

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(3, std::atoi(argv[1])) : 21;
  const std::string exe = TORSIM_EXE;
  const std::string bench = std::string(TORSIM_SOURCE_DIR) + "/bench/models/";

  fmt::print("torsim forced scan benchmark: medians of {} runs (2 shared cores, noisy)\n\n",
             repetitions);
  fmt::print("{:<44} {:>12} {:>12}\n", "whole process", "median ms", "min ms");
  const auto floor = spawn_stats({"/bin/true"}, repetitions);
  fmt::print("{:<44} {:>12.2f} {:>12.2f}\n", "/bin/true (process floor)", 1e3 * floor.first,
             1e3 * floor.second);
  // Start-up alone (exec, loading, static initialisers, command-line set-up; no file read):
  // --version minus the floor is what every command pays before it reads its input.
  const auto version = spawn_stats({exe, "--version"}, repetitions);
  fmt::print("{:<44} {:>12.2f} {:>12.2f}\n", "torsim --version (start-up only)",
             1e3 * version.first, 1e3 * version.second);
  for (const char* name : {"genset6", "shaftline80"}) {
    const auto check = spawn_stats({exe, "check", bench + name + ".json", "--json"}, repetitions);
    fmt::print("{:<44} {:>12.2f} {:>12.2f}\n", fmt::format("torsim check {} (load only)", name),
               1e3 * check.first, 1e3 * check.second);
    const auto forced = spawn_stats({exe, "forced", bench + name + ".json", "--json"}, repetitions);
    fmt::print("{:<44} {:>12.2f} {:>12.2f}\n",
               fmt::format("torsim forced {} (400 speeds x 24 orders)", name), 1e3 * forced.first,
               1e3 * forced.second);
  }

  fmt::print("\n{:<10} {:>6} {:>16} {:>20} {:>12}\n", "chain", "dofs", "us per speed",
             "ns per speed x disc", "ms total");
  std::vector<double> orders;
  for (int k = 1; k <= 24; ++k) orders.push_back(0.5 * k);
  for (int n : {10, 100, 1000}) {
    const torsim::models::Model model =
        torsim::models::build_model(torsim::models::parse_scenario(chain_json(n), "chain.json"));
    torsim::engine::ForcedOptions options;
    for (int v = 0; v < 400; ++v) options.speeds.push_back(10.0 + 0.5 * v);
    options.orders = orders;
    options.revolutions_per_cycle = 2.0;
    options.threads = 1;
    const auto loads = [](double, Eigen::MatrixXcd& torque) { torque.row(0).setOnes(); };
    std::vector<double> t;
    const int reps = std::max(3, repetitions / (n >= 1000 ? 7 : 1));
    double sink = 0.0;
    for (int i = 0; i < reps; ++i) {
      const auto start = Clock::now();
      const torsim::engine::ForcedResult r = torsim::engine::compute_forced(model, options, loads);
      t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
      sink += r.shafts[0].vibratory_torque[0];
    }
    const double m = median(t);
    fmt::print("{:<10} {:>6} {:>16.1f} {:>20.1f} {:>12.2f}\n", fmt::format("{} discs", n),
               model.dof_count, 1e6 * m / 400, 1e9 * m / 400 / n, 1e3 * m);
    if (sink < 0) std::puts("");  // keeps the result alive
  }
  return 0;
}
