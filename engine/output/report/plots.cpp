#include "engine/output/report/plots.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "engine/output/report/report_files.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

namespace {

/// Elastic modes drawn in the mode-shape plot.
constexpr int kPlottedModes = 6;

double rpm(double rad_per_s) {
  return units::rad_per_s_to_rpm(rad_per_s);
}

/// Writes plots.gp, figure by figure.
class Plots {
 public:
  Plots(const models::Model& model, const models::Study& study, const RunJobResults& r,
        const ReportTables& tables, const std::string& dir)
      : model_(model), limits_(study.limits), r_(r), t_(tables), dir_(dir), op_(*study.operating) {}

  PlotScript script() {
    // Headroom above the curves so that limit lines at the top stay visible.
    gp_ +=
        "set datafile separator ','\nset datafile missing ''\nset grid\nset key outside right\n"
        "set offsets 0, 0, graph 0.08, 0\n";
    if (!t_.elastic.empty()) modes();
    campbell();
    forced_torque();
    for (const LimitTable& l : t_.limits) limit(l);
    gp_ += "unset object\n";
    if (t_.runup) runup(*t_.runup);
    rated_cycle();
    cyclic_irregularity();
    return {std::move(gp_), std::move(figures_)};
  }

 private:
  /// The svg terminal and output file of the next plot.
  void svg(const std::string& name, int width, int height) {
    // noenhanced: ids with underscores are names, not subscripts.
    gp_ += fmt::format(
        "set terminal svg size {},{} noenhanced font 'Helvetica,12' background rgb 'white'\n",
        width, height);
    gp_ += "set output " + gp_string(report_path(dir_, name)) + "\n";
  }
  /// A CSV file of the report as a gnuplot string.
  std::string data(const CsvTable& csv) const { return gp_string(report_path(dir_, csv.file())); }

  void modes() {
    const ModesTable& m = t_.modes;
    svg("modes.svg", 900, 420);
    gp_ +=
        "set title 'Mode shapes (elastic modes, max |a| = 1, own coordinates)'\n"
        "set xlabel ''\nset ylabel 'relative amplitude'\nset xtics rotate by -45\n";
    const int n = std::min<int>(kPlottedModes, static_cast<int>(t_.elastic.size()));
    gp_ += "plot ";
    for (int i = 0; i < n; ++i) {
      const auto mode = static_cast<std::size_t>(i);
      gp_ += fmt::format("{}{} skip 1 using {}:{}:xtic({}) with linespoints lw 2 title '{:.2f} Hz'",
                         i ? ", " : "", data(m.csv), m.disc_index, m.shape[mode], m.disc_label,
                         units::rad_per_s_to_hz(t_.elastic[mode]->omega));
    }
    gp_ += "\nunset xtics\nset xtics\nset xtics norotate\n";
    figures_.push_back({"modes.svg", "Mode shapes of the lowest elastic modes."});
  }

