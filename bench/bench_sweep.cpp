/// \file
/// Benchmark of `torsim sweep`: not a test, run by hand with
/// `build/release/bench/bench_sweep [repetitions] [genset6 cases] [shaftline80 cases]`.
///
/// For bench/models/genset6.json and shaftline80.json a grid sweep of the flexible coupling's
/// stiffness (factors 0.8 … 1.2) is written to a temporary directory and run as whole processes:
/// `torsim sweep --threads 1` and `--threads 2`, and (when built with MPI) `mpirun -np 1` and
/// `-np 2`, each `repetitions` times into a fresh output directory (no resume). Reported: median
/// wall time, CPU time per case (user + system, ranks included), cases per second and the scaling
/// efficiency (cases/s on 2) / (2 · cases/s on 1). The outputs of every configuration are compared
/// byte for byte with --threads 1. Medians, because the machine is shared and noisy.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bench/bench_support.hpp"

using torsim::bench::median;

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The files of an output directory but the checkpoint and gnuplot's log.
std::map<std::string, std::string> outputs(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "sweep.checkpoint" && name != "gnuplot.log") files[name] = slurp(e.path());
  }
  return files;
}

/// A sweep of `cases` stiffnesses of the scenario's flexible coupling (or its first shaft).
fs::path write_sweep(const fs::path& dir, const std::string& scenario, int cases) {
  const nlohmann::json sc = nlohmann::json::parse(slurp(scenario));
  std::size_t shaft = 0;
  for (std::size_t i = 0; i < sc["shafts"].size(); ++i) {
    if (sc["shafts"][i]["id"].get<std::string>().find("coupling") != std::string::npos &&
        sc["shafts"][i].contains("stiffness"))
      shaft = i;
  }
  nlohmann::json s;
  s["torsim_sweep"] = 1;
  s["name"] = "bench";
  s["scenario"] = scenario;
  s["variations"] = {{{"pointer", fmt::format("/shafts/{}/stiffness", shaft)},
                      {"factor_range", {{"from", 0.8}, {"to", 1.2}, {"count", cases}}}}};
  const fs::path p = dir / (fs::path(scenario).stem().string() + "_sweep.json");
  std::ofstream(p) << s.dump(1);
  return p;
}

/// Wall time and CPU time (user + system of the process and the children it waited for,
/// e.g. mpirun's ranks) [s] of one run; exits the benchmark when the program fails.
std::pair<double, double> spawn_timed(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", 01 /* O_WRONLY */, 0);
  const auto start = torsim::bench::Clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "benchmark: cannot start %s\n", argv[0]);
    std::exit(1);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  const double wall = std::chrono::duration<double>(torsim::bench::Clock::now() - start).count();
  posix_spawn_file_actions_destroy(&actions);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "benchmark: %s failed\n", argv[0]);
    std::exit(1);
  }
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return {wall, seconds(usage.ru_utime) + seconds(usage.ru_stime)};
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const std::map<std::string, int> case_counts = {
      {"genset6", argc > 2 ? std::atoi(argv[2]) : 48},
      {"shaftline80", argc > 3 ? std::atoi(argv[3]) : 16}};
  const std::string exe = TORSIM_EXE;
  const std::string bench = std::string(TORSIM_SOURCE_DIR) + "/bench/models/";
  const fs::path tmp =
      fs::temp_directory_path() / ("torsim_bench_sweep_" + std::to_string(getpid()));
  fs::create_directories(tmp);

  fmt::print("torsim sweep benchmark: medians of {} runs (2 shared cores, noisy)\n\n", repetitions);
  fmt::print("{:<12} {:>6} {:<16} {:>10} {:>10} {:>11} {:>14} {:>10}\n", "scenario", "cases",
             "configuration", "median s", "min s", "cases/s", "CPU ms/case", "same files");
  for (const auto& [name, cases] : case_counts) {
    const fs::path sweep = write_sweep(tmp, bench + name + ".json", cases);
    struct Config {
      std::string label;
      std::vector<std::string> prefix;
      std::vector<std::string> suffix;
      int workers;
    };
    std::vector<Config> configs = {{"threads 1", {}, {"--threads", "1"}, 1},
                                   {"threads 2", {}, {"--threads", "2"}, 2}};
#ifdef TORSIM_MPIEXEC
    std::vector<std::string> mpi = {TORSIM_MPIEXEC, "--oversubscribe"};
    if (geteuid() == 0) mpi.push_back("--allow-run-as-root");
    for (int np : {1, 2}) {
      std::vector<std::string> p = mpi;
      p.push_back("-np");
      p.push_back(std::to_string(np));
      configs.push_back({fmt::format("mpirun -np {}", np), p, {}, np});
    }
#endif
    // Round robin over the configurations, so that a change of the machine's load affects
    // all of them alike.
    std::vector<std::vector<double>> wall(configs.size()), cpu(configs.size());
    for (int r = 0; r < repetitions; ++r) {
      for (std::size_t k = 0; k < configs.size(); ++k) {
        const fs::path out = tmp / (name + "_" + std::to_string(k));
        fs::remove_all(out);
        std::vector<std::string> args = configs[k].prefix;
        for (const std::string& a : {exe, std::string("sweep"), sweep.string(),
                                     std::string("--out"), out.string(), std::string("--no-plots")})
          args.push_back(a);
        for (const std::string& a : configs[k].suffix) args.push_back(a);
        const auto [w, c] = spawn_timed(args);
        wall[k].push_back(w);
        cpu[k].push_back(c);
      }
    }
    std::map<int, double> rate_by_workers_threads, rate_by_workers_mpi;
    const auto reference = outputs(tmp / (name + "_0"));
    for (std::size_t k = 0; k < configs.size(); ++k) {
      const Config& c = configs[k];
      const double m = median(wall[k]);
      const double rate = cases / m;
      (c.prefix.empty() ? rate_by_workers_threads : rate_by_workers_mpi)[c.workers] = rate;
      fmt::print("{:<12} {:>6} {:<16} {:>10.3f} {:>10.3f} {:>11.2f} {:>14.1f} {:>10}\n", name,
                 cases, c.label, m, *std::min_element(wall[k].begin(), wall[k].end()), rate,
                 1e3 * median(cpu[k]) / cases,
                 outputs(tmp / (name + "_" + std::to_string(k))) == reference ? "yes" : "NO");
    }
    fmt::print("{:<12} scaling efficiency 2 threads: {:.2f}", name,
               rate_by_workers_threads[2] / (2 * rate_by_workers_threads[1]));
    if (rate_by_workers_mpi.count(2)) {
      fmt::print(", 2 ranks: {:.2f} (vs 1 rank), 2 ranks vs 1 thread: {:.2f}",
                 rate_by_workers_mpi[2] / (2 * rate_by_workers_mpi[1]),
                 rate_by_workers_mpi[2] / (2 * rate_by_workers_threads[1]));
    }
    fmt::print("\n\n");
  }
  fs::remove_all(tmp);
  return 0;
}
