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

}  // namespace

std::vector<std::string> write_sweep_outputs(const SweepPlan& plan, const SweepLayout& layout,
                                             const std::vector<CaseResult>& cases,
                                             const std::string& dir, bool plots,
                                             std::vector<std::string>& notes) {
  std::vector<std::string> files;
  const auto write = [&](const std::string& name, const std::string& text) {
    write_file_atomically((fs::path(dir) / name).string(), text);
    files.push_back(name);
  };
  const std::size_t nv = layout.speeds.size();
  const models::Model base =
      models::build_model(models::parse_scenario(plan.base.dump(), plan.scenario_file));

  // ---- checks across cases (columns in order of first appearance) ----
  std::vector<CheckSummary> checks;
  std::map<std::pair<std::string, std::string>, std::size_t> column;
  for (const CaseResult& r : cases) {
    for (const CaseCheck& c : r.checks) {
      auto [it, inserted] = column.emplace(std::make_pair(c.kind, c.element), checks.size());
      if (inserted) checks.push_back({c.kind, c.element});
      CheckSummary& s = checks[it->second];
      ++s.present;
      s.failing += c.pass ? 0 : 1;
      if (c.worst_ratio > s.worst_ratio) {  // ties: the lowest case index
        s.worst_ratio = c.worst_ratio;
        s.at_speed = c.at_speed;
        s.worst_case = r.index;
      }
    }
  }
  std::size_t failing_cases = 0;
  for (const CaseResult& r : cases) failing_cases += r.pass() ? 0 : 1;

  // ---- cases.csv and cases.json ----
  {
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
        csv += "," + num(c.values[v]);
        params[plan.variations[v].name] = c.values[v];
      }
      j["parameters"] = params;
      j["misfire_cylinder"] = c.misfire_cylinder;
      csv += fmt::format(",{}", c.misfire_cylinder);
      std::vector<const CaseCheck*> row(checks.size(), nullptr);
      for (const CaseCheck& k : r.checks) row[column.at({k.kind, k.element})] = &k;
      Json jc = Json::array();
      for (const CaseCheck* k : row) {
        csv += "," + (k ? num(k->worst_ratio) : std::string());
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
    write("cases.csv", csv);
    Json j;
    j["torsim_sweep"] = 1;
    j["variations"] = Json::array();
    for (const SweepVariation& v : plan.variations) {
      j["variations"].push_back({{"name", v.name}, {"pointer", v.pointer.text}});
    }
    j["cases"] = arr;
    write("cases.json", j.dump(1) + "\n");
  }

  // ---- worst case per check ----
  Json worst = Json::array();
  {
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
        csv += "," + num(c.values[v]);
        params[plan.variations[v].name] = c.values[v];
      }
      j["parameters"] = params;
      j["misfire_cylinder"] = c.misfire_cylinder;
      j["failing_cases"] = s.failing;
      j["cases_with_check"] = s.present;
      csv += fmt::format(",{},{},{}\n", c.misfire_cylinder, s.failing, s.present);
      worst.push_back(j);
    }
    write("worst_cases.csv", csv);
  }

  // ---- envelopes: min and max over the cases at every speed ----
  const auto envelope = [&](bool stress, std::size_t curve, bool upper) {
    std::vector<double> e(nv, std::numeric_limits<double>::quiet_NaN());
    for (const CaseResult& r : cases) {
      const std::vector<double>& v = stress ? r.stress[curve] : r.torque[curve];
      for (std::size_t i = 0; i < nv && i < v.size(); ++i) {
        if (std::isnan(v[i])) continue;
        if (std::isnan(e[i]) || (upper ? v[i] > e[i] : v[i] < e[i])) e[i] = v[i];
      }
    }
    return e;
  };
  std::vector<std::vector<double>> tmin, tmax, smin, smax;
  for (std::size_t s = 0; s < layout.shafts.size(); ++s) {
    tmin.push_back(envelope(false, s, false));
    tmax.push_back(envelope(false, s, true));
  }
  for (std::size_t k = 0; k < layout.stress_shafts.size(); ++k) {
    smin.push_back(envelope(true, k, false));
    smax.push_back(envelope(true, k, true));
  }
  std::vector<double> speeds_rpm;
  for (double s : layout.speeds) speeds_rpm.push_back(rpm(s));
  {
    std::string csv = "speed_rpm";
    for (const std::string& id : layout.shafts)
      csv += fmt::format(",{0}_torque_min_nm,{0}_torque_max_nm", id);
    for (std::size_t s : layout.stress_shafts)
      csv += fmt::format(",{0}_stress_min_mpa,{0}_stress_max_mpa", layout.shafts[s]);
    csv += "\n";
    for (std::size_t i = 0; i < nv; ++i) {
      csv += num(speeds_rpm[i]);
      for (std::size_t s = 0; s < layout.shafts.size(); ++s)
        csv += "," + num(tmin[s][i]) + "," + num(tmax[s][i]);
      for (std::size_t k = 0; k < layout.stress_shafts.size(); ++k)
        csv += "," + num(smin[k][i] / 1e6) + "," + num(smax[k][i] / 1e6);
      csv += "\n";
    }
    write("envelopes.csv", csv);
  }

  // ---- limited elements: envelope with the limit curves of the base scenario ----
  std::vector<EnvelopePlot> limited;
  for (const auto& [id, l] : base.limits.shafts) {
    const auto s = std::find(layout.shafts.begin(), layout.shafts.end(), id);
    if (s == layout.shafts.end()) continue;
    const std::size_t si = static_cast<std::size_t>(s - layout.shafts.begin());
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
    limited.push_back(std::move(p));
  }
  for (const auto& [id, l] : base.limits.couplings) {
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
  for (const EnvelopePlot& p : limited) {
    const bool stress = p.kind == "stress";
    const double scale = stress ? 1e-6 : 1.0;
    const std::vector<double>& lo = stress ? smin[p.curve] : tmin[p.curve];
    const std::vector<double>& hi = stress ? smax[p.curve] : tmax[p.curve];
    std::string csv = "speed_rpm,envelope_min,envelope_max";
    for (const auto& [name, values] : p.limits) csv += "," + csv_field(name);
    csv += "\n";
    for (std::size_t i = 0; i < nv; ++i) {
      csv += fmt::format("{},{},{}", num(speeds_rpm[i]), num(lo[i] * scale), num(hi[i] * scale));
      for (const auto& [name, values] : p.limits) csv += fmt::format(",{}", num(values[i]));
      csv += "\n";
    }
    write("limit_" + p.id + ".csv", csv);
  }

  // ---- plots ----
  std::vector<std::pair<std::string, std::string>> figures;
  std::string gp =
      "set datafile separator ','\nset datafile missing ''\nset grid\nset key outside right\n"
      "set offsets 0, 0, graph 0.08, 0\n";
  const std::string ref = base.operating->reference_disc;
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
        gp_string(p.quantity), data, cases.size(), data, data);
    for (std::size_t i = 0; i < p.limits.size(); ++i) {
      gp += fmt::format(", {} skip 1 using 1:{} with lines lw 2 dt {} lc {} title {}", data, i + 4,
                        i + 2, i + 3, gp_string(p.limits[i].first));
    }
    gp += "\n";
    figures.emplace_back(name, p.id + ": " + p.quantity +
                                   ", min and max over all cases at every speed, with the limits "
                                   "of the base scenario (dashed).");
  }
  write("plots.gp", gp);
  bool drawn = false;
  std::string why = "plots not drawn (disabled)";
  if (plots && !limited.empty()) {
    drawn = run_gnuplot(dir, "plots.gp", "gnuplot.log", "envelopes.csv holds every curve", why);
    if (drawn) {
      for (const auto& f : figures) files.push_back(f.first);
    }
  }
  if (!drawn && !limited.empty()) notes.push_back(why);

  // ---- report.html ----
  const bool all_pass = failing_cases == 0;
  std::string h;
  h += html_head(plan.name + " — parameter sweep");
  h += "<h1>" + html_escape(plan.name) + "</h1>\n";
  h += fmt::format(
      "<p>Parameter sweep by torsim {} of <code>{}</code> over <code>{}</code>: {} cases, "
      "each the forced scan over {:.0f}–{:.0f} rpm ({} speeds) and the assessment against the "
      "scenario's limits.</p>\n",
      kVersion, html_escape(plan.file), html_escape(plan.scenario_file), cases.size(),
      speeds_rpm.front(), speeds_rpm.back(), nv);
  if (!plan.description.empty()) h += "<p>" + html_escape(plan.description) + "</p>\n";
  h += fmt::format("<p class=\"verdict {}\">{}</p>\n", all_pass ? "pass" : "fail",
                   all_pass
                       ? fmt::format("Every check passes in all {} cases", cases.size())
                       : fmt::format("{} of {} cases fail a check", failing_cases, cases.size()));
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
  h += "<h2>Tolerance envelopes</h2>\n";
  if (drawn) {
    for (const auto& [file, caption] : figures) {
      h += "<figure>" + read_svg((fs::path(dir) / file).string()) + "<figcaption>" +
           html_escape(caption) + "</figcaption></figure>\n";
    }
  } else {
    h += "<p>Plots not drawn: " + html_escape(why) +
         "; envelopes.csv and limit_*.csv hold the "
         "curves.</p>\n";
  }
  h += "<h2>Files</h2>\n<p>cases.csv and cases.json (every case with its parameters and check "
       "ratios), worst_cases.csv, envelopes.csv (min and max of the vibratory torque of every "
       "shaft and of the nominal stress where there is one), limit_&lt;id&gt;.csv (envelope with "
       "the limits), sweep.json (summary), sweep.checkpoint (finished cases, for resuming).</p>\n";
  h += "</body></html>\n";
  write("report.html", h);

  // ---- sweep.json last ----
  files.push_back("sweep.json");
  Json j;
  j["torsim_sweep"] = 1;
  j["name"] = plan.name;
  j["sweep"] = plan.file;
  j["scenario"] = plan.scenario_file;
  j["hash"] = plan.hash;
  j["complete"] = true;
  j["cases"] = cases.size();
  j["failing_cases"] = failing_cases;
  j["pass"] = all_pass;
  j["speed_grid"] = {
      {"from_rpm", speeds_rpm.front()}, {"to_rpm", speeds_rpm.back()}, {"speeds", nv}};
  j["worst_cases"] = worst;
  j["notes"] = notes;
  j["files"] = files;
  write_file_atomically((fs::path(dir) / "sweep.json").string(), j.dump(1) + "\n");
  return files;
}

}  // namespace torsim::engine
