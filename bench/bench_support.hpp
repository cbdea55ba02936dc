#pragma once
/// \file
/// Shared helpers of the benchmark programs: medians and timing whole processes.

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

extern char** environ;

namespace torsim::bench {

using Clock = std::chrono::steady_clock;

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Wall time [s] of one run of args (args[0] an absolute path), stdout to /dev/null; exits the
/// benchmark when the program cannot start or fails.
inline double spawn_once(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", 01 /* O_WRONLY */, 0);
  const auto start = Clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "benchmark: cannot start %s\n", argv[0]);
    std::exit(1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const double t = std::chrono::duration<double>(Clock::now() - start).count();
  posix_spawn_file_actions_destroy(&actions);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "benchmark: %s failed\n", argv[0]);
    std::exit(1);
  }
  return t;
}

/// Median and minimum wall time [s] of `repetitions` runs.
inline std::pair<double, double> spawn_stats(const std::vector<std::string>& args,
                                             int repetitions) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) t.push_back(spawn_once(args));
  return {median(t), *std::min_element(t.begin(), t.end())};
}

/// Scenario text of a free-free chain of `discs` unit inertias on springs k = 1e6 N·m/rad with
/// relative damping 20 N·m·s/rad; `extra` (e.g. `, "excitations": [...]`) goes before the end.
inline std::string chain_json(int discs, const std::string& extra = "") {
  std::string s = R"({"torsim": 1, "name": "chain", "discs": [)";
  for (int i = 0; i < discs; ++i)
    s += fmt::format(R"({}{{"id": "d{}", "inertia": 1.0}})", i ? "," : "", i);
  s += R"(], "shafts": [)";
  for (int i = 0; i + 1 < discs; ++i) {
    s += fmt::format(
        R"({}{{"id": "s{}", "from": "d{}", "to": "d{}", "stiffness": 1e6, "damping": 20}})",
        i ? "," : "", i, i, i + 1);
  }
  return s + "]" + extra + "}";
}

}  // namespace torsim::bench
