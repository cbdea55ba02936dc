/// \file
/// The report's section on the transient cases (engine/output/report/transient_section.hpp).

#include "engine/output/report/transient_section.hpp"

#include <fmt/format.h>

#include "engine/output/report/csv_tables.hpp"
#include "engine/output/report/report_files.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

std::string transient_history_file(const std::string& name) {
  return "transient_" + name + ".csv";
}

std::string transient_plot_file(const std::string& name) {
  return "transient_" + name + ".svg";
}

void transient_plots(PlotScript& script, const models::Model& model, const RunJobResults& r,
                     const std::string& dir) {
  std::string& gp = script.gnuplot;
  const auto reference = static_cast<std::size_t>(model.reference_disc);
  // The history's columns (Sampling::start_csv): time, one torque per shaft, one speed per disc.
  const std::size_t speed_column = 2 + model.shafts.size() + reference;
  for (const TransientCaseResult& t : r.transient_cases) {
    const std::string file = transient_plot_file(t.name);
    const PlotBox& box = kWideBox;
    gp += fmt::format(
        "set terminal svg mouse standalone size 900,480 noenhanced font 'Helvetica,12' "
        "background rgb 'white'\nset output {}\n",
        gp_string(report_path(dir, file)));
    gp += fmt::format(
        "set lmargin at screen {}\nset rmargin at screen {}\nset bmargin at screen {}\nset "
        "tmargin at screen {}\n",
        box.left, box.right - 0.06, box.bottom, box.top);
    Figure fig{file, "", 900, 480, {}, ""};
    gp += fmt::format(
        "set title {}\nset xlabel 'time [s]'\nset ylabel 'shaft torque [N·m]'\nset y2label {}\n"
        "set y2tics\nset ytics nomirror\nset xrange [0:{}]\nplot ",
        gp_string(
            fmt::format("Transient case {} ({}) at {} rpm", t.name, t.kind, rpm_text(t.speed))),
        gp_string("speed of " + model.discs[reference].id + " [rpm]"), report_number(t.duration));
    const std::string data = gp_string(report_path(dir, transient_history_file(t.name)));
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      fig.styles.push_back(curve_style(fig.styles.size()));
      gp += fmt::format("{}{} skip 1 using 1:{} with lines lw 1.5 {} title {}", s ? ", " : "", data,
                        2 + s, fig.styles.back(), gp_string(model.shafts[s].id));
    }
    fig.styles.push_back(curve_style(fig.styles.size()));
    gp += fmt::format(", {} skip 1 using 1:{} axes x1y2 with lines lw 2 {} title {}\n", data,
                      speed_column, fig.styles.back(),
                      gp_string("speed " + model.discs[reference].id));
    gp +=
        "unset y2tics\nunset y2label\nset ytics mirror\nunset object\nunset label\nset "
        "autoscale\n";
    fig.caption = fmt::format(
        "Transient case {}: the torque k·Δθ of every shaft (left axis; the first element of an "
        "FE shaft) and the speed of {} (right axis) over the run, sampled as in "
        "{}.",
        t.name, model.discs[reference].id, transient_history_file(t.name));
    script.figures.push_back(std::move(fig));
  }
}

void transient_section(std::string& h, const models::Model& model, const RunJobResults& r,
                       const ReportFigures& figures) {
  if (r.transient_cases.empty()) return;
  h += "<h2>6. Transient cases</h2>\n<p>Each case is <code>torsim simulate</code> at its speed for "
       "its duration from the steady state, with the scenario's events and ice sequences it "
       "names and its governor (analyses.transient_cases, docs/run.md). Peaks are the largest "
       "|torque| over the whole run (refined between samples), their times those of the "
       "largest sample; checked against coupling T<sub>Kmax</sub>, the allowable peak torque and, "
       "at λ ≤ 0.8, M68 τ<sub>T</sub>.</p>\n";
  for (const TransientCaseResult& t : r.transient_cases) {
    h += fmt::format("<h3>{}: {} at {} rpm, {:g} s{}</h3>\n", html_escape(t.name),
                     html_escape(t.kind), rpm_text(t.speed), t.duration,
                     t.governor ? ", with the governor" : ", without a governor");
    if (t.checks.empty()) {
      h += "<p>No transient limit applies (no T<sub>Kmax</sub>, allowable peak torque or M68 "
           "shaft at λ ≤ 0.8).</p>\n";
    } else {
      h += "<table><tr><th class=l>check</th><th class=l>shaft</th><th>value</th><th>allowed"
           "</th><th>ratio</th><th>at s</th><th>result</th></tr>\n";
      for (const TransientCheck& c : t.checks) {
        const double unit = c.stress ? 1e-6 : 1.0;
        const char* u = c.stress ? "MPa" : "N·m";
        h += fmt::format(
            "<tr><td class=l>{} ({})</td><td class=l>{}</td><td>{:.5g} {}</td><td>{:.5g} {}"
            "</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(c.limit), html_escape(c.quantity), html_escape(c.check.element),
            c.actual * unit, u, c.allowed * unit, u, ratio_text(c.check.worst_ratio),
            c.time >= 0 ? fmt::format("{:.4f}", c.time) : std::string("–"),
            c.check.pass ? "pass" : "<b>FAIL</b>");
      }
      h += "</table>\n";
    }
    h += "<table><tr><th class=l>shaft</th><th>peak |torque| N·m</th><th>at s</th><th>half-range "
         "N·m</th><th>peak transmitted N·m</th></tr>\n";
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      const ShaftSteady& x = t.simulate.shafts[s];
      h += fmt::format(
          "<tr><td class=l>{}</td><td>{:.6g}</td><td>{}</td><td>{:.6g}</td><td>{}</td></tr>\n",
          html_escape(model.shafts[s].id), x.peak_torque,
          x.peak_time >= 0 ? fmt::format("{:.4f}", x.peak_time) : std::string("–"),
          x.vibratory_torque,
          x.peak_transmitted_torque >= 0 ? fmt::format("{:.6g}", x.peak_transmitted_torque)
                                         : std::string("–"));
    }
    h += "</table>\n<table><tr><th class=l>disc</th><th>lowest rpm</th><th>at s</th><th>highest "
         "rpm</th><th>at s</th></tr>\n";
    for (const SpeedExtremes& s : t.speeds) {
      h += fmt::format(
          "<tr><td class=l>{}</td><td>{:.2f}</td><td>{:.4f}</td><td>{:.2f}</td><td>{:.4f}</td>"
          "</tr>\n",
          html_escape(s.disc), units::rad_per_s_to_rpm(s.min), s.min_time,
          units::rad_per_s_to_rpm(s.max), s.max_time);
    }
    h += "</table>\n";
    html_figure(h, figures, transient_plot_file(t.name));
    h += fmt::format("<p>History: <code>{}</code>.</p>\n",
                     html_escape(transient_history_file(t.name)));
  }
}

}  // namespace torsim::engine
