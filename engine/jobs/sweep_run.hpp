#pragma once
/// \file
/// `torsim sweep SWEEP.json --out DIR` (docs/sweep.md): every case of a SweepPlan runs the forced
/// scan over the operating range and the assessment against `limits`, in parallel on a thread
/// pool (each case's scan then on one thread) or across MPI ranks (engine/jobs/sweep_mpi.hpp).
/// Results are merged in case order, so the files do not depend on threads, ranks or the order
/// in which cases finished. A checkpoint (DIR/sweep.checkpoint) gets one record per finished
/// case, flushed at once; a sweep started again with the same arguments computes only the cases
/// that are missing.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "models/input/sweep_plan.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

/// What a case keeps of its assessment: one check.
struct CaseCheck {
  std::string kind;
  std::string element;
  double worst_ratio =
      0;  ///< actual/allowable (+∞ possible), engine/assessment/assessment.hpp Check.
  double at_speed = 0;  ///< [rad/s]; NaN when the check has no speed.
  bool pass = true;
};

/// The result of one case: its checks and the curves the envelopes are made of.
struct CaseResult {
  std::size_t index = 0;
  std::vector<CaseCheck> checks;
  std::vector<std::vector<double>> torque;  ///< per model shaft, per speed: vibratory [N·m].
  std::vector<std::vector<double>> stress;  ///< per SweepLayout::stress_shafts, per speed [Pa].
  bool pass() const;
  double worst_ratio() const;  ///< max over the checks (0 without checks).
};

/// Exact binary form (IEEE doubles as their bits) for the checkpoint and MPI messages.
std::string serialize_case(const CaseResult& r);
/// \returns false when `bytes` is not a whole record.
bool deserialize_case(const std::string& bytes, CaseResult& r);

/// What is the same in every case: speeds, shafts and which of them have a stress.
struct SweepLayout {
  std::vector<double> speeds;  ///< [rad/s]
  double rated_speed = 0;      ///< [rad/s]
  std::vector<std::string> shafts;
  /// Shafts with a nominal stress: those with limits (limits.shafts.<id>) and a diameter_mm or
  /// sections, then the other shafts with sections.
  std::vector<std::size_t> stress_shafts;
  /// Per stress shaft with limits, the section whose stress the sweep shows (sweep_section());
  /// for the other shafts section −2: the shaft's largest stress (ShaftResponse::stress).
  std::vector<StressSection> stress_section;
};

/// The section of a limited shaft whose stress a sweep shows: the limit's diameter_mm, else the
/// section of the largest stress per unit torque relative to its limit (M68: smallest W_p·C_D,
/// an allowable stress: smallest W_p). It is the governing section whenever all sections carry
/// the same torque (every lumped shaft); the checks of each case cover every section anyway.
StressSection sweep_section(const models::Model& model, int shaft, const models::ShaftLimit& limit);
/// The layout of the sweep's outputs from its base case (the model and its study: speed grid,
/// rated speed, shaft limits).
SweepLayout sweep_layout(const SweepCaseModel& base);

/// Runs one case: load, forced scan on one thread (engine/analysis/frequency/analyses.hpp
/// run_forced, threads = 1), mean torques, assessment (as engine/jobs/run_job.cpp does). \throws
/// NumericalError naming the case; InputError as the assessment.
CaseResult compute_case(const SweepPlan& plan, const SweepLayout& layout, std::size_t index);

/// Writes the files of a finished sweep into `dir` and returns their names (notes: e.g. why
/// plots are missing). The caller gives it (engine/output/sweep_report.hpp write_sweep_outputs):
/// jobs/ computes, output/ writes.
using SweepWriter = std::function<std::vector<std::string>(
    const SweepPlan& plan, const SweepLayout& layout, const std::vector<CaseResult>& cases,
    const std::string& dir, bool plots, std::vector<std::string>& notes)>;

struct SweepOptions {
  std::string out_dir;
  SweepWriter write_outputs;  ///< required: the files of the finished sweep.
  int threads = 0;            ///< cases in parallel; 0: all cores.
  bool fresh = false;         ///< discard a checkpoint of another sweep instead of refusing it.
  bool plots = true;          ///< draw the envelopes with gnuplot.
  /// After each case computed here: the cases finished (the checkpoint's included) and the
  /// total. Called from the worker threads, possibly at the same time. Empty: none.
  std::function<void(std::size_t finished, std::size_t total)> progress;
  /// Test hook: stop (as on SIGINT) once this many cases have been computed in this run; 0: no.
  std::size_t stop_after = 0;
};

