#pragma once
/// \file
/// The generator rules of the assessment (docs/references.md §2.5, §3.1 [MEM]): the cyclic
/// irregularity (ω_max − ω_min)/ω_mean of a disc and its electrical angle (mechanical
/// half-range × pole pairs) against their limits (continuous). Internal to engine/assessment.

#include <vector>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/rules/ratio_series.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// The ratio series of every disc limit (kinds cyclic_irregularity, electrical_angle), appended
/// to `series`. \throws InputError as assess().
void generator_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                      std::vector<RatioSeries>& series);

}  // namespace torsim::engine
