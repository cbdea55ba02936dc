#pragma once
/// \file
/// The verdict of a job (`torsim run`; docs/run.md "Verdict"): computed once from the
/// assessments of every case the job computed (normal firing, each misfire and part-load case) and
/// from whether the job finished, then used by the report's headline, results.json, the summary on
/// stdout and `--strict`. An incomplete job has no verdict and never shows a pass.

#include <span>
#include <string>
#include <vector>

#include "engine/assessment/assessment.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// The limits that apply to a misfire case (docs/assessment.md "Misfire cases"): every allowable
/// value of `limits` multiplied by `factor` (`analyses.misfire_limit_factor`, default 1, torsim's
/// choice): T_KW, P_KW, T_Kmax, allowable stress and torque, the damper power, the cyclic
/// irregularity and the electrical angle; M68 τ_C and τ_T through σ_B, since both are
/// proportional to σ_B + 160 N/mm² (docs/references.md §1.3). Gear hammering has no value to scale.
/// The static checks (allowable_mean_stress, minimum_diameter) are left out: they are assessed
/// with normal firing.
/// \param factor > 0.
models::LimitsSpec misfire_limits(const models::LimitsSpec& limits, double factor);

/// One assessed case of a job.
struct AssessedCase {
  std::string name;  ///< e.g. "normal firing", "cylinder 4 misfiring", "part load 50 %".
  const Assessment* assessment = nullptr;
  bool part_load = false;  ///< a part-load case (else normal firing or a misfire case).
  bool transient = false;  ///< a transient case of analyses.transient_cases.
  /// The passages of the time domain (engine/assessment/passage.hpp; one case, normal firing).
  bool passage = false;
};

/// A failed check of one case.
struct VerdictFailure {
  std::string case_name;
  std::string kind;
  std::string element;
  double worst_ratio = 0;  ///< actual/allowable (+∞ possible).
  double at_speed = 0;     ///< [rad/s]; NaN when the check has no speed.
};

struct Verdict {
  enum class Status { kPass, kFail, kIncomplete };
  Status status = Status::kIncomplete;
  std::size_t cases = 0;            ///< assessed cases.
  std::size_t part_load_cases = 0;  ///< of `cases`, the part-load ones.
  std::size_t transient_cases = 0;  ///< of `cases`, the transient ones.
  bool passages = false;            ///< one of `cases` is the passages' (AssessedCase::passage).
  std::size_t checks = 0;           ///< checks over every case.
  std::size_t failed = 0;           ///< failed checks over every case.
  std::vector<VerdictFailure> failures;
  std::string incomplete_reason;  ///< why there is no verdict (Status::kIncomplete).

  /// The job finished and every check of every case passes.
  bool pass() const { return status == Status::kPass; }
  /// "pass", "fail" or "incomplete".
  std::string status_name() const;
  /// One line for the report's headline and the summary, e.g. "limits exceeded: 2 of 24 checks
  /// fail (normal firing and 6 misfire cases)".
  std::string headline() const;
};

/// The verdict of the cases. \param complete every stage of the job finished; false gives
/// Status::kIncomplete whatever the checks say. \param incomplete_reason said when incomplete.
Verdict compute_verdict(std::span<const AssessedCase> cases, bool complete,
                        const std::string& incomplete_reason = {});

}  // namespace torsim::engine
