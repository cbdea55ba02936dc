#pragma once
/// \file
/// `torsim run SCENARIO --out DIR`, the main job (docs/run.md "run"; docs/run.md): modes,
/// Campbell and forced scan over the passage range (with the misfire cases when asked), steady
/// state at rated speed in the time domain, run-up over the passage range, assessment against
/// `limits` (continuous limits over the continuous range, docs/assessment.md);
/// writes results.json, a CSV file per curve and report.html (self-contained, gnuplot SVGs).
///
/// Every file is written under a temporary name and renamed when complete; results.json is
/// written last, so a results.json in DIR always belongs to a finished run.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/assessment/assessment.hpp"
#include "engine/assessment/passage.hpp"
#include "engine/assessment/verdict.hpp"
#include "engine/jobs/transient_cases.hpp"
#include "models/core/atomic_file.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace torsim::engine {

struct RunJobOptions {
  std::string out_dir;      ///< named in messages; the sink writes there.
  bool time_domain = true;  ///< simulate at rated speed and run up over the passage range.
  /// Run-up rate [rad/s²]; 0: the passage range in 20 s ((max − min)/20 s), a typical test-bed
  /// ramp.
  double runup_rate = 0;
  bool misfire_cases = false;  ///< forced scan with each cylinder misfiring in turn.
  bool plots = true;           ///< draw the report's plots with gnuplot.
  int threads = 0;             ///< of the forced scans (ForcedOptions::threads); 0: all cores.
  /// Warnings about the input (models::plausibility_warnings), kept in results.json and shown
  /// at the top of the report.
  std::vector<std::string> warnings;
  /// What the job is doing, as it goes: at the start of each stage ("the forced scan") and
  /// during the time domain ("the run-up, 1234 rpm, 40 %"); may throw to stop. Empty: none.
  std::function<void(const std::string& doing)> progress;
};

/// The worst misfire case of one check (RunJobOptions::misfire_cases).
struct MisfireCase {
  std::string kind;
  std::string element;
  bool pass = true;           ///< the check passes with every cylinder misfiring in turn.
  double worst_ratio = 0;     ///< the largest ratio over the cylinders (+∞ possible).
  int cylinder = 0;           ///< 1-based number in the cylinder list, the one that gives it.
  double at_speed = 0;        ///< [rad/s]; NaN when the check has no speed.
  std::string cylinder_name;  ///< the cylinder's name (models/engine_cylinders.hpp): "3", "B3".
};

/// One misfire case of the job: the misfiring cylinder and the assessment with it.
struct MisfireAssessment {
  int cylinder = 0;  ///< 1-based number in the cylinder list (models/engine_cylinders.hpp).
  std::string name;  ///< the cylinder's name: "3" (in-line), "B3" (with engine.banks).
  Assessment assessment;
};

/// The per-order curves of one checked shaft (a key of limits.shafts or limits.couplings) in its
/// worst misfire case, for the report (orders_ID.csv, docs/report.md): the misfire case whose
/// assessment gives a check of the shaft the largest ratio over all its checks and all cylinders
/// (the first cylinder in the cylinder list on a tie), with the same quantities as normal
/// firing's orders curves (ShaftResponse::order_torque and vibratory_torque over the job's scan
/// speeds). run_job keeps only these, per checked shaft, while the cases run, so no misfire
/// case's ForcedResult outlives its assessment: (speeds × (orders + 1)) doubles per checked
/// shaft (scenarios/genset_6l.json: 7 checked shafts × 402 speeds × 25 × 8 B ≈ 0.56 MB).
struct MisfireOrders {
  std::string element;         ///< the shaft's id.
  int cylinder = 0;            ///< 1-based number in the cylinder list of the misfiring cylinder.
  std::string cylinder_name;   ///< its name (models/engine_cylinders.hpp): "3", "B3".
  std::string kind;            ///< the check (Check::kind) with the largest ratio in that case.
  double worst_ratio = 0;      ///< its ratio, against the misfire limits (+∞ possible).
  double at_speed = 0;         ///< [rad/s] where; NaN when the check has no speed.
  std::vector<double> orders;  ///< of the case's scan (per reference revolution).
  Eigen::VectorXd vibratory_torque;  ///< per scan speed [N·m] (ShaftResponse::vibratory_torque).
  Eigen::MatrixXd order_torque;      ///< |T̂_q| (speeds × orders) [N·m] (ShaftResponse).
};

/// One part-load case of the job (analyses.part_load_percent, docs/run.md "Part-load cases"):
/// the forced scan over the continuous range at p_mi = fraction × p_mi of the load line at
/// rated speed, assessed against the normal limits.
struct PartLoadAssessment {
  double fraction = 0;                 ///< of p_mi at rated speed (0.5 for 50 %).
  double mean_indicated_pressure = 0;  ///< the case's p_mi [Pa].
  Assessment assessment;
};

