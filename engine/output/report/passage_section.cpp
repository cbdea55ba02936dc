/// \file
/// The report's section on the passages (engine/output/report/passage_section.hpp).

#include "engine/output/report/passage_section.hpp"

#include <cmath>

#include <fmt/format.h>

#include "engine/output/report/report_files.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

namespace {

/// A number of the table, "–" when not finite.
std::string cell(double x, const char* format) {
  return std::isfinite(x) ? fmt::format(fmt::runtime(format), x) : std::string("–");
}

}  // namespace

void passage_section(std::string& h, const models::OperatingSpec& op, const RunJobResults& r) {
  if (!r.passage || !r.runup) return;
  h += "<h3>Transient assessment of the passages</h3>\n";
  h += fmt::format(
      "<p>Run-up {} → {} rpm in {:.1f} s{}. Per window of the time history ({:g} revolutions "
      "of the reference disc), M68 compares the half-range of each section's torque over W<sub>p"
      "</sub> with that section's τ<sub>T</sub>(λ), λ from the window's mean speed, where "
      "λ ≤ 0.8; T<sub>Kmax</sub> is compared with the largest |T| of the coupling's torque "
      "(mean plus vibratory). The worst window of each check and passage:</p>\n",
      rpm_text(op.passage_from()), rpm_text(op.passage_to()), r.runup->duration,
      r.rundown
          ? fmt::format(", run-down {} → {} rpm in {:.1f} s (a barred range is passed)",
                        rpm_text(op.passage_to()), rpm_text(op.passage_from()), r.rundown->duration)
          : std::string(", no run-down (no barred range)"),
      r.runup->revolutions_per_cycle);
  h += "<table><tr><th class=l>check</th><th class=l>element</th><th class=l>passage</th>"
       "<th class=l>section</th><th>actual</th><th>allowable</th><th>ratio</th><th>at rpm</th>"
       "<th>at s</th><th class=l>result</th></tr>\n";
  for (const PassagePoint& p : r.passage->points) {
    const bool stress = p.kind == "m68_transient_passage";
    const double unit = stress ? 1e-6 : 1.0;
    const char* what = stress ? " MPa" : " N·m";
    const bool evaluated = std::isfinite(p.ratio);
    h += fmt::format(
        "<tr><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td>"
        "<td>{}{}</td><td>{}{}</td><td>{}</td><td>{}</td><td>{}</td><td class=l>{}</td></tr>\n",
        html_escape(p.kind), html_escape(p.element), html_escape(p.direction),
        html_escape(p.section), cell(p.actual * unit, "{:.4g}"), evaluated ? what : "",
        cell(p.allowable * unit, "{:.4g}"), evaluated ? what : "", cell(p.ratio, "{:.3f}"),
        evaluated ? rpm_text(p.speed) : std::string("–"), cell(p.time, "{:.3f}"),
        !evaluated       ? "not evaluated (λ > 0.8 throughout)"
        : p.ratio <= 1.0 ? "pass"
                         : "FAIL");
  }
  h += "</table>\n";
}

}  // namespace torsim::engine
