/// libFuzzer target: any byte string as a torsim command line. The input is split on
/// NUL bytes into argv[1..] and given to the command's entry point, engine::run_cli, exactly as
/// main() does. Allowed outcomes: an exit code, InputError (exit 2), NumericalError (exit 3) and
/// Interrupted (exit 130, see the budget below); anything else (another exception, a crash, a
/// hang, a leak, undefined behaviour) is a finding. Built and run by cmake/fuzz.sh (clang,
/// -fsanitize=fuzzer,address,undefined; -close_fd_mask=3 sends the command's stdout and stderr to
/// /dev/null and keeps libFuzzer's and the sanitizers' reports).
///
/// Files stay in a private temporary directory, the working directory of the run: it holds the
/// scenarios the command lines name (small models, written at start-up: m.json with an engine,
/// g.json with a generic excitation, bad.json malformed), and whatever a command writes there is
/// removed after each input. Command lines with an argument containing '/' or ".." are not run,
/// so that nothing is read or written elsewhere (a path like /dev/zero or --out .. would leave
/// the directory).
///
/// Work budget: a valid command line may ask for any amount of work (a run-up at 1e-6 rpm/s).
/// A watchdog raises the interrupt flag (as SIGTERM would) after kBudget; `run` and `runup` stop
/// at their next check with Interrupted, the documented outcome of a signal. `simulate` has no
/// interruption point (engine/analysis/time/simulate.cpp), so command lines giving it
/// --duration,
/// --max-cycles, --cycle-tolerance or --rtol are not run; `forced --speeds` is bounded by the
/// command itself (at most 1e6 speeds).

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "engine/app/cli.hpp"
#include "engine/jobs/interrupt.hpp"
#include "models/core/errors.hpp"

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxArgs = 24;
constexpr std::size_t kMaxArgBytes = 200;
constexpr auto kBudget = std::chrono::milliseconds(1500);

// A two-throw engine (the example of docs/scenario-format.md) with an operating range, limits
// and a damped coupling: every command has something to do.
constexpr const char* kEngineScenario = R"({
  "torsim": 1,
  "name": "fuzz engine",
  "discs": [ { "id": "cyl1", "damping": 5 }, { "id": "cyl2", "damping": 5 },
             { "id": "fw", "inertia": 5 }, { "id": "load", "inertia": 8, "damping": 20 } ],
  "shafts": [
    { "id": "t1", "from": "cyl1", "to": "cyl2",
      "crank_throw": { "formula": "carter", "journal_diameter_mm": 150, "journal_length_mm": 90,
                       "pin_diameter_mm": 130, "pin_length_mm": 80, "web_thickness_mm": 40,
                       "web_width_mm": 220, "crank_radius_mm": 105 } },
    { "id": "t2", "from": "cyl2", "to": "fw", "stiffness": 9.0e6 },
    { "id": "c", "from": "fw", "to": "load", "stiffness": 2.0e5, "loss_factor": 0.1 }
  ],
  "engine": {
    "throws": ["cyl1", "cyl2"], "firing_angles_deg": [0, 360],
    "bore_mm": 170, "stroke_mm": 210, "conrod_length_mm": 420,
    "reciprocating_mass": 8.5, "crank_inertia": 0.6, "rotating_mass": 12,
    "tangential_harmonics": [ { "order": 1, "amplitude_bar": 2 }, { "order": 0.5, "amplitude_bar": 1 } ]
  },
  "operating": { "speed_min_rpm": 800, "speed_max_rpm": 1000, "rated_speed_rpm": 900 },
  "limits": { "shafts": { "c": { "vibratory_torque_nm": 5000 } } },
  "analyses": { "speed_step_rpm": 20 }
})";

