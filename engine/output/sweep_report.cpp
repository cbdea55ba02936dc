/// \file
/// The files of `torsim sweep` (engine/output/sweep_report.hpp; docs/sweep.md): the
/// cases table, the worst case per check, the tolerance envelopes with the limit curves, the
/// gnuplot plots, report.html and sweep.json (last). Everything is a function of the case
/// results in case order, so the files are the same for any number of threads or ranks; the
/// gnuplot script names its files relative to DIR (it runs there), so nothing depends on DIR.

#include "engine/output/sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/assessment/assessment.hpp"
#include "engine/jobs/run_job.hpp"
#include "engine/jobs/sweep_run.hpp"
#include "engine/output/report/report_files.hpp"
#include "models/core/units.hpp"
#include "models/core/version.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/study.hpp"

namespace torsim::engine {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

double rpm(double rad_per_s) {
  return units::rad_per_s_to_rpm(rad_per_s);
}

/// CSV number: shortest round-trip form; empty for NaN, "inf" for +∞ (an unbounded ratio).
std::string num(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

Json jnum(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// A check across the cases: where it is worst and how often it fails.
struct CheckSummary {
  std::string kind;
  std::string element;
  double worst_ratio = -std::numeric_limits<double>::infinity();
  double at_speed = std::numeric_limits<double>::quiet_NaN();
  std::size_t worst_case = 0;
  std::size_t failing = 0;
  std::size_t present = 0;  ///< cases that have the check (barred_range only where barred).
};

/// A limited element's envelope plot: the quantity and its limit curves.
struct EnvelopePlot {
  std::string id;
  std::string quantity;   ///< axis label
  std::string kind;       ///< "torque" or "stress"
  std::size_t curve = 0;  ///< index into the torque or stress envelopes
  std::vector<std::pair<std::string, std::vector<double>>> limits;
};

/// The output directory and the files written to it, in order.
struct SweepDir {
  std::string dir;
  std::vector<std::string> files;

  void write(const std::string& name, const std::string& text) {
    write_file_atomically((fs::path(dir) / name).string(), text);
    files.push_back(name);
  }
};

/// The checks across the cases, columns in order of first appearance.
struct CheckTable {
  std::vector<CheckSummary> checks;
  std::map<std::pair<std::string, std::string>, std::size_t> column;
};

CheckTable summarize_checks(const std::vector<CaseResult>& cases) {
  CheckTable t;
  for (const CaseResult& r : cases) {
    for (const CaseCheck& c : r.checks) {
      auto [it, inserted] = t.column.emplace(std::make_pair(c.kind, c.element), t.checks.size());
      if (inserted) t.checks.push_back({c.kind, c.element});
      CheckSummary& s = t.checks[it->second];
      ++s.present;
      s.failing += c.pass ? 0 : 1;
      if (c.worst_ratio > s.worst_ratio) {  // ties: the lowest case index
        s.worst_ratio = c.worst_ratio;
        s.at_speed = c.at_speed;
        s.worst_case = r.index;
      }
    }
  }
  return t;
}

/// cases.csv and cases.json: every case with its parameters and check ratios.
void write_cases(const SweepPlan& plan, const std::vector<CaseResult>& cases,
                 const CheckTable& table, SweepDir& out) {
  const std::vector<CheckSummary>& checks = table.checks;
  std::string csv = "case";
  for (const SweepVariation& v : plan.variations) csv += "," + csv_field(v.name);
  csv += ",misfire_cylinder";
  for (const CheckSummary& c : checks) csv += "," + csv_field(c.kind + ":" + c.element);
  csv += ",worst_ratio,pass\n";
  Json arr = Json::array();
  for (const CaseResult& r : cases) {
    const SweepCase c = sweep_case(plan, r.index);
    csv += fmt::format("{}", r.index);
    Json j;
    j["case"] = r.index;
    Json params = Json::object();
    for (std::size_t v = 0; v < plan.variations.size(); ++v) {
      csv += fmt::format(",{}", num(c.values[v]));
      params[plan.variations[v].name] = c.values[v];
    }
    j["parameters"] = params;
    j["misfire_cylinder"] = misfire_cylinder_json(plan, c);
    csv += "," + csv_field(misfire_cylinder_text(plan, c));
    std::vector<const CaseCheck*> row(checks.size(), nullptr);
    for (const CaseCheck& k : r.checks) row[table.column.at({k.kind, k.element})] = &k;
    Json jc = Json::array();
    for (const CaseCheck* k : row) {
      csv += fmt::format(",{}", k ? num(k->worst_ratio) : std::string());
      if (!k) continue;
      Json e;
      e["kind"] = k->kind;
      e["element"] = k->element;
      e["pass"] = k->pass;
      e["worst_ratio"] = jnum(k->worst_ratio);
      e["at_rpm"] = jnum(rpm(k->at_speed));
      jc.push_back(e);
    }
    j["checks"] = jc;
    j["worst_ratio"] = jnum(r.worst_ratio());
    j["pass"] = r.pass();
    csv += "," + num(r.worst_ratio()) + (r.pass() ? ",1\n" : ",0\n");
    arr.push_back(j);
  }
  out.write("cases.csv", csv);
  Json j;
  j["torsim_sweep"] = 1;
  j["variations"] = Json::array();
  for (const SweepVariation& v : plan.variations) {
    j["variations"].push_back({{"name", v.name}, {"pointer", v.pointer.text}});
  }
  j["cases"] = arr;
  out.write("cases.json", j.dump(1) + "\n");
}

/// worst_cases.csv: the worst case per check. Returns the same rows for sweep.json.
Json write_worst_cases(const SweepPlan& plan, const std::vector<CheckSummary>& checks,
                       SweepDir& out) {
  Json worst = Json::array();
  std::string csv = "kind,element,worst_ratio,at_rpm,case";
  for (const SweepVariation& v : plan.variations) csv += "," + csv_field(v.name);
  csv += ",misfire_cylinder,failing_cases,cases_with_check\n";
  for (const CheckSummary& s : checks) {
    const SweepCase c = sweep_case(plan, s.worst_case);
    csv += fmt::format("{},{},{},{},{}", csv_field(s.kind), csv_field(s.element),
                       num(s.worst_ratio), num(rpm(s.at_speed)), s.worst_case);
    Json j;
    j["kind"] = s.kind;
    j["element"] = s.element;
    j["pass"] = s.failing == 0;
    j["worst_ratio"] = jnum(s.worst_ratio);
    j["at_rpm"] = jnum(rpm(s.at_speed));
    j["case"] = s.worst_case;
    Json params = Json::object();
    for (std::size_t v = 0; v < plan.variations.size(); ++v) {
      csv += fmt::format(",{}", num(c.values[v]));
      params[plan.variations[v].name] = c.values[v];
    }
    j["parameters"] = params;
    j["misfire_cylinder"] = misfire_cylinder_json(plan, c);
    j["failing_cases"] = s.failing;
    j["cases_with_check"] = s.present;
    csv +=
        fmt::format(",{},{},{}\n", csv_field(misfire_cylinder_text(plan, c)), s.failing, s.present);
    worst.push_back(j);
  }
  out.write("worst_cases.csv", csv);
  return worst;
}

/// The tolerance envelopes: min and max over the cases at every speed, of the vibratory torque
/// of every shaft and of the nominal stress of every stress shaft.
struct Envelopes {
  std::vector<std::vector<double>> tmin, tmax, smin, smax;
};

std::vector<double> envelope(const std::vector<CaseResult>& cases, std::size_t nv, bool stress,
                             std::size_t curve, bool upper) {
  std::vector<double> e(nv, std::numeric_limits<double>::quiet_NaN());
  for (const CaseResult& r : cases) {
    const std::vector<double>& v = stress ? r.stress[curve] : r.torque[curve];
    for (std::size_t i = 0; i < nv && i < v.size(); ++i) {
      if (std::isnan(v[i])) continue;
      if (std::isnan(e[i]) || (upper ? v[i] > e[i] : v[i] < e[i])) e[i] = v[i];
    }
  }
  return e;
}

Envelopes envelopes(const SweepLayout& layout, const std::vector<CaseResult>& cases) {
  const std::size_t nv = layout.speeds.size();
  Envelopes env;
  for (std::size_t s = 0; s < layout.shafts.size(); ++s) {
    env.tmin.push_back(envelope(cases, nv, false, s, false));
    env.tmax.push_back(envelope(cases, nv, false, s, true));
  }
  for (std::size_t k = 0; k < layout.stress_shafts.size(); ++k) {
    env.smin.push_back(envelope(cases, nv, true, k, false));
    env.smax.push_back(envelope(cases, nv, true, k, true));
  }
  return env;
}

/// envelopes.csv: every envelope, torque in N·m, stress in MPa.
void write_envelopes(const SweepLayout& layout, const std::vector<double>& speeds_rpm,
                     const Envelopes& env, SweepDir& out) {
  std::string csv = "speed_rpm";
  for (const std::string& id : layout.shafts)
    csv += fmt::format(",{0}_torque_min_nm,{0}_torque_max_nm", id);
  for (std::size_t s : layout.stress_shafts)
    csv += fmt::format(",{0}_stress_min_mpa,{0}_stress_max_mpa", layout.shafts[s]);
  csv += "\n";
  for (std::size_t i = 0; i < layout.speeds.size(); ++i) {
    csv += num(speeds_rpm[i]);
    for (std::size_t s = 0; s < layout.shafts.size(); ++s)
      csv += fmt::format(",{},{}", num(env.tmin[s][i]), num(env.tmax[s][i]));
    for (std::size_t k = 0; k < layout.stress_shafts.size(); ++k)
      csv += fmt::format(",{},{}", num(env.smin[k][i] / 1e6), num(env.smax[k][i] / 1e6));
    csv += "\n";
  }
  out.write("envelopes.csv", csv);
}

/// A limited shaft's plot: the stress envelope where the limit is a stress (IACS M68 or an
/// allowable stress) and the shaft has a stress section, else the torque envelope.
EnvelopePlot shaft_plot(const std::string& id, const models::ShaftLimit& l, std::size_t si,
                        const SweepLayout& layout) {
  const std::size_t nv = layout.speeds.size();
  EnvelopePlot p;
  p.id = id;
  const auto k = std::find(layout.stress_shafts.begin(), layout.stress_shafts.end(), si);
  const bool stress = (l.rule == models::ShaftRule::kIacsM68 || l.allowable_stress) &&
                      k != layout.stress_shafts.end();
  if (stress) {
    p.kind = "stress";
    p.curve = static_cast<std::size_t>(k - layout.stress_shafts.begin());
    const StressSection& where = layout.stress_section[p.curve];
    p.quantity = fmt::format("vibratory stress [MPa], {}", where.label);
    if (l.rule == models::ShaftRule::kIacsM68) {
      // The limit curves of the section shown (its own C_D).
      const LimitCurves lc = m68_limit_curves({l.tensile_strength, l.ck, where.outer_diameter},
                                              layout.speeds, layout.rated_speed);
      std::vector<double> c, t;
      for (double x : lc.tau_c) c.push_back(x / 1e6);
      for (double x : lc.tau_t) t.push_back(x / 1e6);
      p.limits.emplace_back("tau_C (M68 continuous)", c);
      p.limits.emplace_back("tau_T (M68 transient)", t);
    }
    if (l.allowable_stress)
      p.limits.emplace_back("allowable", std::vector<double>(nv, *l.allowable_stress / 1e6));
  } else {
    p.kind = "torque";
    p.quantity = "vibratory torque [N·m]";
    p.curve = si;
    if (l.allowable_torque)
      p.limits.emplace_back("allowable", std::vector<double>(nv, *l.allowable_torque));
  }
  return p;
}

/// The limited elements: envelope with the limit curves of the base scenario (shafts, then
/// couplings).
std::vector<EnvelopePlot> limited_elements(const models::LimitsSpec& limits,
                                           const SweepLayout& layout) {
  const std::size_t nv = layout.speeds.size();
  std::vector<EnvelopePlot> limited;
  for (const auto& [id, l] : limits.shafts) {
    const auto s = std::find(layout.shafts.begin(), layout.shafts.end(), id);
    if (s == layout.shafts.end()) continue;
    const std::size_t si = static_cast<std::size_t>(s - layout.shafts.begin());
    limited.push_back(shaft_plot(id, l, si, layout));
  }
  for (const auto& [id, l] : limits.couplings) {
    const auto s = std::find(layout.shafts.begin(), layout.shafts.end(), id);
    if (s == layout.shafts.end()) continue;
    EnvelopePlot p;
    p.id = id;
    p.kind = "torque";
    p.quantity = "vibratory torque [N·m]";
    p.curve = static_cast<std::size_t>(s - layout.shafts.begin());
    if (l.tkw) p.limits.emplace_back("T_KW (at 10 Hz)", std::vector<double>(nv, *l.tkw));
    if (l.tkmax) p.limits.emplace_back("T_Kmax", std::vector<double>(nv, *l.tkmax));
    limited.push_back(std::move(p));
  }
  return limited;
}

/// limit_<id>.csv: a limited element's envelope with its limits.
void write_limits(const std::vector<EnvelopePlot>& limited, const Envelopes& env,
                  const std::vector<double>& speeds_rpm, SweepDir& out) {
  for (const EnvelopePlot& p : limited) {
    const bool stress = p.kind == "stress";
    const double scale = stress ? 1e-6 : 1.0;
    const std::vector<double>& lo = stress ? env.smin[p.curve] : env.tmin[p.curve];
    const std::vector<double>& hi = stress ? env.smax[p.curve] : env.tmax[p.curve];
    std::string csv = "speed_rpm,envelope_min,envelope_max";
    for (const auto& [name, values] : p.limits) csv += fmt::format(",{}", csv_field(name));
    csv += "\n";
    for (std::size_t i = 0; i < speeds_rpm.size(); ++i) {
      csv += fmt::format("{},{},{}", num(speeds_rpm[i]), num(lo[i] * scale), num(hi[i] * scale));
      for (const auto& [name, values] : p.limits) csv += fmt::format(",{}", num(values[i]));
      csv += "\n";
    }
    out.write("limit_" + p.id + ".csv", csv);
  }
}

/// The envelope figures: (file, caption) in plot order, whether gnuplot drew them, why not.
struct Figures {
  std::vector<std::pair<std::string, std::string>> figures;
  bool drawn = false;
  std::string why = "plots not drawn (disabled)";
};

/// plots.gp (one envelope_<id>.svg per limited element) and, if `plots`, the SVGs by gnuplot;
/// a note when they are not drawn.
Figures write_plots(const std::vector<EnvelopePlot>& limited, const std::string& ref,
                    std::size_t n_cases, bool plots, SweepDir& out,
                    std::vector<std::string>& notes) {
  Figures f;
  std::string gp =
      "set datafile separator ','\nset datafile missing ''\nset grid\nset key outside right\n"
      "set offsets 0, 0, graph 0.08, 0\n";
  for (const EnvelopePlot& p : limited) {
    const std::string name = "envelope_" + p.id + ".svg";
    const std::string data = gp_string("limit_" + p.id + ".csv");
    gp += "set terminal svg size 900,440 noenhanced font 'Helvetica,12' background rgb 'white'\n";
    gp += "set output " + gp_string(name) + "\n";
    gp += fmt::format(
        "set title {}\nset xlabel 'speed of {} [rpm]'\nset ylabel {}\n"
        "plot {} skip 1 using 1:2:3 with filledcurves fc rgb '#9ecae1' fs solid 0.6 title "
        "'envelope of {} cases', {} skip 1 using 1:3 with lines lw 2 lc rgb '#1f5fa8' title "
        "'max', {} skip 1 using 1:2 with lines lw 1 lc rgb '#1f5fa8' title 'min'",
        gp_string(p.id + ": " + p.quantity + ", tolerance envelope over the sweep"), ref,
        gp_string(p.quantity), data, n_cases, data, data);
    for (std::size_t i = 0; i < p.limits.size(); ++i) {
      gp += fmt::format(", {} skip 1 using 1:{} with lines lw 2 dt {} lc {} title {}", data, i + 4,
                        i + 2, i + 3, gp_string(p.limits[i].first));
    }
    gp += "\n";
    f.figures.emplace_back(name, p.id + ": " + p.quantity +
                                     ", min and max over all cases at every speed, with the "
                                     "limits of the base scenario (dashed).");
  }
  out.write("plots.gp", gp);
  if (plots && !limited.empty()) {
    f.drawn =
        run_gnuplot(out.dir, "plots.gp", "gnuplot.log", "envelopes.csv holds every curve", f.why);
    if (f.drawn) {
      for (const auto& fig : f.figures) out.files.push_back(fig.first);
    }
  }
  if (!f.drawn && !limited.empty()) notes.push_back(f.why);
  return f;
}

/// report.html: the title, what was swept and the verdict.
std::string html_summary(const SweepPlan& plan, std::size_t n_cases,
                         const std::vector<double>& speeds_rpm, std::size_t failing_cases) {
  const bool all_pass = failing_cases == 0;
  std::string h;
  h += html_head(plan.name + " — parameter sweep");
  h += "<h1>" + html_escape(plan.name) + "</h1>\n";
  h += fmt::format(
      "<p>Parameter sweep by torsim {} of <code>{}</code> over <code>{}</code>: {} cases, "
      "each the forced scan over {:.0f}–{:.0f} rpm ({} speeds) and the assessment against the "
      "scenario's limits.</p>\n",
      kVersion, html_escape(plan.file), html_escape(plan.scenario_file), n_cases,
      speeds_rpm.front(), speeds_rpm.back(), speeds_rpm.size());
  if (!plan.description.empty()) h += "<p>" + html_escape(plan.description) + "</p>\n";
  h += fmt::format("<p class=\"verdict {}\">{}</p>\n", all_pass ? "pass" : "fail",
                   all_pass ? fmt::format("Every check passes in all {} cases", n_cases)
                            : fmt::format("{} of {} cases fail a check", failing_cases, n_cases));
  return h;
}

/// report.html: the variations (with the range the cases took) and how the cases were formed.
std::string html_variations(const SweepPlan& plan, const std::vector<CaseResult>& cases) {
  std::string h;
  h += "<h2>Variations</h2>\n<table><tr><th class=\"l\">name</th><th class=\"l\">pointer</th>"
       "<th class=\"l\">kind</th><th>min</th><th>max</th></tr>\n";
  for (std::size_t v = 0; v < plan.variations.size(); ++v) {
    const SweepVariation& var = plan.variations[v];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const CaseResult& r : cases) {
      const double x = sweep_case(plan, r.index).values[v];
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const std::string kind =
        var.kind == VariationKind::kGrid ? fmt::format("grid, {} values", var.values.size())
        : var.kind == VariationKind::kNormal
            ? fmt::format("normal μ = {:.6g}, σ = {:.6g}{}", var.mean, var.sd,
                          std::isfinite(var.min) || std::isfinite(var.max)
                              ? fmt::format(", within [{:.6g}, {:.6g}]", var.min, var.max)
                              : std::string())
            : fmt::format("uniform on [{:.6g}, {:.6g}]", var.min, var.max);
    h += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\"><code>{}</code></td><td class=\"l\">{}</td>"
        "<td>{:.6g}</td><td>{:.6g}</td></tr>\n",
        html_escape(var.name), html_escape(var.pointer.text), html_escape(kind), lo, hi);
  }
  h += "</table>\n";
  h += fmt::format(
      "<p>Misfire: {}. Cases: grid product ({}) × Monte Carlo samples ({}) × misfire cases ({})"
      "{}.</p>\n",
      plan.misfire == MisfireMode::kNone   ? "none (the scenario's own engine.misfire)"
      : plan.misfire == MisfireMode::kEach ? "each cylinder misfiring in turn"
                                           : "normal firing and each cylinder misfiring in turn",
      plan.grid_cases, plan.samples, plan.misfire_cylinders.size(),
      plan.random_values.empty() ? "" : fmt::format(", seed {}", plan.seed));
  return h;
}

/// report.html: the worst case per check.
std::string html_worst_cases(const SweepPlan& plan, const std::vector<CheckSummary>& checks) {
  std::string h;
  h += "<h2>Worst case per check</h2>\n<table><tr><th class=\"l\">check</th><th "
       "class=\"l\">element</th><th>worst ratio</th><th>at rpm</th><th>case</th><th "
       "class=\"l\">parameters</th><th>failing cases</th></tr>\n";
  for (const CheckSummary& s : checks) {
    h += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"{}\">{}</td><td>{}</td>"
        "<td>{}</td><td class=\"l\">{}</td><td>{} of {}</td></tr>\n",
        html_escape(s.kind), html_escape(s.element), s.failing ? "fail" : "pass",
        std::isfinite(s.worst_ratio) ? fmt::format("{:.3f}", s.worst_ratio) : "unbounded",
        std::isfinite(s.at_speed) ? fmt::format("{:.1f}", rpm(s.at_speed)) : "-", s.worst_case,
        html_escape(describe_case(plan, sweep_case(plan, s.worst_case))), s.failing, s.present);
  }
  h += "</table>\n<p>Ratio = actual / allowable over the operating range (outside permitted "
       "barred ranges for continuous limits), as in the <code>run</code> report.</p>\n";
  return h;
}

/// report.html: the envelope figures (inlined SVGs), or why they are missing.
std::string html_envelopes(const Figures& f, const std::string& dir) {
  std::string h;
  h += "<h2>Tolerance envelopes</h2>\n";
  if (f.drawn) {
    for (const auto& [file, caption] : f.figures) {
      h += "<figure>" + read_svg((fs::path(dir) / file).string()) + "<figcaption>" +
           html_escape(caption) + "</figcaption></figure>\n";
    }
  } else {
    h += "<p>Plots not drawn: " + html_escape(f.why) +
         "; envelopes.csv and limit_*.csv hold the "
         "curves.</p>\n";
  }
  return h;
}

/// report.html: the summary, variations, worst cases, envelopes and the list of files.
void write_report_html(const SweepPlan& plan, const std::vector<CaseResult>& cases,
                       const std::vector<CheckSummary>& checks,
                       const std::vector<double>& speeds_rpm, std::size_t failing_cases,
                       const Figures& figures, SweepDir& out) {
  std::string h = html_summary(plan, cases.size(), speeds_rpm, failing_cases);
  h += html_variations(plan, cases);
  h += html_worst_cases(plan, checks);
  h += html_envelopes(figures, out.dir);
  h += "<h2>Files</h2>\n<p>cases.csv and cases.json (every case with its parameters and check "
       "ratios), worst_cases.csv, envelopes.csv (min and max of the vibratory torque of every "
       "shaft and of the nominal stress where there is one), limit_&lt;id&gt;.csv (envelope with "
       "the limits), sweep.json (summary), sweep.checkpoint (finished cases, for resuming).</p>\n";
  h += "</body></html>\n";
  out.write("report.html", h);
}

/// sweep.json (written last; its file list includes itself): the summary of the sweep.
void write_sweep_json(const SweepPlan& plan, std::size_t n_cases, std::size_t failing_cases,
                      const std::vector<double>& speeds_rpm, const Json& worst,
                      const std::vector<std::string>& notes, SweepDir& out) {
  out.files.push_back("sweep.json");
  Json j;
  j["torsim_sweep"] = 1;
  j["name"] = plan.name;
  j["sweep"] = plan.file;
  j["scenario"] = plan.scenario_file;
  j["hash"] = plan.hash;
  j["complete"] = true;
  j["cases"] = n_cases;
  j["failing_cases"] = failing_cases;
  j["pass"] = failing_cases == 0;
  j["speed_grid"] = {{"from_rpm", speeds_rpm.front()},
                     {"to_rpm", speeds_rpm.back()},
                     {"speeds", speeds_rpm.size()}};
  j["worst_cases"] = worst;
  j["notes"] = notes;
  j["files"] = out.files;
  write_file_atomically((fs::path(out.dir) / "sweep.json").string(), j.dump(1) + "\n");
}

}  // namespace

