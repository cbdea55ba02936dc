#pragma once
/// \file
/// The files of `torsim sweep` (docs/sweep.md).

#include <string>
#include <vector>

#include "engine/jobs/sweep_run.hpp"

namespace torsim::engine {

/// The output files of a finished sweep: cases.csv, cases.json,
/// worst_cases.csv, envelopes.csv, limit_<id>.csv, envelope_<id>.svg, report.html, then
/// sweep.json; returns the file names.
std::vector<std::string> write_sweep_outputs(const SweepPlan& plan, const SweepLayout& layout,
                                             const std::vector<CaseResult>& cases,
                                             const std::string& dir, bool plots,
                                             std::vector<std::string>& notes);

}  // namespace torsim::engine
