#include "engine/output/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/jobs/run_job.hpp"
#include "engine/output/report/report_files.hpp"
#include "models/core/units.hpp"
#include "models/core/version.hpp"

namespace torsim::engine {

namespace fs = std::filesystem;

namespace {

/// Elastic modes drawn in the mode-shape plot.
constexpr int kPlottedModes = 6;
/// Points of the rated-speed cycle trace.
constexpr int kCyclePoints = 721;

double rpm(double rad_per_s) {
  return units::rad_per_s_to_rpm(rad_per_s);
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.10g}", v) : "";
}

/// A CSV file: named columns of equal length (empty cells for non-finite values).
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  void add(std::string name, std::vector<double> values) {
    names.push_back(std::move(name));
    columns.push_back(std::move(values));
  }
  std::string text() const {
    std::string s;
    for (std::size_t c = 0; c < names.size(); ++c) s += (c ? "," : "") + names[c];
    s += "\n";
    const std::size_t rows = columns.empty() ? 0 : columns.front().size();
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        s += c ? "," : "";
        s += r < columns[c].size() ? num(columns[c][r]) : "";
      }
      s += "\n";
    }
    return s;
  }
};

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

class Writer {
 public:
  explicit Writer(std::string dir) : dir_(std::move(dir)) {}
  void file(const std::string& name, const std::string& text) {
    write_file_atomically((fs::path(dir_) / name).string(), text);
    files_.push_back(name);
  }
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  const std::vector<std::string>& files() const { return files_; }
  std::vector<std::string>& files() { return files_; }

 private:
  std::string dir_;
  std::vector<std::string> files_;
};

/// Limit curve of a shaft for its plot: the quantity compared and the allowable over speed.
struct ShaftPlot {
  std::string id;
  std::string quantity;  // y-axis label
  std::vector<double> actual;
  std::vector<std::pair<std::string, std::vector<double>>> limits;
};

std::vector<ShaftPlot> shaft_plots(const models::Model& model, const RunJobResults& r) {
  std::vector<ShaftPlot> plots;
  const std::size_t nv = r.forced.speeds.size();
  for (const auto& [id, l] : model.limits.shafts) {
    std::size_t s = 0;
    while (s < model.shafts.size() && model.shafts[s].id != id) ++s;
    if (s == model.shafts.size()) continue;
    const Eigen::VectorXd& torque = r.forced.shafts[s].vibratory_torque;
    ShaftPlot p;
    p.id = id;
    // The stress the assessment compared (its section, models/section_stress.hpp).
    const auto checked = r.assessment.section_stress.find(id);
    if (checked != r.assessment.section_stress.end()) {
      p.quantity = "vibratory stress [MPa], " + checked->second.section;
      for (double x : checked->second.stress) p.actual.push_back(x / 1e6);
      const auto curves = r.assessment.limit_curves.find(id);
      if (curves != r.assessment.limit_curves.end()) {
        std::vector<double> c, t;
        for (double x : curves->second.tau_c) c.push_back(x / 1e6);
        for (double x : curves->second.tau_t) t.push_back(x / 1e6);
        p.limits.emplace_back("tau_C (M68 continuous)", c);
        p.limits.emplace_back("tau_T (M68 transient)", t);
      }
      if (l.allowable_stress)
        p.limits.emplace_back("allowable", std::vector<double>(nv, *l.allowable_stress / 1e6));
    } else {
      p.quantity = "vibratory torque [N·m]";
      p.actual = to_vector(torque);
      if (l.allowable_torque)
        p.limits.emplace_back("allowable", std::vector<double>(nv, *l.allowable_torque));
    }
    plots.push_back(std::move(p));
  }
  for (const auto& [id, l] : model.limits.couplings) {
    std::size_t s = 0;
    while (s < model.shafts.size() && model.shafts[s].id != id) ++s;
    if (s == model.shafts.size()) continue;
    ShaftPlot p;
    p.id = id;
    // What the T_KW check compared (the transmitted torque of a damped coupling) and its T_KW(f).
    const auto compared = r.assessment.coupling_torque.find(id);
    if (compared != r.assessment.coupling_torque.end()) {
      p.quantity = "vibratory " + compared->second.quantity + " [N·m]";
      p.actual = compared->second.torque;
      p.limits.emplace_back("T_KW (at 10 Hz)", std::vector<double>(nv, *l.tkw));
      p.limits.emplace_back("T_KW(f) permissible", compared->second.permissible);
    } else {
      const ShaftResponse& response = r.forced.shafts[s];
      const bool damped = response.transmitted_torque.size() > 0;
      p.quantity = damped ? "vibratory transmitted torque [N·m]" : "vibratory torque [N·m]";
      p.actual = to_vector(damped ? response.transmitted_torque : response.vibratory_torque);
    }
    plots.push_back(std::move(p));
  }
  return plots;
}

