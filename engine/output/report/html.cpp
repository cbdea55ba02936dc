#include "engine/output/report/html.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/output/report/coupling_section.hpp"
#include "engine/output/report/passage_section.hpp"
#include "engine/output/report/report_files.hpp"
#include "engine/output/report/transient_section.hpp"
#include "models/core/units.hpp"
#include "models/core/version.hpp"
#include "models/referred.hpp"

namespace torsim::engine {

namespace {

/// The figure drawn into `name`, each plot in its own frame (isolated_svg), with its caption
/// (nothing when the plots were not drawn). The figures of a group (the mode-shape panels):
/// `name` is the group, drawn as one grid with the caption of its last figure.
void figure(std::string& h, const ReportFigures& f, const std::string& name) {
  if (!f.drawn) return;
  std::string grid, caption;
  for (const Figure& fig : f.figures) {
    if (fig.file != name && fig.group != name) continue;
    const std::string frame =
        isolated_svg(read_svg(report_path(f.dir, fig.file)), fig.width, fig.height);
    // data-file: the figure's SVG, for a reader's script and the browser test.
    if (!fig.group.empty()) {
      grid += "<div data-file=\"" + html_escape(fig.file) + "\">" + frame + "</div>";
      caption = fig.caption;
    } else {
      h += "<figure><div data-file=\"" + html_escape(fig.file) + "\">" + frame +
           "</div><figcaption>" + html_escape(fig.caption) + "</figcaption></figure>\n";
    }
  }
  if (!grid.empty()) {
    h += "<figure class=\"panels\">" + grid + "<figcaption>" + html_escape(caption) +
         "</figcaption></figure>\n";
  }
}

/// The margin 1 − ratio in %: one decimal, more where that would show ±0.0 for a ratio that is
/// not 1 (its sign always that of the margin).
std::string margin_text(double ratio) {
  const double m = 100 * (1 - ratio);
  int decimals = 1;
  while (m != 0 && decimals < 12 && std::abs(m) < 0.5 * std::pow(10.0, -decimals)) ++decimals;
  return fmt::format("{:+.{}f}\u00a0%", m, decimals);
}

/// The continuous operating range ("1500 rpm ± 5 % (1425–1575 rpm)" for a constant-speed set)
/// and the passage range of the scenario (docs/assessment.md "Continuous and passage range").
std::string continuous_text(const models::OperatingSpec& op) {
  if (op.governor_band) {
    return fmt::format("{} rpm ± {:g} % ({}, constant-speed set)", rpm_text(op.rated_speed),
                       100 * *op.governor_band, rpm_range_text(op.speed_min, op.speed_max));
  }
  return rpm_range_text(op.speed_min, op.speed_max);
}
std::string passage_text(const models::OperatingSpec& op) {
  return rpm_range_text(op.passage_from(), op.passage_to());
}

/// Title, source, warnings and the verdict.
void head(std::string& h, const models::Model& model, const RunJobResults& r) {
  h += html_head(model.name + " — torsional vibration report");
  h += "<h1>" + html_escape(model.name) + "</h1>\n<p>Torsional vibration calculation by torsim " +
       std::string(kVersion) + " from <code>" + html_escape(model.source_file) + "</code>.</p>\n";
  if (!model.description.empty()) h += "<p>" + html_escape(model.description) + "</p>\n";
  // Warnings first (unit slips, windows too long for the run-up): never fatal, never hidden.
  if (!r.warnings.empty()) {
    h += "<div class=\"warnings\"><p><b>Warnings</b> (the input was used as given):</p><ul>\n";
    for (const std::string& warning : r.warnings) h += "<li>" + html_escape(warning) + "</li>\n";
    h += "</ul></div>\n";
  }
  // The verdict of every computed case (engine/assessment/verdict.hpp), or none for an incomplete
  // job.
  h += fmt::format("<p class=\"verdict {}\">Assessment: {}</p>\n",
                   r.verdict.pass() ? "pass" : "fail", html_escape(r.verdict.headline()));
  if (!r.verdict.failures.empty()) {
    h += "<ul class=\"failures\">\n";
    for (const VerdictFailure& f : r.verdict.failures) {
      h +=
          fmt::format("<li class=fail>{}: {} {}, ratio {} at {}</li>\n", html_escape(f.case_name),
                      html_escape(f.kind), html_escape(f.element), ratio_text(f.worst_ratio),
                      std::isfinite(f.at_speed) ? rpm_text(f.at_speed) + " rpm" : std::string("–"));
    }
    h += "</ul>\n";
  }
}

/// A number of the referred table, or "–" when the element has none.
std::string referred_cell(bool has, double v) {
  return has ? fmt::format("{:.6g}", v) : std::string("–");
}

/// The mass-elastic table referred to the reference disc's speed (models/referred.hpp), each disc
/// followed by the shafts from it, as a class submission lists it.
void referred_table(std::string& h, const models::Model& model) {
  const models::ReferredSystem r = models::referred_system(model);
  h += fmt::format(
      "<p>Mass-elastic system referred to the speed of <code>{}</code>: s = ω/ω<sub>ref</sub>, "
      "inertias J·s², stiffnesses k·s²; equivalent length l<sub>e</sub> = Σ l<sub>i</sub>·"
      "I<sub>p</sub>(d<sub>ref</sub>)/I<sub>p,i</sub> at the first section's outer diameter "
      "d<sub>ref</sub> (not referred). Total referred inertia {:.6g} kg·m².</p>\n"
      "<table><tr><th class=l>element</th><th class=l>kind</th><th>s</th><th>J·s² kg·m²</th>"
      "<th>k·s² MN·m/rad</th><th>d<sub>ref</sub> mm</th><th>l<sub>e</sub> mm</th></tr>\n",
      html_escape(model.discs[static_cast<std::size_t>(r.reference_disc)].id), r.total_inertia);
  for (const models::MassElasticRow& row : r.rows) {
    const auto i = static_cast<std::size_t>(row.index);
    if (row.is_disc) {
      h += fmt::format(
          "<tr><td class=l>{}</td><td class=l>disc</td><td>{:.6g}</td><td>{:.6g}</td><td>–</td>"
          "<td>–</td><td>–</td></tr>\n",
          html_escape(model.discs[i].id), r.discs[i].speed_ratio, r.discs[i].inertia_referred);
    } else {
      const models::ReferredShaft& e = r.shafts[i];
      h += fmt::format(
          "<tr><td class=l>{}</td><td class=l>shaft</td><td>{:.6g}</td><td>{}</td><td>{:.6g}</td>"
          "<td>{}</td><td>{}</td></tr>\n",
          html_escape(model.shafts[i].id), e.speed_ratio,
          referred_cell(model.shafts[i].inertia > 0, e.inertia_referred),
          e.stiffness_referred / 1e6,
          referred_cell(e.reference_diameter.has_value(),
                        e.reference_diameter.value_or(0) / units::kMmToM),
          referred_cell(e.equivalent_length.has_value(),
                        e.equivalent_length.value_or(0) / units::kMmToM));
    }
  }
  h += "</table>\n";
}

/// The engine's firing table (every cylinder: bank, throw, firing angle;
/// models/engine_cylinders.hpp) and its crank star: each cylinder at its own TDC, δ mod 360°
/// (first-order star, the crank seen from the free end, angles in the sense of rotation,
/// counter-clockwise from the top), and the 0.5-order star δ/2 of a four-stroke engine (the phases
/// of the half orders).
void firing_table(std::string& h, const models::Model& model) {
  if (!model.engine || model.cylinders.empty()) return;
  const double cycle_deg = model.engine->cycle == models::EngineCycle::kFourStroke ? 720.0 : 360.0;
  h += fmt::format(
      "<p>Engine: {} cylinders on {} throws ({} bank{}), {}, firing angles after cylinder "
      "{}{}.</p>\n<table><tr><th class=l>cylinder</th><th class=l>bank</th><th>bank angle "
      "°</th><th>throw</th><th class=l>throw disc</th><th>firing angle °</th><th>TDC angle "
      "° (mod 360)</th></tr>\n",
      model.cylinders.size(), model.throw_discs.size(), models::bank_count(*model.engine),
      models::bank_count(*model.engine) == 1 ? "" : "s",
      cycle_deg > 360.0 ? "four-stroke" : "two-stroke", html_escape(model.cylinders.front().name),
      models::bank_count(*model.engine) == 1
          ? ""
          : "; a cylinder reaches TDC its bank's angle after the cylinder of the same throw on a "
            "bank at 0° (side-by-side con-rods, docs/scenario-format.md)");
  for (const models::CylinderData& c : model.cylinders) {
    const double delta = c.firing_angle / units::kDegToRad;
    h += fmt::format(
        "<tr><td class=l>{}</td><td class=l>{}</td><td>{:g}</td><td>{}</td><td class=l>{}</td>"
        "<td>{:.6g}</td><td>{:.6g}</td></tr>\n",
        html_escape(c.name), html_escape(c.bank_name), c.bank_angle / units::kDegToRad,
        c.throw_index + 1,
        html_escape(model
                        .discs[static_cast<std::size_t>(
                            model.throw_discs[static_cast<std::size_t>(c.throw_index)])]
                        .id),
        delta, std::fmod(delta, 360.0));
  }
  h += "</table>\n";
  // Inline SVG: one star per order (1 and, four-stroke, 0.5), names at the same angle joined.
  auto star = [&](double order, const char* title) {
    constexpr double kSize = 240, kCentre = 120, kRadius = 80, kLabel = 100;
    std::vector<std::pair<double, std::string>> rays;  // angle [deg, 0..360), names
    for (const models::CylinderData& c : model.cylinders) {
      double a = std::fmod(order * c.firing_angle / units::kDegToRad, 360.0);
      // Equal within 1e-6° (the firing angles are multiples of the interval up to rounding).
      if (360.0 - a < 1e-6) a = 0.0;
      bool found = false;
      for (auto& [angle, names] : rays) {
        if (std::abs(angle - a) < 1e-6) {
          names += "/" + c.name;
          found = true;
        }
      }
      if (!found) rays.emplace_back(a, c.name);
    }
    std::string svg = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:g}\" height=\"{0:g}\" "
        "viewBox=\"0 0 {0:g} {0:g}\"><circle cx=\"{1:g}\" cy=\"{1:g}\" r=\"{2:g}\" fill=\"none\" "
        "stroke=\"#ccc\"/>",
        kSize, kCentre, kRadius);
    for (const auto& [angle, names] : rays) {
      // Counter-clockwise from the top: x = −sin, y = −cos (SVG y points down).
      const double rad = angle * units::kDegToRad;
      svg += fmt::format(
          "<line x1=\"{0:g}\" y1=\"{0:g}\" x2=\"{1:.2f}\" y2=\"{2:.2f}\" stroke=\"#1f5fa8\" "
          "stroke-width=\"2\"/><text x=\"{3:.2f}\" y=\"{4:.2f}\" font-size=\"10\" "
          "text-anchor=\"middle\">{5}</text>",
          kCentre, kCentre - kRadius * std::sin(rad), kCentre - kRadius * std::cos(rad),
          kCentre - kLabel * std::sin(rad), kCentre - kLabel * std::cos(rad) + 3,
          html_escape(names));
    }
    svg += "</svg>";
    h += "<figure>" + svg + "<figcaption>" + title + "</figcaption></figure>\n";
  };
  star(1.0,
       "Crank star, first order: the phase of each cylinder's TDC, δ mod 360°, drawn "
       "counter-clockwise from the top (a phase diagram; cylinders at one angle are joined)");
  if (cycle_deg > 360.0) {
    star(0.5, "Star of the 0.5 order: each cylinder at 0.5·δ (its phase in the half orders)");
  }
}

