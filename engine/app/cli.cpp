/// \file
/// The torsim command line (docs/cli.md): parsing, dispatch and text output. Exceptions
/// pass through to main() (STYLE.md 9).

#include "engine/app/cli.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/jobs/interrupt.hpp"
#include "engine/jobs/run_job.hpp"
#include "engine/jobs/sweep_mpi.hpp"
#include "engine/jobs/sweep_run.hpp"
#include "engine/output/results_json.hpp"
#include "engine/output/run_files.hpp"
#include "engine/output/sweep_report.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/core/version.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"
#include "models/plausibility.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

void print_check(const models::Model& m) {
  fmt::print("model: {}\n", m.name);
  fmt::print(
      "  {} discs, {} shafts, {} gears; {} dynamic coordinates ({} zero-inertia condensed), "
      "{} rigid-body mode(s)\n",
      m.discs.size(), m.shafts.size(), m.gears.size(), m.dynamic_dofs.size(),
      m.massless_dofs.size(), m.rigid_body_modes);
  fmt::print("  total inertia referred to '{}': {:.6g} kg·m²\n",
             m.discs[static_cast<std::size_t>(m.reference_disc)].id, m.total_inertia());
  fmt::print("\n  {:<28} {:>14} {:>12}\n", "disc", "inertia kg·m²", "speed ×ref");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    fmt::print("  {:<28} {:>14.6g} {:>12.6g}\n", m.discs[i].id, m.discs[i].inertia,
               m.stations[i].speed_factor);
  }
  fmt::print("\n  {:<28} {:>16} {:>10}\n", "shaft", "stiffness N·m/rad", "elements");
  for (const models::ShaftData& s : m.shafts) {
    fmt::print("  {:<28} {:>16.6g} {:>10}\n", s.id, s.stiffness, s.element_count);
  }
}

void print_modes(const models::Model& m, const engine::ModesResult& r) {
  fmt::print("model: {} — natural frequencies ({})\n\n", m.name,
             r.method == engine::ModesMethod::kEigen ? "eigen" : "holzer");
  fmt::print("  {:>4} {:>14} {:>14} {:>12}  nodes\n", "mode", "f Hz", "ω rad/s", "cpm");
  for (std::size_t i = 0; i < r.modes.size(); ++i) {
    const engine::Mode& mode = r.modes[i];
    std::string nodes = mode.rigid_body ? "rigid body" : "";
    for (const engine::ModeNode& n : mode.nodes) {
      if (!nodes.empty()) nodes += ", ";
      nodes += m.shafts[static_cast<std::size_t>(n.shaft)].id;
      nodes += n.position >= 0 ? fmt::format(" @ {:.4g} m", n.position)
                               : fmt::format(" @ {:.3f}", n.flexibility_fraction);
    }
    fmt::print("  {:>4} {:>14.6f} {:>14.6f} {:>12.2f}  {}\n", i + 1,
               units::rad_per_s_to_hz(mode.omega), mode.omega,
               units::rad_per_s_to_hz(mode.omega) * 60.0, nodes);
  }
  fmt::print("\n  mode shapes (own coordinates, max |a| = 1):\n  {:<24}", "disc");
  for (std::size_t i = 0; i < r.modes.size(); ++i) fmt::print(" {:>9}", i + 1);
  fmt::print("\n");
  for (std::size_t d = 0; d < m.discs.size(); ++d) {
    fmt::print("  {:<24}", m.discs[d].id);
    for (const engine::Mode& mode : r.modes)
      fmt::print(" {:>9.5f}", mode.shape[static_cast<Eigen::Index>(d)]);
    fmt::print("\n");
  }
}

void print_excitation(const excitation::CylinderHarmonics& h, double engine_mean) {
  fmt::print(
      "excitation of one cylinder at {:.1f} rpm (crank {:.1f} rpm){}; peak-pressure scale {:.4g}\n",
      units::rad_per_s_to_rpm(h.reference_speed), units::rad_per_s_to_rpm(h.crank_speed),
      h.misfire ? ", misfiring" : "", h.gas_scale);
  fmt::print("  mean torque {:.6g} N·m per cylinder, {:.6g} N·m for the engine\n\n", h.mean_torque,
             engine_mean);
  fmt::print("  {:>6} {:>12} {:>12} {:>12} {:>10}\n", "order", "gas N·m", "inertia N·m",
             "total N·m", "phase °");
  for (std::size_t k = 0; k < h.orders.size(); ++k) {
    fmt::print("  {:>6.1f} {:>12.5g} {:>12.5g} {:>12.5g} {:>10.2f}\n", h.orders[k],
               std::abs(h.gas[k]), std::abs(h.inertia[k]), std::abs(h.total[k]),
               std::arg(h.total[k]) / units::kDegToRad);
  }
}

