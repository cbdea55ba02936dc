#pragma once
/// \file
/// The passages of `torsim run` (docs/run.md "Passages", docs/assessment.md "Passages in the
/// time domain"): the run-up's (and, with a barred range, the run-down's) time history as the
/// per-window series that engine/assessment/passage.hpp assesses.

#include <string>

#include "engine/analysis/time/runup.hpp"
#include "engine/assessment/passage.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// The series of passage `r` (a run-up or run-down of `model`), named `direction`: per shaft
/// its half-range per window, each section's (the largest over the elements that carry that
/// section's torque, models/section_stress.hpp element_spans_section) and the peak |T| per
/// window (RunupResult::Shaft::peak_torque).
PassageSeries passage_series(const models::Model& model, const RunupResult& r,
                             const std::string& direction);

}  // namespace torsim::engine
