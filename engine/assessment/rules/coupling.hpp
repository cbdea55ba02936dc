#pragma once
/// \file
/// The elastic-coupling rule of the assessment (docs/references.md §2.4, [MEM] DIN 740-2 /
/// catalogue notation): the transmitted torque against T_KW(f) (continuous), |mean| +
/// vibratory against T_Kmax (at every speed), the dissipated power against P_KW (continuous).
/// T_KW(f) is declared in engine/assessment/assessment.hpp. Internal to engine/assessment.

#include <vector>

#include "engine/assessment/assessment.hpp"
#include "engine/assessment/rules/ratio_series.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// The ratio series of every coupling limit (kinds coupling_vibratory_torque, coupling_power,
/// coupling_max_torque), appended to `series`; the torque compared with T_KW into
/// out.coupling_torque. \throws InputError as assess().
void coupling_limit_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                           Assessment& out, std::vector<RatioSeries>& series);

}  // namespace torsim::engine