  void campbell() {
    const CampbellTable& c = t_.campbell;
    svg("campbell.svg", 900, 520);
    const double top_rpm = 1.1 * rpm(op_.speed_max);
    double top_f = 0;
    for (const CriticalSpeed& s : r_.campbell.critical_speeds)
      top_f = std::max(top_f, units::rad_per_s_to_hz(s.omega));
    double q_max = 0;
    for (double q : r_.campbell.orders) q_max = std::max(q_max, q);
    top_f = std::max(top_f * 1.2, q_max * top_rpm / 60.0 * 0.3);
    gp_ += fmt::format(
        "set title 'Campbell diagram: natural frequencies, excitation orders, operating range'\n"
        "set xlabel 'speed of {} [rpm]'\nset ylabel 'frequency [Hz]'\nset xrange [0:{}]\n"
        "set yrange [0:{}]\n"
        "set object 100 rect from {},graph 0 to {},graph 1 behind fc rgb '#dde8f5' fs solid "
        "0.6 noborder\n",
        html_escape(op_.reference_disc), report_number(top_rpm), report_number(top_f),
        report_number(rpm(op_.speed_min)), report_number(rpm(op_.speed_max)));
    gp_ += "plot ";
    bool first = true;
    for (double q : r_.campbell.orders) {
      gp_ += fmt::format("{}{}*x/60 with lines lc rgb '#999999' notitle", first ? "" : ", ",
                         report_number(q));
      first = false;
    }
    for (double f : r_.campbell.natural_frequencies) {
      const double hz = units::rad_per_s_to_hz(f);
      if (hz > top_f) continue;
      gp_ += fmt::format(", {} with lines lw 2 lc rgb '#1f5fa8' notitle", report_number(hz));
    }
    gp_ += fmt::format(
        ", {0} skip 1 using (${1}==1?${2}:1/0):{3} with points pt 7 ps 1.2 lc rgb '#c0392b' title "
        "'major critical', {0} skip 1 using (${1}==0?${2}:1/0):{3} with points pt 6 ps 1 lc rgb "
        "'#555555' title 'minor critical'\n",
        data(c.csv), c.major, c.speed, c.frequency);
    gp_ += "unset object 100\nset autoscale\n";
    figures_.push_back({"campbell.svg",
                        "Campbell diagram: natural frequencies (blue), excitation orders (grey), "
                        "operating range (shaded), critical speeds (points)."});
  }

  /// The barred speed ranges, shaded.
  void barred_ranges() {
    int n = 1;
    for (const SpeedRange& b : r_.assessment.barred_ranges) {
      gp_ += fmt::format(
          "set object {} rect from {},graph 0 to {},graph 1 behind fc rgb '#f4b6b6' fs solid 0.5 "
          "noborder\n",
          n++, report_number(rpm(b.from)), report_number(rpm(b.to)));
    }
  }

  void forced_torque() {
    const CurveTable& f = t_.forced_shafts;
    svg("forced_torque.svg", 900, 480);
    barred_ranges();
    gp_ += fmt::format(
        "set title 'Vibratory torque (half-range of the phase-correct synthesis), barred ranges "
        "shaded'\nset xlabel 'speed of {} [rpm]'\nset ylabel 'vibratory torque [N·m]'\nplot ",
        op_.reference_disc);
    for (std::size_t s = 0; s < model_.shafts.size(); ++s) {
      gp_ += fmt::format("{}{} skip 1 using {}:{} with lines lw 2 title {}", s ? ", " : "",
                         data(f.csv), f.x, f.curve[s], gp_string(model_.shafts[s].id));
    }
    gp_ += "\n";
    figures_.push_back({"forced_torque.svg",
                        "Vibratory torque of every shaft over the speed range (frequency "
                        "domain); barred speed ranges shaded."});
  }

  void limit(const LimitTable& l) {
    const std::string name = "limit_" + l.id + ".svg";
    svg(name, 900, 440);
    gp_ += fmt::format(
        "set title {}\nset xlabel 'speed of {} [rpm]'\nset ylabel {}\nplot {} skip 1 using "
        "{}:{} with lines lw 2 lc rgb '#1f5fa8' title 'actual'",
        gp_string(l.id + ": " + l.quantity + " against its limits"), op_.reference_disc,
        gp_string(l.quantity), data(l.csv), l.speed, l.actual);
    for (std::size_t i = 0; i < l.limits.size(); ++i) {
      gp_ += fmt::format(", {} skip 1 using {}:{} with lines lw 2 dt {} title {}", data(l.csv),
                         l.speed, l.limits[i].second, i + 2, gp_string(l.limits[i].first));
    }
    gp_ += "\n";
    const bool coupling = limits_.couplings.count(l.id) > 0;
    figures_.push_back({name, l.id + ": " + l.quantity +
                                  " with its limits (barred ranges shaded)." +
                                  (coupling ? " T_KW is drawn at 10 Hz; the check applies the "
                                              "frequency correction √(10 Hz/f)."
                                            : "")});
  }