std::string ranges_objects(const RunJobResults& r) {
  std::string s;
  int n = 1;
  for (const SpeedRange& b : r.assessment.barred_ranges) {
    s += fmt::format(
        "set object {} rect from {},graph 0 to {},graph 1 behind fc rgb '#f4b6b6' fs solid 0.5 "
        "noborder\n",
        n++, num(rpm(b.from)), num(rpm(b.to)));
  }
  return s;
}

}  // namespace

ReportFiles write_report(const models::Model& model, const RunJobResults& r, const std::string& dir,
                         bool plots) {
  Writer w(dir);
  ReportFiles out;
  const std::size_t nv = r.forced.speeds.size();
  std::vector<double> speeds_rpm;
  for (double s : r.forced.speeds) speeds_rpm.push_back(rpm(s));
  const models::OperatingSpec& op = *model.operating;

  // ---- CSV files (every curve) ----
  // Mode shapes: discs in model order, elastic modes.
  std::vector<const Mode*> elastic;
  for (const Mode& m : r.modes.modes)
    if (!m.rigid_body) elastic.push_back(&m);
  {
    Csv c;
    std::vector<double> index;
    for (std::size_t d = 0; d < model.discs.size(); ++d)
      index.push_back(static_cast<double>(d + 1));
    c.add("disc_index", index);
    for (std::size_t i = 0; i < elastic.size(); ++i) {
      std::vector<double> a;
      for (std::size_t d = 0; d < model.discs.size(); ++d)
        a.push_back(elastic[i]->shape[static_cast<Eigen::Index>(d)]);
      c.add(fmt::format("mode_{:.4f}_hz", units::rad_per_s_to_hz(elastic[i]->omega)), a);
    }
    std::string text = c.text();
    // Disc ids as a last, textual column (for the plot's tick labels).
    std::istringstream lines(text);
    std::string line, with_ids;
    std::size_t row = 0;
    while (std::getline(lines, line)) {
      with_ids += line + "," + (row == 0 ? std::string("disc") : model.discs[row - 1].id) + "\n";
      ++row;
    }
    w.file("modes.csv", with_ids);
  }
  {
    Csv c;
    std::vector<double> mode, f, order, speed, rel, major;
    for (const CriticalSpeed& s : r.campbell.critical_speeds) {
      mode.push_back(s.mode);
      f.push_back(units::rad_per_s_to_hz(s.omega));
      order.push_back(s.order);
      speed.push_back(rpm(s.speed));
      rel.push_back(s.relative_excitation);
      major.push_back(s.major ? 1 : 0);
    }
    c.add("mode", mode);
    c.add("frequency_hz", f);
    c.add("order", order);
    c.add("speed_rpm", speed);
    c.add("relative_excitation", rel);
    c.add("major", major);
    w.file("campbell_critical_speeds.csv", c.text());
  }
  std::vector<std::size_t> torque_column(model.shafts.size());  // 1-based, for gnuplot
  {
    Csv c;
    c.add("speed_rpm", speeds_rpm);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      c.add(model.shafts[s].id + "_vibratory_torque_nm",
            to_vector(r.forced.shafts[s].vibratory_torque));
      torque_column[s] = c.names.size();
      if (r.forced.shafts[s].transmitted_torque.size() > 0) {
        c.add(model.shafts[s].id + "_transmitted_torque_nm",
              to_vector(r.forced.shafts[s].transmitted_torque));
      }
      if (r.forced.shafts[s].stress.size() > 0) {
        std::vector<double> mpa;
        for (double x : to_vector(r.forced.shafts[s].stress)) mpa.push_back(x / 1e6);
        c.add(model.shafts[s].id + "_stress_mpa", mpa);
      }
      if (!r.mean.empty()) {
        std::vector<double> mean;
        for (const MeanTorques& m : r.mean) mean.push_back(m.shaft[s]);
        c.add(model.shafts[s].id + "_mean_torque_nm", mean);
      }
    }
    w.file("forced_shafts.csv", c.text());
  }
  {
    Csv c;
    c.add("speed_rpm", speeds_rpm);
    for (std::size_t d = 0; d < model.discs.size(); ++d) {
      c.add(model.discs[d].id + "_amplitude_rad", to_vector(r.forced.discs[d].amplitude));
      c.add(model.discs[d].id + "_cyclic_irregularity",
            to_vector(r.forced.discs[d].cyclic_irregularity));
    }
    w.file("forced_discs.csv", c.text());
  }
  const std::vector<ShaftPlot> limited = shaft_plots(model, r);
  for (const ShaftPlot& p : limited) {
    Csv c;
    c.add("speed_rpm", speeds_rpm);
    c.add("actual", p.actual);
    for (const auto& [name, values] : p.limits) c.add(name, values);
    w.file("limit_" + p.id + ".csv", c.text());
  }
  if (r.runup) {
    Csv c;
    std::vector<double> s;
    for (double x : r.runup->speeds) s.push_back(rpm(x));
    c.add("speed_rpm", s);
    for (std::size_t i = 0; i < model.shafts.size(); ++i)
      c.add(model.shafts[i].id + "_vibratory_torque_nm", r.runup->shafts[i].vibratory_torque);
    for (std::size_t d = 0; d < model.discs.size(); ++d)
      c.add(model.discs[d].id + "_cyclic_irregularity", r.runup->cyclic_irregularity[d]);
    w.file("runup.csv", c.text());
  }
  // The working cycle at rated speed, synthesised from the forced harmonics (exact steady state).
  {
    Csv c;
    const double window = 360.0 * r.rated.revolutions_per_cycle;
    std::vector<double> angle;
    for (int i = 0; i < kCyclePoints; ++i) angle.push_back(window * i / (kCyclePoints - 1));
    c.add("reference_angle_deg", angle);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      const Eigen::MatrixXcd& ph = r.rated.shafts[s].order_phasor;
      std::vector<double> t;
      for (double a : angle) {
        double v = 0.0;  // vibratory part only (the mean torque is in forced_shafts.csv)
        for (Eigen::Index k = 0; k < ph.cols(); ++k) {
          v += (ph(0, k) * std::polar(1.0, r.rated.orders[static_cast<std::size_t>(k)] * a *
                                               units::kPi / 180.0))
                   .real();
        }
        t.push_back(v);
      }
      c.add(model.shafts[s].id + "_vibratory_torque_nm", t);
    }
    w.file("rated_cycle.csv", c.text());
  }
  {
    Csv c;
    std::vector<double> from, to;
    for (const SpeedRange& b : r.assessment.barred_ranges) {
      from.push_back(rpm(b.from));
      to.push_back(rpm(b.to));
    }
    c.add("from_rpm", from);
    c.add("to_rpm", to);
    w.file("barred_speed_ranges.csv", c.text());
  }

  // ---- Plots ----
  std::vector<std::pair<std::string, std::string>> figures;  // file, caption
  std::string gp;
  auto svg = [&](const std::string& name, int width, int height) {
    // noenhanced: ids with underscores are names, not subscripts.
    gp += fmt::format(
        "set terminal svg size {},{} noenhanced font 'Helvetica,12' background rgb 'white'\n",
        width, height);
    gp += "set output " + gp_string(w.path(name)) + "\n";
  };
  // Headroom above the curves so that limit lines at the top stay visible.
  gp +=
      "set datafile separator ','\nset datafile missing ''\nset grid\nset key outside right\n"
      "set offsets 0, 0, graph 0.08, 0\n";
  if (!elastic.empty()) {
    svg("modes.svg", 900, 420);
    gp +=
        "set title 'Mode shapes (elastic modes, max |a| = 1, own coordinates)'\n"
        "set xlabel ''\nset ylabel 'relative amplitude'\nset xtics rotate by -45\n";
    const int n = std::min<int>(kPlottedModes, static_cast<int>(elastic.size()));
    gp += "plot ";
    for (int i = 0; i < n; ++i) {
      gp += fmt::format("{}{} skip 1 using 1:{}:xtic({}) with linespoints lw 2 title '{:.2f} Hz'",
                        i ? ", " : "", gp_string(w.path("modes.csv")), i + 2,
                        static_cast<int>(elastic.size()) + 2,
                        units::rad_per_s_to_hz(elastic[static_cast<std::size_t>(i)]->omega));
    }
    gp += "\nunset xtics\nset xtics\nset xtics norotate\n";
    figures.emplace_back("modes.svg", "Mode shapes of the lowest elastic modes.");
  }
  {
    svg("campbell.svg", 900, 520);
    const double top_rpm = 1.1 * rpm(op.speed_max);
    double top_f = 0;
    for (const CriticalSpeed& s : r.campbell.critical_speeds)
      top_f = std::max(top_f, units::rad_per_s_to_hz(s.omega));
    double q_max = 0;
    for (double q : r.campbell.orders) q_max = std::max(q_max, q);
    top_f = std::max(top_f * 1.2, q_max * top_rpm / 60.0 * 0.3);
    gp += fmt::format(
        "set title 'Campbell diagram: natural frequencies, excitation orders, operating range'\n"
        "set xlabel 'speed of {} [rpm]'\nset ylabel 'frequency [Hz]'\nset xrange [0:{}]\n"
        "set yrange [0:{}]\n"
        "set object 100 rect from {},graph 0 to {},graph 1 behind fc rgb '#dde8f5' fs solid "
        "0.6 noborder\n",
        html_escape(op.reference_disc), num(top_rpm), num(top_f), num(rpm(op.speed_min)),
        num(rpm(op.speed_max)));
    gp += "plot ";
    bool first = true;
    for (double q : r.campbell.orders) {
      gp += fmt::format("{}{}*x/60 with lines lc rgb '#999999' notitle", first ? "" : ", ", num(q));
      first = false;
    }
    for (double f : r.campbell.natural_frequencies) {
      const double hz = units::rad_per_s_to_hz(f);
      if (hz > top_f) continue;
      gp += fmt::format(", {} with lines lw 2 lc rgb '#1f5fa8' notitle", num(hz));
    }
    gp += fmt::format(
        ", {0} skip 1 using ($6==1?$4:1/0):2 with points pt 7 ps 1.2 lc rgb '#c0392b' title "
        "'major critical', {0} skip 1 using ($6==0?$4:1/0):2 with points pt 6 ps 1 lc rgb "
        "'#555555' title 'minor critical'\n",
        gp_string(w.path("campbell_critical_speeds.csv")));
    gp += "unset object 100\nset autoscale\n";
    figures.emplace_back("campbell.svg",
                         "Campbell diagram: natural frequencies (blue), excitation orders (grey), "
                         "operating range (shaded), critical speeds (points).");
  }
  {
    svg("forced_torque.svg", 900, 480);
    gp += ranges_objects(r);
    gp += fmt::format(
        "set title 'Vibratory torque (half-range of the phase-correct synthesis), barred ranges "
        "shaded'\nset xlabel 'speed of {} [rpm]'\nset ylabel 'vibratory torque [N·m]'\nplot ",
        op.reference_disc);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      gp += fmt::format("{}{} skip 1 using 1:{} with lines lw 2 title {}", s ? ", " : "",
                        gp_string(w.path("forced_shafts.csv")), torque_column[s],
                        gp_string(model.shafts[s].id));
    }
    gp += "\n";
    figures.emplace_back("forced_torque.svg",
                         "Vibratory torque of every shaft over the speed range (frequency "
                         "domain); barred speed ranges shaded.");
  }
  for (const ShaftPlot& p : limited) {
    const std::string name = "limit_" + p.id + ".svg";
    svg(name, 900, 440);
    gp += fmt::format(
        "set title {}\nset xlabel 'speed of {} [rpm]'\nset ylabel {}\nplot {} skip 1 using "
        "1:2 with lines lw 2 lc rgb '#1f5fa8' title 'actual'",
        gp_string(p.id + ": " + p.quantity + " against its limits"), op.reference_disc,
        gp_string(p.quantity), gp_string(w.path("limit_" + p.id + ".csv")));
    for (std::size_t i = 0; i < p.limits.size(); ++i) {
      gp += fmt::format(", {} skip 1 using 1:{} with lines lw 2 dt {} title {}",
                        gp_string(w.path("limit_" + p.id + ".csv")), i + 3, i + 2,
                        gp_string(p.limits[i].first));
    }
    gp += "\n";
    const bool coupling = model.limits.couplings.count(p.id) > 0;
    figures.emplace_back(name, p.id + ": " + p.quantity +
                                   " with its limits (barred ranges shaded)." +
                                   (coupling ? " T_KW is drawn at 10 Hz; the check applies the "
                                               "frequency correction √(10 Hz/f)."
                                             : ""));
  }
  gp += "unset object\n";
  if (r.runup) {
    svg("runup.svg", 900, 480);
    gp += fmt::format(
        "set title 'Run-up {:.0f} to {:.0f} rpm: vibratory torque per working cycle (lines) and "
        "steady state (dots)'\nset xlabel 'mean speed of the cycle [rpm]'\nset ylabel "
        "'vibratory torque [N·m]'\nplot ",
        rpm(op.speed_min), rpm(op.speed_max));
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      gp +=
          fmt::format("{}{} skip 1 using 1:{} with lines lw 2 lc {} title {}", s ? ", " : "",
                      gp_string(w.path("runup.csv")), s + 2, s + 1, gp_string(model.shafts[s].id));
      gp += fmt::format(", {} skip 1 using 1:{} with lines dt 3 lc {} notitle",
                        gp_string(w.path("forced_shafts.csv")), torque_column[s], s + 1);
    }
    gp += "\n";
    figures.emplace_back("runup.svg",
                         "Run-up envelopes (time domain, per working cycle) against the "
                         "steady-state curves (dotted): the resonance peaks move and drop.");
  }
  {
    svg("rated_cycle.svg", 900, 440);
    gp += fmt::format(
        "set title 'Vibratory shaft torque over one working cycle at rated speed {:.0f} rpm'\n"
        "set xlabel 'angle of {} [deg]'\nset ylabel 'vibratory torque [N·m]'\nplot ",
        rpm(op.rated_speed), op.reference_disc);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      gp += fmt::format("{}{} skip 1 using 1:{} with lines lw 2 title {}", s ? ", " : "",
                        gp_string(w.path("rated_cycle.csv")), s + 2, gp_string(model.shafts[s].id));
    }
    gp += "\n";
    figures.emplace_back("rated_cycle.svg",
                         "Time trace of the vibratory torques at rated speed (steady state, "
                         "phase-correct synthesis of all orders).");
  }
  {
    svg("cyclic_irregularity.svg", 900, 440);
    std::vector<int> discs;
    for (std::size_t d = 0; d < model.discs.size(); ++d)
      if (model.limits.discs.count(model.discs[d].id)) discs.push_back(static_cast<int>(d));
    if (discs.empty()) discs.push_back(model.load_disc);
    gp += fmt::format(
        "set title 'Cyclic irregularity (ω_max − ω_min)/ω_mean'\nset xlabel 'speed of {} "
        "[rpm]'\nset ylabel 'cyclic irregularity [-]'\nset logscale y\nplot ",
        op.reference_disc);
    bool first = true;
    for (int d : discs) {
      const std::string& id = model.discs[static_cast<std::size_t>(d)].id;
      // forced_discs.csv: speed, then amplitude and irregularity per disc.
      gp += fmt::format("{}{} skip 1 using 1:{} with lines lw 2 title {}", first ? "" : ", ",
                        gp_string(w.path("forced_discs.csv")), 3 + 2 * d, gp_string(id));
      first = false;
      const auto lim = model.limits.discs.find(id);
      if (lim != model.limits.discs.end() && lim->second.max_cyclic_irregularity) {
        gp += fmt::format(", {} with lines dt 2 lw 2 title {}",
                          num(*lim->second.max_cyclic_irregularity), gp_string(id + " limit"));
      }
    }
    gp += "\nunset logscale y\n";
    figures.emplace_back("cyclic_irregularity.svg",
                         "Cyclic irregularity over the speed range with its limits (dashed).");
  }
  w.file("plots.gp", gp);

  std::string why;
  if (plots) {
    out.plots_drawn = run_gnuplot("", w.path("plots.gp"), w.path("gnuplot.log"),
                                  "the CSV files hold every curve", why);
    if (out.plots_drawn) {
      for (const auto& f : figures) w.files().push_back(f.first);
    }
  } else {
    why = "plots not drawn (disabled)";
  }
  if (!out.plots_drawn) out.notes.push_back(why);

  // ---- report.html ----
  std::string h;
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
      h += fmt::format("<li class=fail>{}: {} {}, ratio {} at {}</li>\n", html_escape(f.case_name),
                       html_escape(f.kind), html_escape(f.element),
                       std::isfinite(f.worst_ratio) ? fmt::format("{:.3f}", f.worst_ratio) : "∞",
                       std::isfinite(f.at_speed) ? fmt::format("{:.1f} rpm", rpm(f.at_speed))
                                                 : std::string("–"));
    }
    h += "</ul>\n";
  }

  h += "<h2>1. Model</h2>\n<table><tr><th class=l>disc</th><th>inertia kg·m²</th><th>damping "
       "N·m·s/rad</th><th>speed ×ref</th></tr>\n";
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    h += fmt::format("<tr><td class=l>{}</td><td>{:.6g}</td><td>{:.6g}</td><td>{:.6g}</td></tr>\n",
                     html_escape(model.discs[d].id), model.discs[d].inertia, model.discs[d].damping,
                     model.stations[d].speed_factor);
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
  h += fmt::format(
      "<p>Operating range {:.0f}–{:.0f} rpm of <code>{}</code>, rated {:.0f} rpm; "
      "load disc <code>{}</code>.</p>\n",
      rpm(op.speed_min), rpm(op.speed_max), html_escape(op.reference_disc), rpm(op.rated_speed),
      html_escape(model.discs[static_cast<std::size_t>(model.load_disc)].id));

  h += "<h2>2. Natural frequencies</h2>\n<table><tr><th>mode</th><th>f Hz</th><th>cpm</th><th "
       "class=l>nodes (shaft @ fraction of its flexibility)</th></tr>\n";
  for (std::size_t i = 0; i < r.modes.modes.size(); ++i) {
    const Mode& m = r.modes.modes[i];
    std::string nodes;
    for (const ModeNode& n : m.nodes) {
      nodes += fmt::format("{}{} @ {:.3f}", nodes.empty() ? "" : ", ",
                           html_escape(model.shafts[static_cast<std::size_t>(n.shaft)].id),
                           n.flexibility_fraction);
    }
    if (m.rigid_body) nodes = "rigid-body mode";
    h += fmt::format("<tr><td>{}</td><td>{:.4f}</td><td>{:.1f}</td><td class=l>{}</td></tr>\n",
                     i + 1, units::rad_per_s_to_hz(m.omega), units::rad_per_s_to_hz(m.omega) * 60,
                     nodes);
  }
  h += "</table>\n";
  auto figure = [&](const std::string& name) {
    for (const auto& [file, caption] : figures) {
      if (file != name || !out.plots_drawn) continue;
      h += "<figure>" + read_svg(w.path(file)) + "<figcaption>" + html_escape(caption) +
           "</figcaption></figure>\n";
    }
  };
  figure("modes.svg");

  h += "<h2>3. Critical speeds</h2>\n<table><tr><th>mode</th><th>f Hz</th><th>order</th><th>speed "
       "rpm</th><th>relative excitation</th><th class=l>major</th><th class=l>source</th></tr>\n";
  for (const CriticalSpeed& s : r.campbell.critical_speeds) {
    h += fmt::format(
        "<tr><td>{}</td><td>{:.3f}</td><td>{:g}</td><td>{:.1f}</td><td>{:.4g}</td><td "
        "class=l>{}</td><td class=l>{}</td></tr>\n",
        s.mode, units::rad_per_s_to_hz(s.omega), s.order, rpm(s.speed), s.relative_excitation,
        s.major ? "major" : "", html_escape(s.source));
  }
  h += "</table>\n";
  figure("campbell.svg");

  h += "<h2>4. Assessment</h2>\n<table><tr><th class=l>check</th><th class=l>element</th><th "
       "class=l>result</th><th>worst ratio</th><th>at rpm</th><th>margin</th><th>peak "
       "ratio</th><th class=l>note</th></tr>\n";
  for (const Check& c : r.assessment.checks) {
    h += fmt::format(
        "<tr><td class=l>{}</td><td class=l>{}</td><td class=l><span class={}>{}</span></td><td>"
        "{}</td><td>{}</td><td>{}</td><td>{}</td><td class=l>{}</td></tr>\n",
        html_escape(c.kind), html_escape(c.element), c.pass ? "pass" : "fail",
        c.pass ? "pass" : "FAIL",
        std::isfinite(c.worst_ratio) ? fmt::format("{:.3f}", c.worst_ratio) : "∞",
        std::isfinite(c.at_speed) ? fmt::format("{:.1f}", rpm(c.at_speed)) : "–",
        std::isfinite(c.worst_ratio) ? fmt::format("{:+.1f} %", 100 * (1 - c.worst_ratio)) : "–",
        std::isfinite(c.peak_ratio) ? fmt::format("{:.3f}", c.peak_ratio) : "∞",
        html_escape(c.note));
  }
  h += "</table>\n<p>Ratio = actual / allowable (&gt; 1 fails); margin = 1 − ratio. Peak ratio: "
       "the largest ratio at any speed, barred ranges included.</p>\n";
  if (r.assessment.barred_ranges.empty()) {
    h += "<p>No barred speed range.</p>\n";
  } else {
    h += "<p>Barred speed ranges (continuous limit exceeded, widened by the margin): ";
    for (std::size_t i = 0; i < r.assessment.barred_ranges.size(); ++i) {
      h +=
          fmt::format("{}{:.0f}–{:.0f} rpm", i ? ", " : "", rpm(r.assessment.barred_ranges[i].from),
                      rpm(r.assessment.barred_ranges[i].to));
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
          std::isfinite(m.worst_ratio) ? fmt::format("{:.3f}", m.worst_ratio) : "unbounded",
          m.cylinder, std::isfinite(m.at_speed) ? fmt::format("{:.1f}", rpm(m.at_speed)) : "–");
    }
    h += "</table>\n";
  }
  figure("forced_torque.svg");
  for (const ShaftPlot& p : limited) figure("limit_" + p.id + ".svg");

  h += "<h2>5. Steady state at rated speed and run-up</h2>\n";
  figure("rated_cycle.svg");
  if (r.simulate) {
    h += fmt::format(
        "<p>Time-domain steady state at {:.0f} rpm after {} working cycles ({}): vibratory "
        "torque against the frequency domain.</p>\n<table><tr><th class=l>shaft</th><th>time "
        "domain N·m</th><th>frequency domain N·m</th><th>difference</th><th>mean torque "
        "N·m</th></tr>\n",
        rpm(r.simulate->speed), r.simulate->cycles,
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
          "torque from the frequency domain at {:.0f} rpm: {:.3f} % ({}), excitation at the "
          "actual crank angles included (docs/time-domain.md).</p>\n",
          html_escape(st.loss_factor_model), rpm(r.simulate->speed), 100 * worst,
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
  if (r.runup) {
    h += fmt::format(
        "<p>Run-up {:.0f} → {:.0f} rpm in {:.1f} s. Peak vibratory torque per shaft "
        "(time domain) against the steady-state maximum:</p>\n<table><tr><th "
        "class=l>shaft</th><th>run-up peak N·m</th><th>at rpm</th><th>steady-state "
        "max N·m</th></tr>\n",
        rpm(op.speed_min), rpm(op.speed_max), r.runup->duration);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      h += fmt::format(
          "<tr><td class=l>{}</td><td>{:.6g}</td><td>{:.1f}</td><td>{:.6g}</td></tr>\n",
          html_escape(model.shafts[s].id), r.runup->shafts[s].peak,
          rpm(r.runup->shafts[s].peak_speed), r.forced.shafts[s].vibratory_torque.maxCoeff());
    }
    h += "</table>\n";
    figure("runup.svg");
  }
  figure("cyclic_irregularity.svg");

  h += "<h2>6. Assumptions, methods and rules used</h2>\n<ul>\n";
  h += fmt::format(
      "<li>Forced response: {} speeds {:.0f}–{:.0f} rpm, {} orders up to {:g} per "
      "reference revolution, phase-correct synthesis over {:g} revolution(s) "
      "(extremes exact to 1.1e-10·Σ|T̂|, docs/frequency-domain.md).</li>\n",
      nv, rpm(op.speed_min), rpm(op.speed_max), r.forced.orders.size(),
      r.forced.orders.empty() ? 0.0 : r.forced.orders.back(), r.forced.revolutions_per_cycle);
  h += "<li>Mean torques: the engine's mean torque absorbed at the load disc (static load "
       "case).</li>\n";
  for (const std::string& a : r.assessment.assumptions) h += "<li>" + html_escape(a) + "</li>\n";
  for (const std::string& n : r.notes) h += "<li>" + html_escape(n) + "</li>\n";
  for (const std::string& n : out.notes) h += "<li>" + html_escape(n) + "</li>\n";
  h +=
      "<li>Rules: IACS UR M68 τ_C(λ), τ_T(λ) with C_D and C_K (docs/references.md §1.3); coupling, "
      "generator and damper limits as given in the scenario's <code>limits</code> "
      "(docs/assessment.md lists formulas, sources and the values marked unverified).</li>\n";
  h += "</ul>\n<p>Data of every curve: the CSV files next to this report.</p>\n</body></html>\n";
  w.file("report.html", h);
  out.files = w.files();
  return out;
}

}  // namespace torsim::engine