/// The worst part-load case of one check.
struct PartLoadCase {
  std::string kind;
  std::string element;
  bool pass = true;        ///< the check passes in every part-load case.
  double worst_ratio = 0;  ///< the largest ratio over the cases (+∞ possible).
  double fraction = 0;     ///< of the case that gives it.
  double at_speed = 0;     ///< [rad/s]; NaN when the check has no speed.
};

/// Everything the job computed (kept for the report).
struct RunJobResults {
  ModesResult modes;
  CampbellResult campbell;
  SpeedGrid grid;
  ForcedResult forced;
  ForcedResult rated;  ///< the forced response at rated speed alone, with phasors.
  std::vector<MeanTorques> mean;
  Assessment assessment;
  /// Misfire cases, one per cylinder of every bank; the worst per check is reported.
  std::vector<MisfireAssessment> misfire;
  std::vector<MisfireCase> misfire_worst;  ///< per check of `assessment`, from `misfire`.
  /// Per checked shaft with a check in some misfire case: its curves in the worst one.
  std::vector<MisfireOrders> misfire_orders;
  /// Part-load cases in the order of analyses.part_load_percent; the worst per check is
  /// reported.
  std::vector<PartLoadAssessment> part_load;
  std::vector<PartLoadCase> part_load_worst;  ///< per check, from `part_load`.
  std::optional<SimulateResult> simulate;
  std::optional<RunupResult> runup;
  /// The transient cases (analyses.transient_cases, engine/jobs/transient_cases.hpp), in order.
  std::vector<TransientCaseResult> transient_cases;
  /// The run-down over the passage range (its highest speed to its lowest at the run-up's
  /// rate), run when normal firing has a barred range (docs/run.md "Passages").
  std::optional<RunupResult> rundown;
  /// The transient assessment of the run-up and run-down (engine/assessment/passage.hpp); one
  /// case of the verdict (kPassageCaseName).
  std::optional<PassageAssessment> passage;
  /// Computed once from every assessed case and whether the job finished
  /// (engine/assessment/verdict.hpp); the report's headline, results.json, the summary and
  /// `--strict` all use it.
  Verdict verdict;
  /// Input warnings (RunJobOptions::warnings) and those of the stages (the run-up's windows).
  std::vector<std::string> warnings;
  std::vector<std::string> notes;  ///< what was skipped and why, assumptions of the job.
  std::vector<std::string> files;  ///< written, relative to out_dir.
  bool plots_drawn = false;
};

/// What the sink wrote of a stage.
struct WrittenFiles {
  std::vector<std::string> files;  ///< written, relative to the output directory.
  bool plots_drawn = false;
  std::vector<std::string> notes;  ///< e.g. why plots are missing.
};

/// Where the job's results go. The job decides what is finished and when it is written (after
/// the last stage, on an interrupt, on a numerical failure); the sink writes it
/// (engine/output/run_files.hpp: the CSVs, report.html and results.json of `--out DIR`).
class RunSink {
 public:
  virtual ~RunSink() = default;
  /// Before the first stage. \throws InputError when the results cannot be written there.
  virtual void prepare() = 0;
  /// The CSVs and the report of the finished frequency-domain and time-domain stages.
  virtual WrittenFiles write_report(const models::Model& model, const models::Study& study,
                                    const RunJobResults& r) = 0;
  /// The machine-readable results of what `r` holds; `complete` false marks them partial.
  virtual void write_results(const models::Model& model, const models::Study& study,
                             const RunJobResults& r, bool complete) = 0;
};

/// Runs the job on the model as the study asks; `sink` writes its results. \throws InputError (bad
/// scenario for the job, output not writable), NumericalError (a solver failed; what finished is
/// written first), Interrupted (SIGINT/SIGTERM between stages; what finished is written first).
RunJobResults run_job(const models::Model& model, const models::Study& study,
                      const RunJobOptions& options, RunSink& sink);

/// How the verdict and the report name a part-load case: "part load 50 %".
std::string part_load_case_name(double fraction);

/// The verdict's name of the passages' case (docs/run.md "Passages").
inline constexpr const char* kPassageCaseName = "passages (time domain)";

/// The verdict over the cases in `r` (normal firing, each misfire case, each part-load case,
/// the passages, each transient case).
/// \param complete every stage finished; \param incomplete_reason said otherwise.
Verdict job_verdict(const RunJobResults& r, bool complete,
                    const std::string& incomplete_reason = {});

}  // namespace torsim::engine