void print_forced(const models::Model& m, const engine::ForcedResult& r) {
  fmt::print(
      "model: {} — forced response, {} speeds {:.0f}–{:.0f} rpm, {} orders, synthesis over {:g} "
      "rev{}\n\n",
      m.name, r.speeds.size(), units::rad_per_s_to_rpm(r.speeds.front()),
      units::rad_per_s_to_rpm(r.speeds.back()), r.orders.size(), r.revolutions_per_cycle,
      r.periodic ? "" : " (orders not commensurate: extremes approximate)");
  fmt::print("  {:<28} {:>16} {:>10} {:>12} {:>14}\n", "shaft", "max vib. N·m", "at rpm",
             "stress MPa", "Σ|T_q| N·m");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const engine::ShaftResponse& s = r.shafts[i];
    Eigen::Index at = 0;
    s.vibratory_torque.maxCoeff(&at);
    const std::string stress =
        s.stress.size() > 0 ? fmt::format("{:.4g}", s.stress[at] * 1e-6) : "-";
    fmt::print("  {:<28} {:>16.6g} {:>10.1f} {:>12} {:>14.6g}\n", m.shafts[i].id,
               s.vibratory_torque[at],
               units::rad_per_s_to_rpm(r.speeds[static_cast<std::size_t>(at)]), stress,
               s.amplitude_sum[at]);
  }
  fmt::print("\n  {:<28} {:>16} {:>10} {:>18}\n", "disc", "max ampl. mrad", "at rpm",
             "cyclic irregularity");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    const engine::DiscResponse& d = r.discs[i];
    Eigen::Index at = 0;
    d.amplitude.maxCoeff(&at);
    fmt::print("  {:<28} {:>16.5g} {:>10.1f} {:>18.5g}\n", m.discs[i].id, d.amplitude[at] * 1e3,
               units::rad_per_s_to_rpm(r.speeds[static_cast<std::size_t>(at)]),
               d.cyclic_irregularity[at]);
  }
}

void print_campbell(const models::Model& m, const engine::CampbellResult& r) {
  fmt::print("model: {} — critical speeds in {:.0f}–{:.0f} rpm\n\n", m.name,
             units::rad_per_s_to_rpm(r.speed_min), units::rad_per_s_to_rpm(r.speed_max));
  fmt::print("  {:>4} {:>10} {:>7} {:>10} {:>10} {:>6}  {}\n", "mode", "f Hz", "order", "rpm",
             "rel.exc.", "major", "source");
  for (const engine::CriticalSpeed& c : r.critical_speeds) {
    fmt::print("  {:>4} {:>10.3f} {:>7.2f} {:>10.1f} {:>10.4f} {:>6}  {}\n", c.mode,
               units::rad_per_s_to_hz(c.omega), c.order, units::rad_per_s_to_rpm(c.speed),
               c.relative_excitation, c.major ? "yes" : "", c.source);
  }
}

void print_solver(const engine::SolverStatistics& s) {
  const integrators::IntegratorStatistics& c = s.counts;
  fmt::print(
      "\n  CVODE BDF, {} linear solver, rtol {:g}: {} steps, {} RHS evaluations, {} Jacobian "
      "evaluations, {} Newton iterations ({} convergence failures), {} error-test failures\n",
      s.linear_solver, s.relative_tolerance, c.steps, c.rhs_evaluations, c.jacobian_evaluations,
      c.nonlinear_iterations, c.nonlinear_convergence_failures, c.error_test_failures);
  if (!s.loss_factor_model.empty()) fmt::print("  loss factors: {}\n", s.loss_factor_model);
  for (const engine::ReducedShaft& r : s.reduced_shafts) {
    fmt::print(
        "  FE shaft \"{}\" reduced (Craig-Bampton; --fe-reduction off: full model): {} inner "
        "nodes → {} fixed-interface modes up to {:.5g} Hz (cutoff {:.5g} Hz; first omitted {:.5g} "
        "Hz)\n",
        r.id, r.inner_nodes, r.modes, units::rad_per_s_to_hz(r.highest_kept),
        units::rad_per_s_to_hz(s.fe_cutoff), units::rad_per_s_to_hz(r.first_omitted));
  }
}

