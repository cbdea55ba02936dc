#pragma once
/// \file
/// The assessment and the verdict as results.json and `torsim run --json` write them.

#include <nlohmann/json.hpp>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/passage.hpp"
#include "engine/assessment/verdict.hpp"

namespace torsim::engine {

/// The contract's `assessment` object (docs/run.md "run"): {"checks": [{"kind", "element",
/// "pass", "worst_ratio", "at_rpm", "peak_ratio", "peak_at_rpm", "note"}],
/// "barred_speed_ranges_rpm": [[from, to]], "limit_curves": {"<shaft id>": {"speeds_rpm",
/// "tau_c_mpa", "tau_t_mpa"}}, "assumptions": [...]}; speeds in rpm, stresses in MPa, every
/// non-finite number (NaN τ_T above λ = 0.8, an infinite hammering ratio) as null.
nlohmann::ordered_json assessment_to_json(const Assessment& assessment);

/// The passages' assessment (docs/run.md "Passages"): {"checks": [as assessment_to_json's, with
/// "passage" and "at_time_s"], "windows": the worst window of every check in each passage,
/// [{"kind", "element", "passage", "ratio", "stress_mpa" and "allowable_mpa" (M68) or
/// "torque_nm" and "allowable_nm" (T_Kmax), "at_rpm", "at_time_s", "section"}]} (non-finite
/// numbers as null).
nlohmann::ordered_json passages_to_json(const PassageAssessment& passage);

/// {"status", "pass", "complete", "cases", "checks", "failed", "headline", "failures": [{"case",
/// "kind", "element", "worst_ratio", "at_rpm"}]} (non-finite numbers as null).
nlohmann::ordered_json verdict_to_json(const Verdict& verdict);

}  // namespace torsim::engine