void model_section(std::string& h, const models::Model& model, const models::OperatingSpec& op) {
  h += "<h2>1. Model</h2>\n<table><tr><th class=l>disc</th><th>inertia kg·m²</th><th>damping "
       "N·m·s/rad</th><th>speed ×ref</th></tr>\n";
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    // A load-line propeller damping (models/load_line.hpp) is shown at the rated speed.
    const bool law = std::any_of(
        model.load_line_damping.begin(), model.load_line_damping.end(),
        [&](const models::LoadLineDamping& l) { return static_cast<std::size_t>(l.disc) == d; });
    h +=
        fmt::format("<tr><td class=l>{}</td><td>{:.6g}</td><td>{:.6g}{}</td><td>{:.6g}</td></tr>\n",
                    html_escape(model.discs[d].id), model.discs[d].inertia,
                    model.disc_damping(d, op.rated_speed),
                    law ? " (load line, at rated speed)" : "", model.stations[d].speed_factor);
  }
  h += "</table>\n<table><tr><th class=l>shaft</th><th class=l>from</th><th class=l>to</th><th>"
       "stiffness N·m/rad</th><th>damping N·m·s/rad</th><th>loss factor η</th></tr>\n";
  for (const models::ShaftData& s : model.shafts) {
    h += fmt::format(
        "<tr><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td><td>{:.6g}</td><td>{:.6g}"
        "</td><td>{:.4g}</td></tr>\n",
        html_escape(s.id), html_escape(model.discs[static_cast<std::size_t>(s.from)].id),
        s.to == models::kGround ? "ground"
                                : html_escape(model.discs[static_cast<std::size_t>(s.to)].id),
        s.stiffness, s.damping, s.loss_factor);
  }
  h += "</table>\n";
  if (!model.gears.empty()) {
    h += "<table><tr><th class=l>gear</th><th class=l>from</th><th class=l>to</th><th>speed "
         "ratio</th><th class=l>sense</th></tr>\n";
    for (const models::GearData& g : model.gears) {
      h += fmt::format(
          "<tr><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td><td>{:.6g}"
          "</td><td class=l>{}</td></tr>\n",
          html_escape(g.id), html_escape(model.discs[static_cast<std::size_t>(g.from)].id),
          html_escape(model.discs[static_cast<std::size_t>(g.to)].id), g.speed_ratio,
          g.reverses ? "reversed" : "kept");
    }
    h += "</table>\n";
  }
  referred_table(h, model);
  firing_table(h, model);
  h += fmt::format(
      "<p>Speeds of <code>{}</code>: continuous operating range {}, passage range {} (starts "
      "and stops: Campbell list, forced scan, run-up, every-speed limits), rated {} rpm; "
      "load disc <code>{}</code>.</p>\n",
      html_escape(op.reference_disc), html_escape(continuous_text(op)),
      html_escape(passage_text(op)), rpm_text(op.rated_speed),
      html_escape(model.discs[static_cast<std::size_t>(model.load_disc)].id));
}