std::vector<std::string> write_sweep_outputs(const SweepPlan& plan, const SweepLayout& layout,
                                             const std::vector<CaseResult>& cases,
                                             const std::string& dir, bool plots,
                                             std::vector<std::string>& notes) {
  SweepDir out{dir, {}};
  // The base scenario's study (its model was built by load_sweep): limits and reference disc.
  const models::Study base =
      models::study_of(models::parse_scenario(plan.base.dump(), plan.scenario_file));
  const CheckTable table = summarize_checks(cases);
  std::size_t failing_cases = 0;
  for (const CaseResult& r : cases) failing_cases += r.pass() ? 0 : 1;
  std::vector<double> speeds_rpm;
  for (double s : layout.speeds) speeds_rpm.push_back(rpm(s));

  write_cases(plan, cases, table, out);
  const Json worst = write_worst_cases(plan, table.checks, out);
  const Envelopes env = envelopes(layout, cases);
  write_envelopes(layout, speeds_rpm, env, out);
  const std::vector<EnvelopePlot> limited = limited_elements(base.limits, layout);
  write_limits(limited, env, speeds_rpm, out);
  const Figures figures =
      write_plots(limited, base.operating->reference_disc, cases.size(), plots, out, notes);
  write_report_html(plan, cases, table.checks, speeds_rpm, failing_cases, figures, out);
  write_sweep_json(plan, cases.size(), failing_cases, speeds_rpm, worst, notes, out);
  return out.files;
}

}  // namespace torsim::engine