void print_simulate(const models::Model& m, const engine::SimulateResult& r) {
  fmt::print("model: {} — time domain at {:.1f} rpm, {} working cycles ({:.6g} s), {}{}\n\n",
             m.name, units::rad_per_s_to_rpm(r.speed), r.cycles, r.duration,
             r.sample_interval > 0
                 ? fmt::format("whole run (sampled every {:.4g} s)", r.sample_interval)
                 : "last cycle",
             r.converged ? "" : fmt::format(" (NOT converged: change {:.3g})", r.cycle_change));
  const bool peaks = !r.shafts.empty() && r.shafts.front().peak_torque >= 0;
  const bool transmitted =
      std::any_of(r.shafts.begin(), r.shafts.end(),
                  [](const engine::ShaftSteady& s) { return s.transmitted_torque >= 0; });
  fmt::print("  {:<28} {:>16} {:>16} {:>12}{}{}\n", "shaft", "vib. torque N·m", "mean torque N·m",
             "stress MPa", peaks ? fmt::format(" {:>16}", "peak |T| N·m") : "",
             transmitted ? fmt::format(" {:>16}", "transmitted N·m") : "");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const engine::ShaftSteady& s = r.shafts[i];
    fmt::print("  {:<28} {:>16.6g} {:>16.6g} {:>12}{}{}\n", m.shafts[i].id, s.vibratory_torque,
               s.mean_torque, s.stress >= 0 ? fmt::format("{:.4g}", s.stress * 1e-6) : "-",
               peaks ? fmt::format(" {:>16.6g}", s.peak_torque) : "",
               !transmitted                ? ""
               : s.transmitted_torque >= 0 ? fmt::format(" {:>16.6g}", s.transmitted_torque)
                                           : fmt::format(" {:>16}", "-"));
  }
  fmt::print("\n  {:<28} {:>16} {:>18}\n", "disc", "ampl. mrad", "cyclic irregularity");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    fmt::print("  {:<28} {:>16.5g} {:>18.5g}\n", m.discs[i].id, r.discs[i].amplitude * 1e3,
               r.discs[i].cyclic_irregularity);
  }
  print_solver(r.solver);
}

void print_runup(const models::Model& m, const engine::RunupResult& r) {
  fmt::print("model: {} — run {} {:.0f} → {:.0f} rpm in {:.6g} s, {} working cycles\n\n", m.name,
             r.speeds.back() > r.speeds.front() ? "up" : "down",
             units::rad_per_s_to_rpm(r.speeds.front()), units::rad_per_s_to_rpm(r.speeds.back()),
             r.duration, r.speeds.size());
  fmt::print("  {:<28} {:>18} {:>10}\n", "shaft", "peak vib. N·m", "at rpm");
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    fmt::print("  {:<28} {:>18.6g} {:>10.1f}\n", m.shafts[i].id, r.shafts[i].peak,
               units::rad_per_s_to_rpm(r.shafts[i].peak_speed));
  }
  print_solver(r.solver);
}

/// Time-domain options shared by simulate and runup.
struct TimeDomainCli {
  double rtol = 5e-6;
  std::string solver = "auto";
  std::string angle = "actual";
  double hysteretic_hz = 0;
  bool from_rest = false;
  int max_order = 0;   // 0: the default of TimeDomainOptions::max_order
  long max_steps = 0;  // 0: analyses.time_domain_max_steps, else TimeDomainOptions' default
  std::string stald = "auto";
  std::string fe_reduction;    // empty: analyses.fe_reduction
  double fe_cutoff_ratio = 0;  // 0: analyses.fe_cutoff_ratio

