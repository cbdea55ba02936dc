#pragma once
/// \file
/// The gnuplot script of the `torsim run` report (plots.gp, docs/run.md): one SVG per figure,
/// drawn from the report's CSV files by the columns their tables recorded
/// (engine/output/report/csv_tables.hpp).

#include <string>
#include <vector>

#include "engine/jobs/run_job.hpp"
#include "engine/output/report/csv_tables.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace torsim::engine {

/// A figure of the report: its SVG file (in the output directory) and its caption.
struct Figure {
  std::string file;
  std::string caption;
};

struct PlotScript {
  std::string gnuplot;          ///< the text of plots.gp
  std::vector<Figure> figures;  ///< in the order the script draws them
};

/// The script that draws every figure of the report of `r` into `dir` (absolute file names);
/// the study gives the speed range and the limits drawn.
PlotScript plot_script(const models::Model& model, const models::Study& study,
                       const RunJobResults& r, const ReportTables& tables, const std::string& dir);

}  // namespace torsim::engine