void modes_section(std::string& h, const models::Model& model, const RunJobResults& r,
                   const ReportFigures& figures) {
  h += "<h2>2. Natural frequencies</h2>\n<table><tr><th>mode</th><th>f Hz</th><th>cpm</th><th "
       "class=l>nodes (shaft @ fraction of its flexibility from its first disc; \"at disc\" within "
       "0.5 % of a disc)</th></tr>\n";
  for (std::size_t i = 0; i < r.modes.modes.size(); ++i) {
    const Mode& m = r.modes.modes[i];
    std::string nodes;
    for (const std::string& n : node_list(model, m))
      nodes += (nodes.empty() ? "" : ", ") + html_escape(n);
    if (m.rigid_body) nodes = "rigid-body mode";
    h += fmt::format("<tr><td>{}</td><td>{:.4f}</td><td>{:.1f}</td><td class=l>{}</td></tr>\n",
                     i + 1, units::rad_per_s_to_hz(m.omega), units::rad_per_s_to_hz(m.omega) * 60,
                     nodes);
  }
  h += "</table>\n";
  figure(h, figures, "modes");
}

void critical_speeds_section(std::string& h, const RunJobResults& r, const ReportFigures& figures) {
  h += "<h2>3. Critical speeds</h2>\n<table><tr><th>mode</th><th>f Hz</th><th>order</th><th>speed "
       "rpm</th><th>relative excitation</th><th class=l>major</th><th class=l>source</th></tr>\n";
  for (const CriticalSpeed& s : r.campbell.critical_speeds) {
    h += fmt::format(
        "<tr><td>{}</td><td>{:.3f}</td><td>{:g}</td><td>{}</td><td>{:.4g}</td><td "
        "class=l>{}</td><td class=l>{}</td></tr>\n",
        s.mode, units::rad_per_s_to_hz(s.omega), s.order, rpm_text(s.speed), s.relative_excitation,
        s.major ? "major" : "", html_escape(s.source));
  }
  h += "</table>\n";
  figure(h, figures, "campbell.svg");
}

