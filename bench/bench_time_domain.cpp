/// \file
/// Benchmark of the time domain: not a test, run by hand with
/// `build/release/bench/bench_time_domain [repetitions]`.
///
///  1. Whole process: `torsim simulate genset6.json --speed-rpm 1500 --duration 20
///     --excitation-angle prescribed` and `torsim simulate shaftline80.json --duration 2 ...`,
///     and `torsim runup genset6.json --from 300 --to 1800 --rate 75`, spawned `repetitions`
///     times (medians; /bin/true is the process floor).
///  2. In process, the same runs once more for the solver counts, and the deviation of the last
///     cycle's half-ranges from the frequency-domain steady state (run_forced) at that speed.
///  3. Cost against size: free-free chains of 10, 100 and 1000 discs (k = 1e6, c = 20, J = 1,
///     orders 1..12 of 100 N·m at the first disc), 0.5 s at 600 rpm, with the structured
///     (tree LDLᵀ), band and dense Newton solvers (dense up to 100 discs).

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/bench_support.hpp"
#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "models/core/units.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"

namespace {

using torsim::bench::Clock;
using torsim::bench::median;
using torsim::bench::spawn_once;
using namespace torsim;

double spawn_median(const std::vector<std::string>& args, int repetitions) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) t.push_back(spawn_once(args));
  return median(t);
}

double time_median(const std::function<void()>& f, int repetitions) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  return median(t);
}

/// The benchmark chain with 12 orders of 100 N·m at its first disc.
std::string excited_chain_json(int discs) {
  std::string excitations = R"(, "excitations": [)";
  for (int q = 1; q <= 12; ++q)
    excitations +=
        fmt::format(R"({}{{"disc": "d0", "order": {}, "amplitude": 100}})", q > 1 ? "," : "", q);
  return torsim::bench::chain_json(discs, excitations + "]");
}

void print_counts(const char* what, double seconds, const engine::SolverStatistics& s) {
  const integrators::IntegratorStatistics& c = s.counts;
  fmt::print("  {:<44} {:>9.4f} s {:>9} steps {:>9} RHS {:>7} Jac  ({}, {:.2f} µs/step)\n", what,
             seconds, c.steps, c.rhs_evaluations, c.jacobian_evaluations, s.linear_solver,
             1e6 * seconds / static_cast<double>(std::max(1L, c.steps)));
}

double deviation(const models::Model& model, const engine::SimulateResult& r) {
  const engine::ForcedResult fd = engine::run_forced(model, {r.speed});
  double worst = 0;
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const double f = fd.shafts[i].vibratory_torque[0];
    worst = std::max(worst, std::abs(r.shafts[i].vibratory_torque / f - 1.0));
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const std::string exe = TORSIM_EXE;
  const std::string shared = std::string(TORSIM_SOURCE_DIR) + "/bench/models/";
  const std::string genset = shared + "genset6.json", line = shared + "shaftline80.json";

  fmt::print("whole process, median of {} ({}):\n", repetitions, exe);
  fmt::print("  {:<44} {:>9.4f} s\n", "/bin/true", spawn_median({"/bin/true"}, repetitions));
  const double g = spawn_median({exe, "simulate", genset, "--speed-rpm", "1500", "--duration", "20",
                                 "--excitation-angle", "prescribed", "--json"},
                                repetitions);
  fmt::print("  {:<44} {:>9.4f} s   (goal 0.3 s)\n", "genset6 simulate 20 s at 1500 rpm", g);
  const double l = spawn_median({exe, "simulate", line, "--speed-rpm", "1500", "--duration", "2",
                                 "--excitation-angle", "prescribed", "--json"},
                                repetitions);
  fmt::print("  {:<44} {:>9.4f} s   (goal 0.1 s)\n", "shaftline80 simulate 2 s at 1500 rpm", l);
  const double u = spawn_median(
      {exe, "runup", genset, "--from", "300", "--to", "1800", "--rate", "75", "--json"},
      repetitions);
  fmt::print("  {:<44} {:>9.4f} s\n", "genset6 runup 300 → 1800 rpm at 75 rpm/s", u);

  fmt::print("\nin process (median of {}), counts and deviation from the frequency domain:\n",
             repetitions);
  for (const auto& [file, duration] : {std::pair{genset, 20.0}, std::pair{line, 2.0}}) {
    const models::Model model = models::build_model(models::load_scenario(file));
    engine::SimulateOptions o;
    o.speed = units::rpm_to_rad_per_s(1500);
    o.duration = duration;
    o.time_domain.excitation_angle = engine::ExcitationAngle::kPrescribed;
    engine::SimulateResult r;
    const double t = time_median([&] { r = engine::run_simulate(model, o); }, repetitions);
    print_counts(fmt::format("{} {:g} s", model.name, duration).c_str(), t, r.solver);
    fmt::print("  {:<44} {:>9.2e}   (goal 1e-3)\n", "  max deviation of the half-ranges",
               deviation(model, r));
  }
  {
    const models::Model model = models::build_model(models::load_scenario(genset));
    engine::RunupOptions o;
    o.from = units::rpm_to_rad_per_s(300);
    o.to = units::rpm_to_rad_per_s(1800);
    o.rate = units::rpm_to_rad_per_s(75);
    engine::RunupResult r;
    const double t = time_median([&] { r = engine::run_runup(model, o); }, repetitions);
    print_counts("genset6 runup 300 → 1800 rpm", t, r.solver);
  }

  fmt::print("\ncost against size: chains, 0.5 s at 600 rpm (median of {}):\n", repetitions);
  for (const int n : {10, 100, 1000}) {
    const models::Model model =
        models::build_model(models::parse_scenario(excited_chain_json(n), "chain.json"));
    for (const engine::TimeSolver solver :
         {engine::TimeSolver::kStructured, engine::TimeSolver::kBand, engine::TimeSolver::kDense}) {
      if (solver == engine::TimeSolver::kDense && n > 100) continue;
      engine::SimulateOptions o;
      o.speed = units::rpm_to_rad_per_s(600);
      o.duration = 0.5;
      o.time_domain.solver = solver;
      o.time_domain.excitation_angle = engine::ExcitationAngle::kPrescribed;
      engine::SimulateResult r;
      const int reps = n >= 1000 ? std::min(repetitions, 3) : repetitions;
      const double t = time_median([&] { r = engine::run_simulate(model, o); }, reps);
      print_counts(fmt::format("chain {} discs", n).c_str(), t, r.solver);
    }
  }
  return 0;
}