  void runup(const CurveTable& u) {
    const CurveTable& f = t_.forced_shafts;
    svg("runup.svg", 900, 480);
    gp_ += fmt::format(
        "set title 'Run-up {:.0f} to {:.0f} rpm: vibratory torque per working cycle (lines) and "
        "steady state (dots)'\nset xlabel 'mean speed of the cycle [rpm]'\nset ylabel "
        "'vibratory torque [N·m]'\nplot ",
        rpm(op_.speed_min), rpm(op_.speed_max));
    for (std::size_t s = 0; s < model_.shafts.size(); ++s) {
      gp_ += fmt::format("{}{} skip 1 using {}:{} with lines lw 2 lc {} title {}", s ? ", " : "",
                         data(u.csv), u.x, u.curve[s], s + 1, gp_string(model_.shafts[s].id));
      gp_ += fmt::format(", {} skip 1 using {}:{} with lines dt 3 lc {} notitle", data(f.csv), f.x,
                         f.curve[s], s + 1);
    }
    gp_ += "\n";
    figures_.push_back({"runup.svg",
                        "Run-up envelopes (time domain, per working cycle) against the "
                        "steady-state curves (dotted): the resonance peaks move and drop."});
  }

  void rated_cycle() {
    const CurveTable& c = t_.rated_cycle;
    svg("rated_cycle.svg", 900, 440);
    gp_ += fmt::format(
        "set title 'Vibratory shaft torque over one working cycle at rated speed {:.0f} rpm'\n"
        "set xlabel 'angle of {} [deg]'\nset ylabel 'vibratory torque [N·m]'\nplot ",
        rpm(op_.rated_speed), op_.reference_disc);
    for (std::size_t s = 0; s < model_.shafts.size(); ++s) {
      gp_ += fmt::format("{}{} skip 1 using {}:{} with lines lw 2 title {}", s ? ", " : "",
                         data(c.csv), c.x, c.curve[s], gp_string(model_.shafts[s].id));
    }
    gp_ += "\n";
    figures_.push_back({"rated_cycle.svg",
                        "Time trace of the vibratory torques at rated speed (steady state, "
                        "phase-correct synthesis of all orders)."});
  }

  /// The discs with a cyclic-irregularity limit, else the load disc.
  void cyclic_irregularity() {
    const CurveTable& f = t_.forced_discs;
    svg("cyclic_irregularity.svg", 900, 440);
    std::vector<std::size_t> discs;
    for (std::size_t d = 0; d < model_.discs.size(); ++d)
      if (limits_.discs.count(model_.discs[d].id)) discs.push_back(d);
    if (discs.empty()) discs.push_back(static_cast<std::size_t>(model_.load_disc));
    gp_ += fmt::format(
        "set title 'Cyclic irregularity (ω_max − ω_min)/ω_mean'\nset xlabel 'speed of {} "
        "[rpm]'\nset ylabel 'cyclic irregularity [-]'\nset logscale y\nplot ",
        op_.reference_disc);
    bool first = true;
    for (std::size_t d : discs) {
      const std::string& id = model_.discs[d].id;
      gp_ += fmt::format("{}{} skip 1 using {}:{} with lines lw 2 title {}", first ? "" : ", ",
                         data(f.csv), f.x, f.curve[d], gp_string(id));
      first = false;
      const auto lim = limits_.discs.find(id);
      if (lim != limits_.discs.end() && lim->second.max_cyclic_irregularity) {
        gp_ += fmt::format(", {} with lines dt 2 lw 2 title {}",
                           report_number(*lim->second.max_cyclic_irregularity),
                           gp_string(id + " limit"));
      }
    }
    gp_ += "\nunset logscale y\n";
    figures_.push_back({"cyclic_irregularity.svg",
                        "Cyclic irregularity over the speed range with its limits (dashed)."});
  }

  const models::Model& model_;
  const models::LimitsSpec& limits_;
  const RunJobResults& r_;
  const ReportTables& t_;
  const std::string& dir_;
  const models::OperatingSpec& op_;
  std::string gp_;
  std::vector<Figure> figures_;
};

}  // namespace

PlotScript plot_script(const models::Model& model, const models::Study& study,
                       const RunJobResults& r, const ReportTables& tables, const std::string& dir) {
  return Plots(model, study, r, tables, dir).script();
}

}  // namespace torsim::engine
