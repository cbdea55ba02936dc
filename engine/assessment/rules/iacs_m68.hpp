#pragma once
/// \file
/// The shaft rules of the assessment: IACS UR M68 (nominal τ of each section against τ_C(λ),
/// continuous, and τ_T(λ), at every speed; docs/references.md §1.3), an allowable stress or
/// torque (at every speed), and the barred speed ranges (§1.7) whose λ_max M68 sets. The M68
/// formulas and the range arithmetic are declared in engine/assessment/assessment.hpp. Internal
/// to engine/assessment.

#include <set>
#include <string>
#include <vector>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/rules/ratio_series.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// What the M68 shafts leave for the rest of the assessment.
struct M68Shafts {
  std::set<std::string> ids;  ///< the shafts checked by M68 (their barred ranges' λ_max).
  bool extrapolated = false;  ///< some speed above λ = 1.05 (τ_C kept at its plateau).
};

/// The ratio series of every shaft limit (kinds m68_continuous, m68_transient, allowable_stress,
/// allowable_torque, mean_stress), appended to `series`; the plotted stress into out.section_stress
/// and the M68 limit curves into out.limit_curves. \throws InputError as assess().
void shaft_limit_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                        Assessment& out, std::vector<RatioSeries>& series, M68Shafts& m68);

/// The static checks that are not a series over speed: m68_minimum_diameter (M68.3 at the rated
/// speed, each section with its own d and dᵢ), appended to out.checks. \throws InputError as
/// assess().
void shaft_static_checks(const models::LimitsSpec& limits, const AssessmentInput& input,
                         Assessment& out);

/// The check "barred_range" of one element: no barred range may reach above λ_max
/// (docs/references.md §1.7 [MEM]: none above 0.8 on M68 shafts). \param ranges non-empty.
Check barred_range_check(const std::string& id, const std::vector<SpeedRange>& ranges,
                         double rated_speed, double lambda_max, bool m68);

}  // namespace torsim::engine