/// The part-load cases (analyses.part_load_percent, docs/run.md "Part-load cases"): each case's
/// load and p_mi with its result, then per check the ratio in every case, the worst and the case
/// that governs (RunJobResults::part_load_worst).
void part_load_tables(std::string& h, const models::OperatingSpec& op, const RunJobResults& r) {
  const PartLoadAssessment& first = r.part_load.front();
  h += fmt::format(
      "<h3>Part load (each load in turn)</h3>\n<p>Each case at a constant mean indicated "
      "pressure p<sub>mi</sub> = load × {:.6g} bar (p<sub>mi</sub> of the load line at rated "
      "speed {} rpm), over the continuous range {}, against the normal limits.</p>\n"
      "<table><tr><th>load %</th><th>p<sub>mi</sub> bar</th><th class=l>result</th></tr>\n",
      first.mean_indicated_pressure / first.fraction / units::kBarToPa, rpm_text(op.rated_speed),
      html_escape(continuous_text(op)));
  for (const PartLoadAssessment& p : r.part_load) {
    const bool pass = p.assessment.pass();
    h += fmt::format(
        "<tr><td>{:g}</td><td>{:.4g}</td><td class=l><span class={}>{}</span></td></tr>\n",
        100 * p.fraction, p.mean_indicated_pressure / units::kBarToPa, pass ? "pass" : "fail",
        pass ? "pass" : "FAIL");
  }
  h += "</table>\n<table><tr><th class=l>check</th><th class=l>element</th>";
  for (const PartLoadAssessment& p : r.part_load)
    h += fmt::format("<th>ratio at {:g} %</th>", 100 * p.fraction);
  h += "<th>worst ratio</th><th>governing load %</th><th>at rpm</th></tr>\n";
  for (const PartLoadCase& w : r.part_load_worst) {
    h += fmt::format("<tr><td class=l>{}</td><td class=l>{}</td>", html_escape(w.kind),
                     html_escape(w.element));
    for (const PartLoadAssessment& p : r.part_load) {
      std::string cell = "–";  // the case has no such check
      for (const Check& c : p.assessment.checks) {
        if (c.kind == w.kind && c.element == w.element) cell = ratio_text(c.worst_ratio);
      }
      h += "<td>" + cell + "</td>";
    }
    h += fmt::format("<td class={}>{}</td><td>{:g}</td><td>{}</td></tr>\n",
                     w.pass ? "pass" : "fail", ratio_text(w.worst_ratio), 100 * w.fraction,
                     std::isfinite(w.at_speed) ? rpm_text(w.at_speed) : std::string("–"));
  }
  h += "</table>\n";
}

