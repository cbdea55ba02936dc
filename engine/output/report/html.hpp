#pragma once
/// \file
/// report.html of `torsim run` (docs/run.md): self-contained (the plots' SVG inlined, no
/// network), printable.

#include <string>
#include <vector>

#include "engine/jobs/run_job.hpp"
#include "engine/output/report/csv_tables.hpp"
#include "engine/output/report/plots.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// The figures of report.html: inlined from `dir` when gnuplot drew them.
struct ReportFigures {
  const std::vector<Figure>& figures;
  bool drawn;
  const std::string& dir;
};

/// The figure `name` of `figures` in its own frame with its caption (nothing when the plots
/// were not drawn), for the report's sections.
void html_figure(std::string& h, const ReportFigures& figures, const std::string& name);

/// The text of report.html (`operating`: the study's speed range); `notes` are the report's own
/// (why plots are missing).
std::string report_html(const models::Model& model, const models::OperatingSpec& operating,
                        const RunJobResults& r, const ReportTables& tables,
                        const ReportFigures& figures, const std::vector<std::string>& notes);

}  // namespace torsim::engine