// Two discs on a damped shaft, driven by a generic harmonic: no engine, no limits.
constexpr const char* kGenericScenario = R"({
  "torsim": 1, "name": "fuzz generic",
  "discs": [ { "id": "a", "inertia": 1, "damping": 2 }, { "id": "b", "inertia": 2 } ],
  "shafts": [ { "id": "s", "from": "a", "to": "b", "stiffness": 1e5, "damping": 10 } ],
  "excitations": [ { "disc": "a", "order": 2, "amplitude": 100 } ],
  "operating": { "speed_min_rpm": 300, "speed_max_rpm": 600, "rated_speed_rpm": 500 },
  "analyses": { "speed_step_rpm": 10 }
})";

constexpr const char* kBadScenario = R"({"torsim": 1, "name": "bad", "discs": [{"id": "a"}])";

std::set<std::string> g_seed_files;

/// Raises the interrupt flag kBudget after arm() unless disarm() came first.
class Watchdog {
 public:
  Watchdog() : thread_([this] { loop(); }) {}
  void arm() {
    std::lock_guard lock(mutex_);
    armed_ = true;
    deadline_ = std::chrono::steady_clock::now() + kBudget;
    cv_.notify_one();
  }
  void disarm() {
    std::lock_guard lock(mutex_);
    armed_ = false;
    cv_.notify_one();
  }

 private:
  [[noreturn]] void loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
      if (!armed_) {
        cv_.wait(lock);
      } else if (cv_.wait_until(lock, deadline_) == std::cv_status::timeout && armed_) {
        torsim::engine::set_interrupt_signal_for_testing(SIGTERM);
        armed_ = false;
      }
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  bool armed_ = false;
  std::chrono::steady_clock::time_point deadline_;
  std::thread thread_;  // last: starts after the members it uses (runs until exit)
};

Watchdog* g_watchdog = nullptr;

bool confined(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a.find('/') != std::string::npos || a.find("..") != std::string::npos) return false;
  }
  return true;
}

bool bounded_work(const std::vector<std::string>& args) {
  bool simulate = false, unbounded = false;
  for (const std::string& a : args) {
    if (a == "simulate") simulate = true;
    for (const char* option : {"--duration", "--max-cycles", "--cycle-tolerance", "--rtol"}) {
      if (a.rfind(option, 0) == 0) unbounded = true;
    }
  }
  return !(simulate && unbounded);
}

void remove_outputs() {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(".", ec)) {
    if (g_seed_files.count(e.path().filename().string()) == 0) fs::remove_all(e.path(), ec);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  char dir[] = "/tmp/torsim_fuzz_cli_XXXXXX";
  if (mkdtemp(dir) == nullptr || chdir(dir) != 0) std::abort();
  const std::pair<const char*, const char*> files[] = {
      {"m.json", kEngineScenario}, {"g.json", kGenericScenario}, {"bad.json", kBadScenario}};
  for (const auto& [name, text] : files) {
    std::ofstream(name) << text;
    g_seed_files.insert(name);
  }
  g_watchdog = new Watchdog;  // lives until the process ends
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args = {"torsim"};
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  if (size > 0) args.push_back(current);
  if (args.size() > kMaxArgs + 1) return -1;  // not added to the corpus
  for (const std::string& a : args) {
    if (a.size() > kMaxArgBytes) return -1;
  }
  if (!confined(args) || !bounded_work(args)) return -1;

  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // run_cli installs SIGINT/SIGTERM handlers for run and runup: put libFuzzer's back afterwards.
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, nullptr, &old_int);
  sigaction(SIGTERM, nullptr, &old_term);
  torsim::engine::set_interrupt_signal_for_testing(0);
  g_watchdog->arm();
  try {
    (void)torsim::engine::run_cli(static_cast<int>(args.size()), argv.data());
  } catch (const torsim::InputError&) {
    // exit 2
  } catch (const torsim::NumericalError&) {
    // exit 3
  } catch (const torsim::engine::Interrupted&) {
    // exit 130: the watchdog's budget
  }
  g_watchdog->disarm();
  torsim::engine::set_interrupt_signal_for_testing(0);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  remove_outputs();
  return 0;  // anything else propagates and libFuzzer reports it
}