void assessment_section(std::string& h, const models::OperatingSpec& op, const RunJobResults& r,
                        const ReportTables& tables, const ReportFigures& figures) {
  const Assessment& a = r.assessment;
  h += fmt::format(
      "<h2>4. Assessment</h2>\n<p>Continuous limits over the continuous range {} (scan speeds "
      "{}), outside the barred ranges; every-speed limits over the passage range {} (scan "
      "speeds {}).{}</p>\n",
      html_escape(continuous_text(op)),
      html_escape(rpm_range_text(a.continuous_range.from, a.continuous_range.to)),
      html_escape(passage_text(op)),
      html_escape(rpm_range_text(a.passage_range.from, a.passage_range.to)),
      a.constant_speed ? " No barred range (constant speed): an exceedance of a continuous limit "
                         "fails."
                       : "");
  h += "<table><tr><th class=l>check</th><th class=l>element</th><th class=l>speeds</th><th "
       "class=l>result</th><th>worst ratio</th><th>at rpm</th><th>margin</th><th>peak "
       "ratio</th><th class=l>note</th></tr>\n";
  for (const Check& c : r.assessment.checks) {
    h += fmt::format(
        "<tr><td class=l>{}</td><td class=l>{}</td><td class=l>{}</td><td class=l><span "
        "class={}>{}</span></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td "
        "class=l>{}</td></tr>\n",
        html_escape(c.kind), html_escape(c.element), html_escape(c.speed_range),
        c.pass ? "pass" : "fail", c.pass ? "pass" : "FAIL", ratio_text(c.worst_ratio),
        rpm_text(c.at_speed), std::isfinite(c.worst_ratio) ? margin_text(c.worst_ratio) : "–",
        ratio_text(c.peak_ratio), html_escape(c.note));
  }
  h += "</table>\n<p>Ratio = actual / allowable (&gt; 1 fails); margin = 1 − ratio. Peak ratio: "
       "the largest ratio at any speed, barred ranges included.</p>\n";
  if (r.assessment.barred_ranges.empty()) {
    h += a.constant_speed ? "<p>No barred range (constant speed).</p>\n"
                          : "<p>No barred speed range.</p>\n";
  } else {
    h += "<p>Barred speed ranges (continuous limit exceeded, widened by the margin): ";
    for (std::size_t i = 0; i < r.assessment.barred_ranges.size(); ++i) {
      h += (i ? ", " : "") +
           rpm_range_text(r.assessment.barred_ranges[i].from, r.assessment.barred_ranges[i].to);
    }
    h += ".</p>\n";
  }
  if (!r.misfire.empty()) {
    h += "<h3>Misfire (each cylinder in turn)</h3>\n<table><tr><th class=l>check</th><th "
         "class=l>element</th><th>worst ratio</th><th>cylinder</th><th>at rpm</th></tr>\n";
    for (const MisfireCase& m : r.misfire_worst) {
      h += fmt::format(
          "<tr><td class=l>{}</td><td class=l>{}</td><td class={}>{}</td><td>{}</td><td>{}</td>"
          "</tr>\n",
          html_escape(m.kind), html_escape(m.element), m.pass ? "pass" : "fail",
          std::isfinite(m.worst_ratio) ? ratio_text(m.worst_ratio) : "unbounded",
          html_escape(m.cylinder_name), rpm_text(m.at_speed));
    }
    h += "</table>\n";
  }
  if (!r.part_load.empty()) part_load_tables(h, op, r);
  figure(h, figures, "forced_torque.svg");
  for (const LimitTable& l : tables.limits) {
    figure(h, figures, "limit_" + l.id + ".svg");
    // Under each limit plot the per-order curves of normal firing, then those of the shaft's
    // worst misfire case (plots.cpp).
    figure(h, figures, "orders_" + l.id + ".svg");
    figure(h, figures, "orders_" + l.id + "_misfire.svg");
  }
}

