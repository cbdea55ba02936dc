/// \file
/// write_report: the CSV files (csv_tables.hpp), plots.gp and its SVGs (plots.hpp) and
/// report.html (html.hpp) of `torsim run`.

#include "engine/output/report/report.hpp"

#include <string>
#include <utility>

#include "engine/jobs/run_job.hpp"
#include "engine/output/report/csv_tables.hpp"
#include "engine/output/report/html.hpp"
#include "engine/output/report/plots.hpp"
#include "engine/output/report/report_files.hpp"
#include "engine/output/report/transient_section.hpp"
#include "models/core/atomic_file.hpp"

namespace torsim::engine {

ReportFiles write_report(const models::Model& model, const models::Study& study,
                         const RunJobResults& r, const std::string& dir, bool plots) {
  ReportFiles out;
  // Each file through a temporary name; `out.files` in the order written.
  const auto file = [&](const std::string& name, const std::string& text) {
    write_file_atomically(report_path(dir, name), text);
    out.files.push_back(name);
  };

  // ---- CSV files (every curve) ----
  const ReportTables tables = make_report_tables(model, study.limits, r);
  for (const CsvTable* t : tables.files()) file(t->file(), t->text());

  // The transient cases' histories (transient_section.hpp).
  for (const TransientCaseResult& t : r.transient_cases)
    file(transient_history_file(t.name), t.history_csv);

  // ---- Plots ----
  PlotScript script = plot_script(model, study, r, tables, dir);
  transient_plots(script, model, r, dir);
  file("plots.gp", script.gnuplot);
  std::string why;
  if (plots) {
    out.plots_drawn = run_gnuplot("", report_path(dir, "plots.gp"), report_path(dir, "gnuplot.log"),
                                  "the CSV files hold every curve", why);
    if (out.plots_drawn) {
      for (const Figure& f : script.figures) out.files.push_back(f.file);
    }
  } else {
    why = "plots not drawn (disabled)";
  }
  if (!out.plots_drawn) out.notes.push_back(why);

  // ---- report.html ----
  file("report.html", report_html(model, *study.operating, r, tables,
                                  ReportFigures{script.figures, out.plots_drawn, dir}, out.notes));
  return out;
}

}  // namespace torsim::engine
