#pragma once
/// \file
/// The damper rule of the assessment (docs/assessment.md): the power a damper dissipates
/// (a shaft: relative damper; a disc: absolute damper) against its permissible heat
/// (continuous). Internal to engine/assessment.

#include <vector>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/rules/ratio_series.hpp"

namespace torsim::engine {

/// The ratio series (kind damper_power) of every damper limit, appended to `series`.
/// \throws InputError as assess().
void damper_series(const DamperLimits& dampers, const AssessmentInput& input,
                   std::vector<RatioSeries>& series);

}  // namespace torsim::engine
