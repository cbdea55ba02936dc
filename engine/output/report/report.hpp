#pragma once
/// \file
/// The files of `torsim run` besides results.json (docs/run.md): one CSV file per curve, the
/// gnuplot data and scripts, the SVG plots drawn by gnuplot (Debian gnuplot-nox, svg terminal),
/// and report.html, self-contained (plots inlined, no network), printable.

#include <string>
#include <vector>

#include "engine/jobs/run_job.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace torsim::engine {

using ReportFiles = WrittenFiles;

/// Writes the CSV files, plots and report.html of a finished job into `dir` (each through a
/// temporary name). Without gnuplot on PATH (or with plots = false) the report says that its
/// plots are missing and the CSV files hold every curve. The study gives the speed range and
/// the limits shown.
ReportFiles write_report(const models::Model& model, const models::Study& study,
                         const RunJobResults& results, const std::string& dir, bool plots);

}  // namespace torsim::engine
