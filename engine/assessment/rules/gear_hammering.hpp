#pragma once
/// \file
/// The gear-hammering rule of the assessment (docs/references.md §2.3 [MEM]): no tooth
/// separation while the vibratory mesh torque stays below the mean mesh torque (continuous).
/// Internal to engine/assessment.

#include <vector>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/rules/ratio_series.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// The ratio series (kind gear_hammering) of every gear with a hammering limit, appended to
/// `series`. \throws InputError as assess().
void gear_hammering_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                           std::vector<RatioSeries>& series);

}  // namespace torsim::engine
