#pragma once
/// \file
/// The report's section on the transient assessment of the passages (engine/assessment/
/// passage.hpp; docs/assessment.md "Passages in the time domain"): the run-up and, with a barred
/// range, the run-down, and per check and passage its worst window (actual against allowable,
/// ratio, speed and time). Nothing without passages.

#include <string>

#include "engine/jobs/run_job.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// Appends the section to `h` (HTML), or nothing when r.passage is empty.
void passage_section(std::string& h, const models::OperatingSpec& op, const RunJobResults& r);

}  // namespace torsim::engine
