#pragma once
/// \file
/// The report's section on the transient cases (analyses.transient_cases, docs/run.md
/// "Transient cases"): per case its content, the checks of its peaks, every shaft's peak torque
/// with its time, the lowest and highest speeds, and a time-history plot (gnuplot, from the
/// case's CSV history transient_NAME.csv). Nothing without transient cases.

#include <string>
#include <vector>

#include "engine/jobs/run_job.hpp"
#include "engine/output/report/html.hpp"
#include "engine/output/report/plots.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// The CSV history of case `name` in the output directory: "transient_NAME.csv".
std::string transient_history_file(const std::string& name);
/// Its plot: "transient_NAME.svg".
std::string transient_plot_file(const std::string& name);

/// Appends one time-history plot per case to `script` (plots.gp and its figures): every shaft's
/// torque over time and, on the right axis, the reference disc's speed. The CSV files are the
/// histories (transient_history_file) in `dir`.
void transient_plots(PlotScript& script, const models::Model& model, const RunJobResults& r,
                     const std::string& dir);

/// Appends the section to `h` (HTML), or nothing without transient cases.
void transient_section(std::string& h, const models::Model& model, const RunJobResults& r,
                       const ReportFigures& figures);

}  // namespace torsim::engine