  void add(CLI::App* sub) {
    sub->add_option("--fe-reduction", fe_reduction,
                    "Craig-Bampton reduction of FE shafts: on (fixed-interface modes up to "
                    "--fe-cutoff-ratio × the highest excitation frequency kept) or off (default: "
                    "analyses.fe_reduction, else on)")
        ->check(CLI::IsMember({"on", "off"}));
    sub->add_option("--fe-cutoff-ratio", fe_cutoff_ratio,
                    "cutoff of the kept FE shaft modes / highest excitation frequency (default: "
                    "analyses.fe_cutoff_ratio, else 4)")
        ->check(CLI::Range(1.0, 1e6));
    sub->add_option("--stability-limit-detection", stald,
                    "CVODE's BDF stability limit detection: on, off or auto (default: on for "
                    "models with unreduced FE shafts at --max-order 4 or 5)")
        ->check(CLI::IsMember({"on", "off", "auto"}));
    sub->add_option("--max-order", max_order,
                    "highest BDF order (default: 3 for models with FE shafts not reduced, 5 "
                    "otherwise)")
        ->check(CLI::Range(1, 5));
    sub->add_option("--max-steps", max_steps,
                    "CVODE internal steps allowed for the whole run (default: "
                    "analyses.time_domain_max_steps, else 10000000)")
        ->check(CLI::Range(1L, 2'000'000'000L));
    sub->add_option("--rtol", rtol, "CVODE relative tolerance (default 5e-6)")
        ->check(CLI::Range(1e-12, 1e-2));
    sub->add_option("--linear-solver", solver,
                    "auto (default), structured (tree LDLᵀ of M + γC + γ²K), dense or band")
        ->check(CLI::IsMember({"auto", "structured", "dense", "band"}));
    sub->add_option("--excitation-angle", angle,
                    "actual (default: instantaneous crank angles and speeds) or prescribed (the "
                    "mean rotation, as the frequency domain)")
        ->check(CLI::IsMember({"actual", "prescribed"}));
    sub->add_option("--hysteretic-frequency-hz", hysteretic_hz,
                    "loss factors as the equivalent viscous damping c = η·k/ω_eq at this "
                    "frequency (default: their modal representation, docs/time-domain.md)")
        ->check(CLI::PositiveNumber);
    sub->add_flag("--from-rest", from_rest,
                  "start from q = q̇ = 0 instead of the frequency-domain steady state (or the "
                  "scenario's \"initial\")");
  }
  engine::TimeDomainOptions options(const models::Model& model) const {
    engine::TimeDomainOptions o;
    o.relative_tolerance = rtol;
    if (max_steps > 0) {
      o.max_steps = max_steps;
      o.max_steps_source = "--max-steps";
    } else if (model.analyses.time_domain_max_steps > 0) {
      o.max_steps = model.analyses.time_domain_max_steps;
      o.max_steps_source = "analyses.time_domain_max_steps";
    }
    if (max_order > 0) o.max_order = max_order;
    if (stald != "auto") o.stability_limit_detection = stald == "on";
    o.solver = solver == "structured" ? engine::TimeSolver::kStructured
               : solver == "dense"    ? engine::TimeSolver::kDense
               : solver == "band"     ? engine::TimeSolver::kBand
                                      : engine::TimeSolver::kAuto;
    o.excitation_angle = angle == "prescribed" ? engine::ExcitationAngle::kPrescribed
                                               : engine::ExcitationAngle::kActual;
    o.hysteretic_frequency = 2.0 * units::kPi * hysteretic_hz;
    o.fe_reduction = fe_reduction.empty() ? model.analyses.fe_reduction : fe_reduction == "on";
    o.fe_cutoff_ratio = fe_cutoff_ratio > 0 ? fe_cutoff_ratio : model.analyses.fe_cutoff_ratio;
    return o;
  }
};

/// A --csv file of simulate or runup: streamed to PATH.tmp, renamed to PATH when the command
/// finishes (never a half-written file under its name). When the command stops
/// early (a signal, a numerical failure), what was written is kept as PATH.incomplete.
class StreamedFile {
 public:
  explicit StreamedFile(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove(incomplete(), ec);  // of an earlier run
  }
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  ~StreamedFile() {
    std::error_code ec;
    if (!path_.empty() && !done_) std::filesystem::rename(temporary(), incomplete(), ec);
  }
  /// Where the command writes; "" without --csv.
  std::string temporary() const { return path_.empty() ? "" : path_ + ".tmp"; }
  std::string incomplete() const { return path_ + ".incomplete"; }
  void commit() {
    done_ = true;
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::rename(temporary(), path_, ec);
    if (ec) throw InputError(path_, "", "a writable output file (--csv)", ec.message());
  }

 private:
  std::string path_;
  bool done_ = false;
};

/// Levenshtein distance (insertions, deletions, substitutions) between a and b.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The candidate nearest to `word` when it is a plausible slip: at most a third of the word's
/// letters apart (at least 1), or one is a prefix of the other (`--outdir` for `--out`); "" else.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    std::size_t d = edit_distance(word, c);
    const bool prefix = c.size() > 2 && (word.rfind(c, 0) == 0 || c.rfind(word, 0) == 0);
    if (prefix) d = std::min<std::size_t>(d, 1);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

/// After a command-line error: "did you mean …?" for a misspelt command (the first word) or for
/// an option of the command that is not one of its options (docs/cli.md). "" when none is near.
std::string suggestion(const CLI::App& app, int argc, char** argv) {
  if (argc < 2) return {};
  const std::string first = argv[1];
  std::vector<std::string> commands;
  const CLI::App* sub = nullptr;
  for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(c->get_name());
    if (c->get_name() == first) sub = c;
  }
  if (sub == nullptr) {
    if (first.empty() || first[0] == '-') return {};
    const std::string n = nearest(first, commands);
    return n.empty()
               ? std::string()
               : fmt::format("torsim: unknown command \"{}\"; did you mean \"{}\"?", first, n);
  }
  std::vector<std::string> options;
  for (const CLI::Option* o : sub->get_options()) {
    for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
  }
  for (int i = 2; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() < 3) continue;
    word = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), word) != options.end()) continue;
    const std::string n = nearest(word, options);
    if (!n.empty()) {
      return fmt::format("torsim: {} has no option \"{}\"; did you mean \"{}\"?", first, word, n);
    }
  }
  return {};
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"torsim: torsional vibration of reciprocating-engine installations"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("torsim ") + kVersion);

  std::string scenario_path;
  bool json = false;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("scenario", scenario_path, "scenario file (JSON, docs/scenario-format.md)")
        ->required();
    sub->add_flag("--json", json, "machine-readable result on stdout, nothing else");
  };
  // Every subcommand is declared (name and description: `torsim --help` lists them), but only
  // the subcommands named by a word of argv get their options (the options of all
  // nine cost 0.9 M of the 3.4 M instructions of a whole `torsim check`). CLI11 matches a
  // subcommand by its exact name and consults its options only when it is invoked, so parsing,
  // `CMD --help` and every error message are those of the full set-up (docs/cli.md).
  const auto named = [&](const CLI::App* sub) {
    for (int i = 1; i < argc; ++i) {
      if (sub->get_name() == argv[i]) return true;
    }
    return false;
  };

  CLI::App* check = app.add_subcommand("check", "validate and summarise the model");
  if (named(check)) add_common(check);

  CLI::App* modes = app.add_subcommand("modes", "natural frequencies, mode shapes and nodes");
  std::string method = "eigen";
  int count = 0;
  if (named(modes)) {
    add_common(modes);
    modes->add_option("--method", method, "eigen (default) or holzer")
        ->check(CLI::IsMember({"eigen", "holzer"}));
    modes
        ->add_option("--count", count,
                     "number of modes, lowest first (default: all, or analyses.mode_count)")
        ->check(CLI::NonNegativeNumber);
  }

  CLI::App* excitation_cmd = app.add_subcommand(
      "excitation", "per-cylinder gas, inertia and total harmonic torques at one speed");
  double speed_rpm = 0;
  bool misfire = false;
  if (named(excitation_cmd)) {
    add_common(excitation_cmd);
    excitation_cmd
        ->add_option("--speed-rpm", speed_rpm, "reference-disc speed (default: rated speed)")
        ->check(CLI::PositiveNumber);
    excitation_cmd->add_flag("--misfire", misfire, "the misfiring (compression-only) cylinder");
  }

  CLI::App* forced =
      app.add_subcommand("forced", "frequency-domain steady state over the speed range");
  std::string speeds_text;
  if (named(forced)) {
    add_common(forced);
    forced->add_option("--speeds", speeds_text,
                       "FROM:TO:STEP in rpm (default: the operating range, 400 speeds)");
  }

  CLI::App* campbell = app.add_subcommand("campbell", "critical speeds in the operating range");
  if (named(campbell)) add_common(campbell);

  CLI::App* simulate = app.add_subcommand(
      "simulate", "time domain (CVODE) at constant speed until steady state or for --duration");
  TimeDomainCli simulate_td;
  double duration = 0;
  double cycle_tolerance = 1e-4;
  int max_cycles = 2000;
  std::string simulate_csv;
  if (named(simulate)) {
    add_common(simulate);
    simulate_td.add(simulate);
    simulate->add_option("--speed-rpm", speed_rpm, "reference-disc speed (default: rated speed)")
        ->check(CLI::PositiveNumber);
    simulate->add_option("--duration", duration, "integrate exactly this long [s]")
        ->check(CLI::PositiveNumber);
    simulate
        ->add_option("--cycle-tolerance", cycle_tolerance,
                     "steady when the half-ranges of consecutive working cycles agree to this "
                     "(relative, default 1e-4)")
        ->check(CLI::Range(1e-12, 1.0));
    simulate->add_option("--csv", simulate_csv,
                         "write the time history (shaft torques, disc speeds) of every cycle here");
    simulate
        ->add_option("--max-cycles", max_cycles, "give up after this many cycles (default 2000)")
        ->check(CLI::Range(2, 100000000));
  }

  CLI::App* runup = app.add_subcommand("runup", "time domain (CVODE) speed ramp FROM → TO");
  TimeDomainCli runup_td;
  double from_rpm = 0, to_rpm = 0, rate_rpm = 0;
  std::string csv_path;
  int samples_per_cycle = 720;
  double window_revolutions = 0;
  if (named(runup)) {
    add_common(runup);
    runup_td.add(runup);
    runup->add_option("--from", from_rpm, "start speed [rpm]")
        ->required()
        ->check(CLI::PositiveNumber);
    runup->add_option("--to", to_rpm, "end speed [rpm] (below --from: run-down)")
        ->required()
        ->check(CLI::PositiveNumber);
    runup->add_option("--rate", rate_rpm, "speed change [rpm/s]")
        ->required()
        ->check(CLI::PositiveNumber);
    runup->add_option("--csv", csv_path,
                      "write the time history (shaft torques, disc speeds) here");
    runup
        ->add_option("--samples-per-cycle", samples_per_cycle,
                     "samples per window for the half-ranges (default 720)")
        ->check(CLI::Range(16, 100000));
    runup
        ->add_option("--window-revolutions", window_revolutions,
                     "window of the half-ranges [reference revolutions] (default: the engine's "
                     "working cycle, one revolution without an engine)")
        ->check(CLI::PositiveNumber);
  }

  CLI::App* run = app.add_subcommand(
      "run", "the whole job: modes, Campbell, forced scan, time domain, assessment, report");
  std::string out_dir;
  bool strict = false, no_time_domain = false, run_misfire = false, no_plots = false;
  double runup_rate_rpm = 0;
  int threads = 0;
  if (named(run)) {
    add_common(run);
    run->add_option("--out", out_dir, "output directory (created)")->required();
    run->add_flag("--strict", strict, "exit 1 when a check fails");
    run->add_flag("--no-time-domain", no_time_domain,
                  "skip the steady state at rated speed and the run-up (time domain)");
    run->add_flag("--misfire", run_misfire, "also assess each cylinder misfiring in turn");
    run->add_flag("--no-plots", no_plots, "do not draw the report's plots (no gnuplot)");
    run->add_option("--threads", threads,
                    "threads of the forced scans (default 0: all cores); results are identical")
        ->check(CLI::Range(0, 1024));
    run->add_option("--runup-rate", runup_rate_rpm,
                    "run-up rate [rpm/s] (default: the operating range in 20 s)")
        ->check(CLI::PositiveNumber);
  }

  CLI::App* sweep = app.add_subcommand(
      "sweep", "parameter sweep of a scenario: cases, worst cases, tolerance envelopes, report");
  std::string sweep_path;
  int sweep_threads = 0;
  bool fresh = false;
  if (named(sweep)) {
    sweep->add_option("sweep", sweep_path, "sweep file (JSON, docs/sweep.md)")->required();
    sweep->add_flag("--json", json, "machine-readable result on stdout, nothing else");
    sweep->add_option("--out", out_dir, "output directory (created; holds the checkpoint)")
        ->required();
    sweep
        ->add_option("--threads", sweep_threads,
                     "cases in parallel on this machine (default: all cores); under mpirun each "
                     "rank computes one case at a time")
        ->check(CLI::Range(1, 4096));
    sweep->add_flag("--fresh", fresh,
                    "discard a checkpoint of another sweep in --out instead of refusing it");
    sweep->add_flag("--strict", strict, "exit 1 when a case fails a check");
    sweep->add_flag("--no-plots", no_plots, "do not draw the envelopes (no gnuplot)");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    if (const std::string hint = suggestion(app, argc, argv); !hint.empty())
      std::cerr << hint << '\n';
    return kExitBadInput;
  }

  if (sweep->parsed()) {
    // Under mpirun, the MPI backend is the sibling executable torsim-mpi
    // (engine/jobs/sweep_mpi.hpp): this one does not load libmpi. Before anything else happens in
    // this process.
    if (launched_by_mpirun() && !mpi_backend_available()) exec_mpi_backend(argv);
    install_interrupt_handlers();  // finished cases stay in the checkpoint (docs/sweep.md)
    SweepOptions o;
    o.out_dir = out_dir;
    o.write_outputs = write_sweep_outputs;
    o.threads = sweep_threads;
    o.fresh = fresh;
    o.plots = !no_plots;
    SweepRunInfo info;
    int ranks = 0;
    if (launched_by_mpirun()) {
      MpiSweepOutcome outcome = run_sweep_mpi(sweep_path, o);
      if (!outcome.root) return kExitOk;
      ranks = outcome.ranks;
      info = std::move(outcome.info);
    } else {
      info = run_sweep(load_sweep(sweep_path), o);
    }
    if (json) {
      nlohmann::ordered_json j;
      j["out"] = out_dir;
      j["cases"] = info.cases;
      j["failing_cases"] = info.failing;
      j["pass"] = info.failing == 0;
      j["resumed_cases"] = info.resumed;
      j["computed_cases"] = info.computed;
      j["mpi_ranks"] = ranks;
      j["files"] = info.files;
      j["notes"] = info.notes;
      std::cout << j.dump(2) << '\n';
    } else {
      fmt::print("sweep: {} cases written to {} ({} computed now, {} from the checkpoint{})\n",
                 info.cases, out_dir, info.computed, info.resumed,
                 ranks > 0 ? fmt::format(", {} MPI ranks", ranks) : std::string());
      fmt::print("  {} of {} cases pass every check{}\n", info.cases - info.failing, info.cases,
                 info.failing ? " — LIMITS EXCEEDED" : "");
      for (const std::string& n : info.notes) fmt::print("  note: {}\n", n);
      fmt::print("  report: {}/report.html\n", out_dir);
    }
    return strict && info.failing > 0 ? kExitLimitExceeded : kExitOk;
  }

  const models::Scenario scenario = models::load_scenario(scenario_path);
  const models::Model model = models::build_model(scenario);
  // Valid input that looks like a unit slip: warnings on stderr, never fatal (docs/cli.md).
  std::vector<std::string> warnings = models::plausibility_warnings(scenario);
  auto speed_option = [&](const char* option, double rpm) {
    if (rpm <= 0) return;
    if (auto w = models::speed_warning(scenario, option, units::rpm_to_rad_per_s(rpm)))
      warnings.push_back(*w);
  };
  if (excitation_cmd->parsed() || simulate->parsed()) speed_option("--speed-rpm", speed_rpm);
  if (runup->parsed()) {
    speed_option("--from", from_rpm);
    speed_option("--to", to_rpm);
  }
  for (const std::string& w : warnings) fmt::print(stderr, "torsim: warning: {}\n", w);

  if (check->parsed()) {
    if (json) {
      std::cout << engine::check_to_json(model).dump(2) << '\n';
    } else {
      print_check(model);
    }
  } else if (modes->parsed()) {
    engine::ModesOptions options;
    options.method =
        method == "holzer" ? engine::ModesMethod::kHolzer : engine::ModesMethod::kEigen;
    options.count = count > 0 ? count : model.analyses.mode_count;
    const engine::ModesResult result = engine::compute_modes(model, options);
    if (json) {
      std::cout << engine::modes_to_json(model, result).dump(2) << '\n';
    } else {
      print_modes(model, result);
    }
  } else if (excitation_cmd->parsed()) {
    const excitation::EngineExcitation engine_excitation(model);
    const double speed = speed_rpm > 0
                             ? units::rpm_to_rad_per_s(speed_rpm)
                             : engine::rated_speed(model, "excitation without --speed-rpm");
    const excitation::CylinderHarmonics h =
        engine_excitation.cylinder_harmonics(speed, misfire, model.analyses.max_order);
    const double mean = engine_excitation.mean_torque(speed);
    if (json) {
      std::cout << engine::excitation_to_json(h, mean).dump(2) << '\n';
    } else {
      print_excitation(h, mean);
    }
  } else if (forced->parsed()) {
    const engine::SpeedGrid grid = speeds_text.empty() ? engine::default_speed_grid(model, "forced")
                                                       : engine::parse_speed_grid(speeds_text);
    // Neither output shows the per-order amplitudes: not kept (2.4 MB of zeroed pages for
    // genset6's 400 speeds, 6 MB for shaftline80's).
    const engine::ForcedResult result =
        engine::run_forced(model, grid.speeds(), {.threads = 0, .keep_orders = false});
    if (json) {
      engine::write_forced_json(std::cout, model, result);
      std::cout << '\n';
    } else {
      print_forced(model, result);
    }
  } else if (simulate->parsed()) {
    engine::SimulateOptions options;
    // A line driven by events only may stand still: without --speed-rpm it does.
    const bool event_only = !model.engine && model.excitations.empty() && !model.events.empty();
    options.speed = speed_rpm > 0 ? units::rpm_to_rad_per_s(speed_rpm)
                    : event_only  ? 0.0
                                  : engine::rated_speed(model, "simulate without --speed-rpm");
    options.duration = duration;
    options.cycle_tolerance = cycle_tolerance;
    options.max_cycles = max_cycles;
    options.initial = simulate_td.from_rest ? engine::InitialState::kRest
                      : model.initial       ? engine::InitialState::kScenario
                                            : engine::InitialState::kSteadyState;
    options.time_domain = simulate_td.options(model);
    StreamedFile csv(simulate_csv);
    options.csv_path = csv.temporary();
    const engine::SimulateResult result = engine::run_simulate(model, options);
    csv.commit();
    if (json) {
      std::cout << engine::simulate_to_json(model, result).dump(2) << '\n';
    } else {
      print_simulate(model, result);
    }
  } else if (runup->parsed()) {
    engine::RunupOptions options;
    options.from = units::rpm_to_rad_per_s(from_rpm);
    options.to = units::rpm_to_rad_per_s(to_rpm);
    options.rate = units::rpm_to_rad_per_s(rate_rpm);
    options.initial = runup_td.from_rest ? engine::InitialState::kRest
                      : model.initial    ? engine::InitialState::kScenario
                                         : engine::InitialState::kSteadyState;
    options.time_domain = runup_td.options(model);
    options.samples_per_cycle = samples_per_cycle;
    options.window_revolutions =
        window_revolutions > 0 ? window_revolutions : model.analyses.runup_window_revolutions;
    StreamedFile csv(csv_path);
    options.csv_path = csv.temporary();
    // SIGINT/SIGTERM stop the run-up after the working cycle in progress.
    install_interrupt_handlers();
    // Progress on stderr only when it is a terminal and the run lasts (kProgressAfter).
    constexpr auto kProgressAfter = std::chrono::seconds(2);
    constexpr auto kProgressEvery = std::chrono::milliseconds(250);
    const auto started = std::chrono::steady_clock::now();
    const bool terminal = isatty(fileno(stderr)) != 0;
    auto last = started;
    bool shown = false;
    options.progress = [&](double fraction, double speed) {
      if (const int signal = interrupt_signal(); signal != 0) {
        if (shown) std::fprintf(stderr, "\n");
        throw Interrupted(fmt::format(
            "interrupted by signal {} during the run-up at {:.1f} rpm ({:.0f} % done): {}", signal,
            units::rad_per_s_to_rpm(speed), 100.0 * fraction,
            csv_path.empty() ? std::string("no result printed")
                             : fmt::format("{} holds the time history of the finished working "
                                           "cycles; no result printed",
                                           csv.incomplete())));
      }
      const auto now = std::chrono::steady_clock::now();
      if (!terminal || now - started < kProgressAfter || now - last < kProgressEvery) return;
      last = now;
      shown = true;
      std::fprintf(stderr, "\rrunup: %6.1f rpm, %3.0f %%", units::rad_per_s_to_rpm(speed),
                   100.0 * fraction);
      std::fflush(stderr);
    };
    const engine::RunupResult result = engine::run_runup(model, options);
    csv.commit();
    if (shown) std::fprintf(stderr, "\n");
    for (const std::string& w : result.warnings) fmt::print(stderr, "torsim: warning: {}\n", w);
    if (json) {
      std::cout << engine::runup_to_json(model, result).dump(2) << '\n';
    } else {
      print_runup(model, result);
    }
  } else if (run->parsed()) {
    install_interrupt_handlers();  // keep finished results on SIGINT/SIGTERM (docs/run.md)
    RunJobOptions o;
    o.out_dir = out_dir;
    o.time_domain = !no_time_domain;
    o.misfire_cases = run_misfire;
    o.plots = !no_plots;
    o.runup_rate = units::rpm_to_rad_per_s(runup_rate_rpm);
    o.threads = threads;
    o.warnings = warnings;
    const RunJobResults r = run_job_to_files(model, o);
    // The stages' warnings (the input's are on stderr already).
    for (std::size_t i = o.warnings.size(); i < r.warnings.size(); ++i)
      fmt::print(stderr, "torsim: warning: {}\n", r.warnings[i]);
    // The verdict of every case the job computed (normal firing and misfire cases).
    const bool pass = r.verdict.pass();
    if (json) {
      nlohmann::ordered_json j;
      j["out"] = out_dir;
      j["pass"] = pass;
      j["verdict"] = r.verdict.status_name();
      j["files"] = r.files;
      j["notes"] = r.notes;
      std::cout << j.dump(2) << '\n';
    } else {
      fmt::print("model: {} — run written to {} ({} files)\n", model.name, out_dir, r.files.size());
      fmt::print("  assessment: {}\n", r.verdict.headline());
      for (const engine::VerdictFailure& f : r.verdict.failures) {
        // An infinite ratio (a limit of 0, e.g. hammering without mean torque) is "unbounded".
        fmt::print("    FAIL {} {} ({}): ratio {}{}\n", f.kind, f.element, f.case_name,
                   std::isfinite(f.worst_ratio) ? fmt::format("{:.3g}", f.worst_ratio)
                                                : std::string("unbounded"),
                   std::isfinite(f.at_speed)
                       ? fmt::format(" at {:.1f} rpm", units::rad_per_s_to_rpm(f.at_speed))
                       : std::string());
      }
      for (const std::string& n : r.notes) fmt::print("  note: {}\n", n);
      fmt::print("  report: {}/report.html\n", out_dir);
    }
    if (strict && !pass) return kExitLimitExceeded;
  } else if (campbell->parsed()) {
    const engine::CampbellResult result = engine::run_campbell(model);
    if (json) {
      std::cout << engine::campbell_to_json(model, result).dump(2) << '\n';
    } else {
      print_campbell(model, result);
    }
  }
  return kExitOk;
}

}  // namespace torsim::engine