/// The time-domain steady state at rated speed against the frequency domain.
void simulate_section(std::string& h, const models::Model& model, const RunJobResults& r) {
  h += fmt::format(
      "<p>Time-domain steady state at {} rpm after {} working cycles ({}): vibratory "
      "torque against the frequency domain.</p>\n<table><tr><th class=l>shaft</th><th>time "
      "domain N·m</th><th>frequency domain N·m</th><th>difference</th><th>mean torque "
      "N·m</th></tr>\n",
      rpm_text(r.simulate->speed), r.simulate->cycles,
      r.simulate->converged ? "converged" : "NOT converged");
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    const double td = r.simulate->shafts[s].vibratory_torque;
    const double fd = r.rated.shafts[s].vibratory_torque[0];
    h += fmt::format(
        "<tr><td class=l>{}</td><td>{:.6g}</td><td>{:.6g}</td><td>{}</td><td>"
        "{:.6g}</td></tr>\n",
        html_escape(model.shafts[s].id), td, fd,
        fd > 0 ? fmt::format("{:+.3f} %", 100 * (td - fd) / fd) : "–",
        r.simulate->shafts[s].mean_torque);
  }
  h += "</table>\n";
  const SolverStatistics& st = r.simulate->solver;
  if (!st.loss_factor_model.empty()) {
    // The loss factors' time-domain model and its measured deviation at rated
    // speed (the largest of the table above; docs/time-domain.md has it per scenario).
    double worst = 0;
    std::size_t at = 0;
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      const double fd = r.rated.shafts[s].vibratory_torque[0];
      const double d = fd > 0 ? std::abs(r.simulate->shafts[s].vibratory_torque - fd) / fd : 0;
      if (d > worst) {
        worst = d;
        at = s;
      }
    }
    h += fmt::format(
        "<p>Loss factors in the time domain: {}. Largest difference of a shaft's vibratory "
        "torque from the frequency domain at {} rpm: {:.3f} % ({}), excitation at the "
        "actual crank angles included (docs/time-domain.md).</p>\n",
        html_escape(st.loss_factor_model), rpm_text(r.simulate->speed), 100 * worst,
        html_escape(model.shafts[at].id));
  }
  h += fmt::format(
      "<p>CVODE (BDF, Newton, {} linear solver, rtol {:g}): {} steps, {} RHS "
      "evaluations.</p>\n",
      html_escape(st.linear_solver), st.relative_tolerance, st.counts.steps,
      st.counts.rhs_evaluations);
  // The time domain integrates a reduced model when FE shafts are reduced: say so, with what
  // was kept (docs/time-domain.md "Reduced FE shafts"; analyses.fe_reduction turns it off).
  for (const ReducedShaft& rs : st.reduced_shafts) {
    h += fmt::format(
        "<p>FE shaft {} reduced in the time domain (Craig–Bampton, scenario key "
        "analyses.fe_reduction): {} inner nodes → {} fixed-interface modes up to {:.5g} Hz "
        "(cutoff {:.5g} Hz, first omitted {:.5g} Hz); the omitted modes enter by their static "
        "part and the inner nodes are recovered with their residual flexibility.</p>\n",
        html_escape(rs.id), rs.inner_nodes, rs.modes, units::rad_per_s_to_hz(rs.highest_kept),
        units::rad_per_s_to_hz(st.fe_cutoff), units::rad_per_s_to_hz(rs.first_omitted));
  }
}

