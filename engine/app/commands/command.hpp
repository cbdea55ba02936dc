#pragma once
/// \file
/// What the commands (engine/app/commands/, one file each) share with the command line
/// (engine/app/cli.cpp, docs/cli.md): the exit codes, the interface of a command on a scenario
/// file and what it runs on. cli.cpp declares each command's subcommand with the scenario
/// argument and --json, the command adds its own options; after parsing, cli.cpp loads the
/// scenario, prints the input's warnings and runs the command that was invoked.

#include <memory>
#include <string>
#include <vector>

#include "models/model.hpp"
#include "models/study.hpp"

namespace CLI {
class App;
}

namespace torsim::engine {

inline constexpr int kExitOk = 0;
inline constexpr int kExitLimitExceeded = 1;  ///< with --strict (the assessment)
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNumerical = 3;

/// A speed option as given on the command line [rpm; 0 when not given], checked against the
/// scenario for a unit slip (models::speed_warning) before the command runs.
struct SpeedOption {
  const char* option;
  double rpm;
};

/// What a command on a scenario runs on: the model and the study of the scenario.
struct CommandInput {
  const models::Model& model;
  const models::Study& study;
  /// The input's warnings (plausibility and speed options), on stderr already.
  const std::vector<std::string>& warnings;
  bool json;  ///< --json: machine-readable result on stdout, nothing else
};

/// A command on a scenario file (every command but sweep). Its options are its members.
class ScenarioCommand {
 public:
  virtual ~ScenarioCommand() = default;
  virtual const char* name() const = 0;
  /// One line for `torsim --help`.
  virtual const char* description() const = 0;
  /// Adds the command's own options to its subcommand (after the scenario and --json).
  virtual void add_options(CLI::App& sub) = 0;
  /// The speed options given (docs/cli.md: warnings for a unit slip).
  virtual std::vector<SpeedOption> speed_options() const { return {}; }
  /// Runs the command on the loaded model; returns the exit code. Input and numerical errors
  /// are thrown (STYLE.md 9).
  virtual int run(const CommandInput& input) const = 0;
};

// One per file of engine/app/commands/, in the order of `torsim --help`.
std::unique_ptr<ScenarioCommand> make_check_command();
std::unique_ptr<ScenarioCommand> make_modes_command();
std::unique_ptr<ScenarioCommand> make_excitation_command();
std::unique_ptr<ScenarioCommand> make_forced_command();
std::unique_ptr<ScenarioCommand> make_campbell_command();
std::unique_ptr<ScenarioCommand> make_simulate_command();
std::unique_ptr<ScenarioCommand> make_runup_command();
std::unique_ptr<ScenarioCommand> make_run_command();

/// `torsim sweep` (engine/app/commands/sweep.cpp): a sweep file instead of a scenario.
class SweepCommand {
 public:
  static constexpr const char* kName = "sweep";
  static constexpr const char* kDescription =
      "parameter sweep of a scenario: cases, worst cases, tolerance envelopes, report";
  void add_options(CLI::App& sub);
  /// Runs the sweep (under mpirun: replaces the process by torsim-mpi first when this is not
  /// it, with the same `argv`); returns the exit code.
  int run(char** argv) const;

 private:
  std::string sweep_path_;
  bool json_ = false;
  std::string out_dir_;
  int threads_ = 0;
  bool fresh_ = false;
  bool strict_ = false;
  bool no_plots_ = false;
};

/// `torsim import` (engine/app/commands/import.cpp): a mass-elastic table (CSV) into a chain
/// scenario (docs/import.md).
class ImportCommand {
 public:
  static constexpr const char* kName = "import";
  static constexpr const char* kDescription =
      "mass-elastic table (CSV, one row per station) into a chain scenario file";
  void add_options(CLI::App& sub);
  /// Reads the table, checks the scenario it makes (load and build) and writes it; returns the
  /// exit code. Input errors are thrown (STYLE.md 9); nothing is written then.
  int run() const;

 private:
  std::string table_path_;
  std::string out_path_;
  std::string name_;
  bool force_ = false;
  bool json_ = false;
};

}  // namespace torsim::engine
