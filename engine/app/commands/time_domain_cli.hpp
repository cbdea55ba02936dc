#pragma once
/// \file
/// What simulate and runup (engine/app/commands/simulate.cpp, runup.cpp) share: the
/// time-domain options, the streamed --csv file and the solver statistics of the text output.

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "engine/analysis/time/time_domain.hpp"
#include "models/core/errors.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace CLI {
class App;
}

namespace torsim::engine {

/// Where the fields of an analysis's options came from on the command line, so that a problem
/// with a field (OptionProblem: validate(), or an OptionError found during the run) is reported
/// as the InputError of its flag, or of the scenario key its value was taken from; the fields
/// named in the problem's texts are named by their flags.
class OptionFlags {
 public:
  /// `field` (as validate() names it, e.g. "time_domain.solver") set by `flag`.
  void flag(const std::string& field, const std::string& flag) {
    from(field, {"command line", flag}, flag);
  }
  /// `field` taken from `source`, named by `flag` in the texts.
  void from(const std::string& field, OptionSource source, const std::string& flag) {
    sources_[field] = std::move(source);
    flags_[field] = flag;
  }
  /// Throws the InputError of `problem` (a field of `options`, e.g. "SimulateOptions"); the
  /// OptionError itself for a field without a source. Nothing without a problem.
  void check(const std::optional<OptionProblem>& problem, const std::string& options) const {
    if (!problem) return;
    if (std::optional<InputError> e = error(*problem, options)) throw *e;
    throw OptionError(options, *problem);
  }
  /// Runs `analysis`; an OptionError it throws (a field of its options, or of their
  /// TimeDomainOptions as "time_domain.…") comes out as check() reports it.
  template <class F>
  auto run(F&& analysis) const -> decltype(analysis()) {
    try {
      return analysis();
    } catch (const OptionError& e) {
      const std::optional<InputError> mapped =
          e.options() == "TimeDomainOptions"
              ? error(nested_option_problem("time_domain", e.problem()), e.options())
              : error(e.problem(), e.options());
      if (mapped) throw *mapped;
      throw;
    }
  }

 private:
  /// The InputError of `problem` at its field's source; nullopt for a field without one.
  std::optional<InputError> error(const OptionProblem& problem, const std::string& options) const;

  std::map<std::string, OptionSource> sources_;
  std::map<std::string, std::string> flags_;
};

/// Time-domain options shared by simulate and runup.
struct TimeDomainCli {
  double rtol = 5e-6;
  std::string solver = "auto";
  std::string angle = "actual";
  double hysteretic_hz = 0;
  bool from_rest = false;
  int max_order = 0;   // 0: the default of TimeDomainOptions::max_order
  long max_steps = 0;  // 0: analyses.time_domain_max_steps, else TimeDomainOptions' default
  std::string stald = "auto";
  std::string fe_reduction;    // empty: analyses.fe_reduction
  double fe_cutoff_ratio = 0;  // 0: analyses.fe_cutoff_ratio

  void add(CLI::App* sub);
  /// The flags over the study's analyses (and what the analyses take from the study,
  /// engine/jobs/study_options.hpp).
  engine::TimeDomainOptions options(const models::Study& study) const;
  /// The flags (or scenario keys) of options(study)'s fields, as "time_domain.…".
  void add_flags(OptionFlags& flags, const models::Study& study) const;
  /// --from-rest, else the scenario's "initial", else the frequency-domain steady state.
  engine::InitialState initial(const models::Model& model) const {
    return from_rest       ? engine::InitialState::kRest
           : model.initial ? engine::InitialState::kScenario
                           : engine::InitialState::kSteadyState;
  }
};

/// A --csv file of simulate or runup: streamed to PATH.tmp, renamed to PATH when the command
/// finishes (never a half-written file under its name). When the command stops
/// early (a signal, a numerical failure), what was written is kept as PATH.incomplete.
class StreamedFile {
 public:
  explicit StreamedFile(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove(incomplete(), ec);  // of an earlier run
  }
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  ~StreamedFile() {
    std::error_code ec;
    if (!path_.empty() && !done_) {
      out_.close();
      std::filesystem::rename(temporary(), incomplete(), ec);
    }
  }
  /// The sink the analysis writes into (the temporary file, opened now); nullptr without --csv.
  /// \throws InputError (--csv) when the file cannot be opened.
  std::ostream* open() {
    if (path_.empty()) return nullptr;
    out_.open(temporary());
    if (!out_) throw InputError("command line", "--csv", "a writable file", path_);
    return &out_;
  }
  /// Where an interrupted run leaves what it wrote.
  std::string incomplete() const { return path_ + ".incomplete"; }
  /// Closes the temporary file and puts it in place.
  /// \throws InputError when writing or renaming failed.
  void commit() {
    done_ = true;
    if (path_.empty()) return;
    out_.close();
    if (!out_) throw InputError(path_, "", "a writable output file (--csv)", "a failed write");
    std::error_code ec;
    std::filesystem::rename(temporary(), path_, ec);
    if (ec) throw InputError(path_, "", "a writable output file (--csv)", ec.message());
  }

 private:
  std::string temporary() const { return path_ + ".tmp"; }

  std::string path_;
  std::ofstream out_;
  bool done_ = false;
};

/// The solver statistics after the text output of simulate and runup.
void print_solver(const engine::SolverStatistics& s);

}  // namespace torsim::engine