/// The run-up's peaks against the steady-state maxima.
void runup_section(std::string& h, const models::Model& model, const models::OperatingSpec& op,
                   const RunJobResults& r, const ReportFigures& figures) {
  h += fmt::format(
      "<p>Run-up over the passage range {} → {} rpm in {:.1f} s. Peak vibratory torque per shaft "
      "(time domain) against the steady-state maximum:</p>\n<table><tr><th "
      "class=l>shaft</th><th>run-up peak N·m</th><th>at rpm</th><th>steady-state "
      "max N·m</th></tr>\n",
      rpm_text(op.passage_from()), rpm_text(op.passage_to()), r.runup->duration);
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    h += fmt::format("<tr><td class=l>{}</td><td>{:.6g}</td><td>{}</td><td>{:.6g}</td></tr>\n",
                     html_escape(model.shafts[s].id), r.runup->shafts[s].peak,
                     rpm_text(r.runup->shafts[s].peak_speed),
                     r.forced.shafts[s].vibratory_torque.maxCoeff());
  }
  h += "</table>\n";
  figure(h, figures, "runup.svg");
}

void assumptions_section(std::string& h, const RunJobResults& r,
                         const std::vector<std::string>& notes) {
  const std::size_t nv = r.forced.speeds.size();
  // After "6. Transient cases" when the job has some (transient_section.cpp).
  h += fmt::format("<h2>{}. Assumptions, methods and rules used</h2>\n<ul>\n",
                   r.transient_cases.empty() ? 6 : 7);
  h += fmt::format(
      "<li>Forced response: {} speeds {}, {} orders up to {:g} per "
      "reference revolution, phase-correct synthesis over {:g} revolution(s) "
      "(extremes exact to 1.1e-10·Σ|T̂|, docs/frequency-domain.md).</li>\n",
      nv, nv ? rpm_range_text(r.forced.speeds.front(), r.forced.speeds.back()) : std::string("–"),
      r.forced.orders.size(), r.forced.orders.empty() ? 0.0 : r.forced.orders.back(),
      r.forced.revolutions_per_cycle);
  h += "<li>Mean torques: the engine's mean torque absorbed at the load disc (static load "
       "case).</li>\n";
  for (const std::string& a : r.assessment.assumptions) h += "<li>" + html_escape(a) + "</li>\n";
  for (const std::string& n : r.notes) h += "<li>" + html_escape(n) + "</li>\n";
  for (const std::string& n : notes) h += "<li>" + html_escape(n) + "</li>\n";
  h +=
      "<li>Rules: IACS UR M68 τ_C(λ), τ_T(λ) with C_D and C_K (docs/references.md §1.3); coupling, "
      "generator and damper limits as given in the scenario's <code>limits</code> "
      "(docs/assessment.md lists formulas, sources and the values marked unverified).</li>\n";
  h += "</ul>\n<p>Data of every curve: the CSV files next to this report.</p>\n</body></html>\n";
}

}  // namespace

void html_figure(std::string& h, const ReportFigures& figures, const std::string& name) {
  figure(h, figures, name);
}

std::string report_html(const models::Model& model, const models::OperatingSpec& operating,
                        const RunJobResults& r, const ReportTables& tables,
                        const ReportFigures& figures, const std::vector<std::string>& notes) {
  std::string h;
  head(h, model, r);
  model_section(h, model, operating);
  modes_section(h, model, r, figures);
  critical_speeds_section(h, r, figures);
  assessment_section(h, operating, r, tables, figures);
  coupling_section(h, model, r);  // catalogue couplings only (coupling_section.hpp)
  h += "<h2>5. Steady state at rated speed and run-up</h2>\n";
  figure(h, figures, "rated_cycle.svg");
  if (r.simulate) simulate_section(h, model, r);
  if (r.runup) runup_section(h, model, operating, r, figures);
  passage_section(h, operating, r);  // the passages' transient checks (passage_section.hpp)
  figure(h, figures, "cyclic_irregularity.svg");
  transient_section(h, model, r, figures);  // transient cases only (transient_section.hpp)
  assumptions_section(h, r, notes);
  return h;
}

}  // namespace torsim::engine