/// What the run did (for the command's output; not in the files, which must not depend on it).
struct SweepRunInfo {
  std::size_t cases = 0;
  std::size_t resumed = 0;   ///< taken from the checkpoint.
  std::size_t computed = 0;  ///< computed in this run (all ranks).
  std::size_t failing = 0;   ///< cases with a failed check.
  std::vector<std::string> files;
  std::vector<std::string> notes;
};

/// The finished cases of a sweep and its checkpoint file (thread-safe).
class SweepStore {
 public:
  /// Opens DIR/sweep.checkpoint: reads the records of the same sweep (a truncated last record
  /// is dropped), refuses one of another sweep unless `fresh`. \throws InputError.
  SweepStore(const SweepPlan& plan, const std::string& out_dir, bool fresh);
  ~SweepStore();
  SweepStore(const SweepStore&) = delete;
  SweepStore& operator=(const SweepStore&) = delete;

  bool done(std::size_t index) const;
  /// Keeps the result and appends it to the checkpoint (flushed).
  void add(CaseResult r);
  /// Same, from serialize_case bytes (MPI).
  void add_serialized(std::size_t index, const std::string& bytes);
  std::size_t resumed() const { return resumed_; }
  std::size_t finished() const;
  const std::vector<std::optional<CaseResult>>& results() const { return results_; }
  std::vector<std::string> notes;

 private:
  void append(std::size_t index, const std::string& bytes);
  mutable std::mutex mutex_;
  std::vector<std::optional<CaseResult>> results_;
  std::size_t resumed_ = 0;
  std::FILE* file_ = nullptr;
};

/// The next case to compute, in case order, skipping finished ones; stops on a signal, a
/// failure or the test hook (thread-safe).
class CaseDispenser {
 public:
  CaseDispenser(const SweepStore& store, std::size_t cases, std::size_t stop_after);
  /// The next index, or nullopt when there is none or the sweep is stopping.
  std::optional<std::size_t> next();
  /// A case finished (counts toward stop_after).
  void finished();
  /// A case failed: remembers the failure of the lowest case index and stops; `input`: bad
  /// input (exit 2), else a numerical failure (exit 3).
  void fail(std::size_t index, bool input, const std::string& what);
  bool failed() const;
  bool failure_is_input() const;
  std::string failure() const;
  std::size_t computed() const;
  bool stopped_by_hook() const;

 private:
  mutable std::mutex mutex_;
  const SweepStore& store_;
  std::size_t cases_;
  std::size_t next_ = 0;
  std::size_t stop_after_;
  std::size_t computed_ = 0;
  std::optional<std::size_t> failed_index_;
  bool failure_input_ = false;
  std::string failure_;
};

/// One worker: computes the dispenser's cases into the store until it has none; a failure is
/// kept with its case by the dispenser (reported by finish_sweep, STYLE.md 9); after each case
/// SweepOptions::progress. Several workers may share the store and the dispenser.
void compute_cases(const SweepPlan& plan, const SweepLayout& layout, SweepStore& store,
                   CaseDispenser& dispenser, const SweepOptions& options);

/// Prepares DIR (created; an earlier sweep.json removed).
void prepare_sweep_dir(const std::string& out_dir);

/// After the cases: on a failure writes sweep.json with "complete": false and throws
/// NumericalError; on a signal or the test hook the same and throws Interrupted; otherwise
/// writes every output file (sweep.json last, "complete": true).
SweepRunInfo finish_sweep(const SweepPlan& plan, const SweepLayout& layout, const SweepStore& store,
                          const CaseDispenser& dispenser, const SweepOptions& options);

/// The whole sweep on this machine: validate, run the missing cases on `threads` threads,
/// write the files. \throws InputError, NumericalError, Interrupted.
SweepRunInfo run_sweep(const SweepPlan& plan, const SweepOptions& options);

}  // namespace torsim::engine
