#include "engine/jobs/run_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "engine/jobs/interrupt.hpp"
#include "engine/jobs/load_case.hpp"
#include "engine/jobs/passage_case.hpp"
#include "engine/jobs/study_options.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

namespace {

/// The worst of one check over a list of cases: the largest ratio and the case (index into the
/// list) that gives it; `index` < 0 when no case has the check.
struct WorstOfCheck {
  std::string kind;
  std::string element;
  bool pass = true;
  double worst_ratio = -std::numeric_limits<double>::infinity();
  int index = -1;
  double at_speed = std::numeric_limits<double>::quiet_NaN();
};

/// Worst case per check: for every check of any case (the base assessment's order first, then
/// the checks that only the cases produce, e.g. a barred range that normal firing does not
/// have), the largest ratio over `cases` and the case that gives it (the first on a tie).
std::vector<WorstOfCheck> worst_per_check(const Assessment& base,
                                          const std::vector<const Assessment*>& cases) {
  std::vector<std::pair<std::string, std::string>> keys;
  auto add = [&](const Check& c) {
    for (const auto& k : keys) {
      if (k.first == c.kind && k.second == c.element) return;
    }
    keys.emplace_back(c.kind, c.element);
  };
  for (const Check& c : base.checks) add(c);
  for (const Assessment* a : cases) {
    for (const Check& c : a->checks) add(c);
  }
  std::vector<WorstOfCheck> worst;
  for (const auto& [kind, element] : keys) {
    WorstOfCheck w;
    w.kind = kind;
    w.element = element;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      for (const Check& c : cases[i]->checks) {
        if (c.kind != kind || c.element != element) continue;
        w.pass = w.pass && c.pass;
        if (w.index < 0 || c.worst_ratio > w.worst_ratio) {
          w.worst_ratio = c.worst_ratio;
          w.index = static_cast<int>(i);
          w.at_speed = c.at_speed;
        }
      }
    }
    if (w.index >= 0) worst.push_back(w);
  }
  return worst;
}

/// Worst misfire case per check (worst_per_check over the cylinders).
std::vector<MisfireCase> worst_misfire_cases(const RunJobResults& r) {
  std::vector<const Assessment*> cases;
  for (const MisfireAssessment& m : r.misfire) cases.push_back(&m.assessment);
  std::vector<MisfireCase> out;
  for (const WorstOfCheck& w : worst_per_check(r.assessment, cases)) {
    const MisfireAssessment& m = r.misfire[static_cast<std::size_t>(w.index)];
    out.push_back({w.kind, w.element, w.pass, w.worst_ratio, m.cylinder, w.at_speed, m.name});
  }
  return out;
}

/// Worst part-load case per check (worst_per_check over the loads).
std::vector<PartLoadCase> worst_part_load_cases(const RunJobResults& r) {
  std::vector<const Assessment*> cases;
  for (const PartLoadAssessment& p : r.part_load) cases.push_back(&p.assessment);
  std::vector<PartLoadCase> out;
  for (const WorstOfCheck& w : worst_per_check(r.assessment, cases)) {
    out.push_back({w.kind, w.element, w.pass, w.worst_ratio,
                   r.part_load[static_cast<std::size_t>(w.index)].fraction, w.at_speed});
  }
  return out;
}

/// The shafts that the report draws per-order curves of (a limit plot each): the model's
/// shafts named in limits.shafts or limits.couplings, in model order.
std::vector<std::size_t> checked_shafts(const models::Model& model,
                                        const models::LimitsSpec& limits) {
  std::vector<std::size_t> out;
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    const std::string& id = model.shafts[s].id;
    if (limits.shafts.count(id) > 0 || limits.couplings.count(id) > 0) out.push_back(s);
  }
  return out;
}

/// A ratio for "which is worse": NaN ranks below every number.
double ratio_rank(double ratio) {
  return std::isnan(ratio) ? -std::numeric_limits<double>::infinity() : ratio;
}

/// Keeps, for each checked shaft, the per-order curves of the misfire case `c` (cylinder `cyl`)
/// when its largest ratio over the shaft's checks exceeds that of the case kept so far
/// (MisfireOrders: the first cylinder on a tie, as the cases run in cylinder-list order).
void keep_worst_misfire_orders(const models::Model& model, const std::vector<std::size_t>& checked,
                               const models::CylinderData& cyl, const LoadCaseResult& c,
                               std::vector<MisfireOrders>& kept) {
  for (const std::size_t s : checked) {
    const std::string& id = model.shafts[s].id;
    const Check* worst = nullptr;
    for (const Check& k : c.assessment.checks) {
      if (k.element != id) continue;
      if (!worst || ratio_rank(k.worst_ratio) > ratio_rank(worst->worst_ratio)) worst = &k;
    }
    if (!worst) continue;
    auto it = std::find_if(kept.begin(), kept.end(),
                           [&](const MisfireOrders& m) { return m.element == id; });
    if (it != kept.end() && !(ratio_rank(worst->worst_ratio) > ratio_rank(it->worst_ratio)))
      continue;
    const ShaftResponse& response = c.forced.shafts[s];
    MisfireOrders m{id,
                    cyl.number,
                    cyl.name,
                    worst->kind,
                    worst->worst_ratio,
                    worst->at_speed,
                    c.forced.orders,
                    response.vibratory_torque,
                    response.order_torque};
    if (it == kept.end()) {
      kept.push_back(std::move(m));
    } else {
      *it = std::move(m);
    }
  }
}

/// Between stages: on SIGINT/SIGTERM keep what is finished (results.json marked incomplete).
void check_interrupt(const models::Model& model, const models::Study& study, const RunJobResults& r,
                     const RunJobOptions& o, RunSink& sink, const std::string& next) {
  const int signal = interrupt_signal();
  if (signal == 0) return;
  RunJobResults partial = r;
  partial.verdict =
      job_verdict(r, false, fmt::format("interrupted by signal {} before {}", signal, next));
  sink.write_results(model, study, partial, false);
  throw Interrupted(
      fmt::format("interrupted by signal {} before {}: {}/results.json holds what was finished "
                  "(\"complete\": false); the report was not written",
                  signal, next, o.out_dir));
}

/// The start of stage `next`: check_interrupt, then RunJobOptions::progress.
void begin_stage(const models::Model& model, const models::Study& study, const RunJobResults& r,
                 const RunJobOptions& o, RunSink& sink, const std::string& next) {
  check_interrupt(model, study, r, o, sink, next);
  if (o.progress) o.progress(next);
}

/// Where run took a time-domain option from, per field (as validate() names it): the scenario
/// key or run flag the message names, and how the problem's texts name the field.
using RunOptionSources = std::map<std::string, std::pair<OptionSource, std::string>>;

/// Throws the InputError of `problem` (a field of `options`) at its source; the OptionError
/// itself for a field that run does not set. Nothing without a problem.
void check_run_option(const std::optional<OptionProblem>& problem, const char* options,
                      const RunOptionSources& sources) {
  if (!problem) return;
  const auto source = sources.find(problem->field);
  if (source == sources.end()) throw OptionError(options, *problem);
  throw option_input_error(*problem, source->second.first, [&](const std::string& field) {
    const auto named = sources.find(field);
    return named != sources.end() ? named->second.second : std::string(options) + "." + field;
  });
}

/// The sources of the time-domain options that run takes from the scenario (both analyses).
RunOptionSources time_domain_sources(const models::Study& study) {
  const std::string& file = study.source_file;
  return {{"time_domain.max_steps",
           {{file, "/analyses/time_domain_max_steps"}, "analyses.time_domain_max_steps"}},
          {"time_domain.fe_cutoff_ratio",
           {{file, "/analyses/fe_cutoff_ratio"}, "analyses.fe_cutoff_ratio"}}};
}

/// Default duration of the run-up over the passage range [s] (a typical test-bed ramp).
constexpr double kDefaultRunupDuration = 20.0;

/// The scenario key an end of the passage range comes from (its own key, else the continuous
/// range's end it defaults to: speed_min_rpm/speed_max_rpm or the constant speed's band).
std::pair<OptionSource, std::string> passage_source(const models::Study& study, bool lower) {
  const models::OperatingSpec& op = *study.operating;
  const bool own = lower ? op.passage_min > 0 && op.passage_min < op.speed_min
                         : op.passage_max > 0 && op.passage_max > op.speed_max;
  const std::string key = own                ? (lower ? "passage_min_rpm" : "passage_max_rpm")
                          : op.governor_band ? "constant_speed/governor_band_percent"
                          : lower            ? "speed_min_rpm"
                                             : "speed_max_rpm";
  std::string dotted = "operating." + key;
  std::replace(dotted.begin(), dotted.end(), '/', '.');
  return {{study.source_file, "/operating/" + key}, dotted};
}

/// The run-down (with a barred range in normal firing: the passage range top to bottom at the
/// run-up's rate, options `up` otherwise) and the transient assessment of the passages
/// (docs/run.md "Passages"): into r.rundown and r.passage.
void run_passages(const models::Model& model, const models::Study& study,
                  const RunJobOptions& options, RunSink& sink, const RunupOptions& up,
                  RunJobResults& r) {
  std::vector<PassageSeries> passages{passage_series(model, *r.runup, "run-up")};
  if (!r.assessment.barred_ranges.empty()) {
    begin_stage(model, study, r, options, sink, "the run-down");
    RunupOptions down = up;
    std::swap(down.from, down.to);
    down.progress = [&](double fraction, double speed) {
      check_interrupt(model, study, r, options, sink, "the run-down's end");
      if (options.progress) {
        options.progress(fmt::format("the run-down, {:.0f} rpm, {:.0f} %",
                                     units::rad_per_s_to_rpm(speed), 100 * fraction));
      }
    };
    // The same ramp reversed: the run-up's options were validated (validate() is symmetric in
    // from and to).
    r.rundown = run_runup(model, down);
    for (const std::string& w : r.rundown->warnings) r.warnings.push_back("run-down: " + w);
    passages.push_back(passage_series(model, *r.rundown, "run-down"));
  }
  r.passage = assess_passages(study.limits, passages, study.operating->rated_speed);
}

/// The stages of the job, filling r as they finish (run_job keeps r when one fails);
/// `before_time_domain` is set when every stage before the time domain has finished.
void run_stages(const models::Model& model, const models::Study& study,
                const RunJobOptions& options, RunSink& sink, RunJobResults& r,
                bool& before_time_domain);

}  // namespace

std::string part_load_case_name(double fraction) {
  return fmt::format("part load {:g} %", 100 * fraction);
}

Verdict job_verdict(const RunJobResults& r, bool complete, const std::string& incomplete_reason) {
  std::vector<AssessedCase> cases;
  if (!r.assessment.checks.empty() || complete) cases.push_back({"normal firing", &r.assessment});
  for (const MisfireAssessment& m : r.misfire) {
    cases.push_back({fmt::format("cylinder {} misfiring", m.name), &m.assessment});
  }
  for (const PartLoadAssessment& p : r.part_load) {
    cases.push_back(
        {.name = part_load_case_name(p.fraction), .assessment = &p.assessment, .part_load = true});
  }
  // The passages' checks (run-up and run-down in the time domain) as one case.
  Assessment passages;
  if (r.passage) {
    passages.checks = r.passage->checks;
    cases.push_back({.name = kPassageCaseName, .assessment = &passages, .passage = true});
  }
  for (const TransientCaseResult& t : r.transient_cases) {
    cases.push_back(
        {.name = transient_case_title(t.name), .assessment = &t.assessment, .transient = true});
  }
  return compute_verdict(cases, complete, incomplete_reason);
}

RunJobResults run_job(const models::Model& model, const models::Study& study,
                      const RunJobOptions& options, RunSink& sink) {
  if (!study.operating) {
    throw InputError(study.source_file, "/operating",
                     "an \"operating\" object (speed range and rated speed) for torsim run",
                     "none");
  }
  sink.prepare();
  RunJobResults r;
  r.warnings = options.warnings;
  bool before_time_domain = false;
  try {
    run_stages(model, study, options, sink, r, before_time_domain);
  } catch (const NumericalError& e) {
    // Keep what was finished: the partial results, marked incomplete, then report the
    // failure as usual (exit 3 in main).
    r.notes.push_back(std::string("stopped by a numerical failure: ") + e.what());
    r.verdict =
        job_verdict(r, false,
                    std::string("the job stopped with a numerical failure (") +
                        (before_time_domain ? "in the time domain" : "before the time domain") +
                        "); the results shown are those of the stages that finished");
    if (before_time_domain) {
      // The frequency-domain stages are complete: their CSVs and the report (which shows what
      // is there, with this note), written as after a full run.
      const WrittenFiles report = sink.write_report(model, study, r);
      r.files = report.files;
      r.plots_drawn = report.plots_drawn;
      for (const std::string& n : report.notes) r.notes.push_back(n);
      r.files.push_back("results.json");
    }
    sink.write_results(model, study, r, false);
    throw;
  }
  return r;
}

namespace {

void run_stages(const models::Model& model, const models::Study& study,
                const RunJobOptions& options, RunSink& sink, RunJobResults& r,
                bool& before_time_domain) {
  const models::OperatingSpec& op = *study.operating;

  ModesOptions mo;
  mo.count = study.analyses.mode_count;
  r.modes = compute_modes(model, mo);
  begin_stage(model, study, r, options, sink, "the Campbell diagram");
  r.campbell = run_campbell(model, campbell_options(study, "campbell"));
  begin_stage(model, study, r, options, sink, "the forced scan");

  r.grid = default_speed_grid(study, "run");
  const std::vector<double> speeds = r.grid.speeds();
  LoadCaseResult normal = compute_load_case(model, study, speeds, std::nullopt, options.threads);
  r.forced = std::move(normal.forced);
  r.mean = std::move(normal.mean);
  r.assessment = std::move(normal.assessment);
  ForcedScanOptions rated = forced_scan_options(study);
  rated.keep_phasors = true;
  rated.threads = options.threads;
  r.rated = run_forced(model, {op.rated_speed}, rated);
  const bool misfire_cases = options.misfire_cases || study.analyses.misfire_cases;
  const bool time_domain = options.time_domain && study.analyses.time_domain;
  const double runup_rate = options.runup_rate > 0 ? options.runup_rate
                            : study.analyses.runup_rate > 0
                                ? study.analyses.runup_rate
                                : (op.passage_to() - op.passage_from()) / kDefaultRunupDuration;
  check_interrupt(model, study, r, options, sink, "the misfire cases");

  if (misfire_cases) {
    if (!model.engine) {
      r.notes.push_back("misfire cases asked for, but the scenario has no engine: skipped");
    } else {
      // Each cylinder misfiring, against the misfire limits (docs/assessment.md).
      // Every cylinder of every bank (models/engine_cylinders.hpp).
      const std::vector<std::size_t> checked = checked_shafts(model, study.limits);
      for (const models::CylinderData& cyl : model.cylinders) {
        const std::vector<int> misfiring = {cyl.number};
        if (options.progress) {
          options.progress(fmt::format("misfire case {} of {}: cylinder {}", cyl.number,
                                       model.cylinders.size(), cyl.name));
        }
        LoadCaseResult c = compute_load_case(model, study, speeds, misfiring, options.threads);
        check_interrupt(model, study, r, options, sink, "the next misfire case");
        // Only the per-order curves of the worst case per checked shaft outlive the scan.
        keep_worst_misfire_orders(model, checked, cyl, c, r.misfire_orders);
        r.misfire.push_back({cyl.number, cyl.name, std::move(c.assessment)});
      }
      r.misfire_worst = worst_misfire_cases(r);
    }
  }

  if (!study.analyses.part_load_fractions.empty()) {
    // Each load at constant p_mi over the continuous range, against the normal limits
    // (docs/run.md "Part-load cases"; the loader checked that the excitation depends on p_mi).
    const double rated_pmi = load_line_pressure_at(model, op.rated_speed);
    const std::vector<double> load_speeds = part_load_speeds(study, speeds);
    for (std::size_t i = 0; i < study.analyses.part_load_fractions.size(); ++i) {
      const double f = study.analyses.part_load_fractions[i];
      begin_stage(model, study, r, options, sink,
                  fmt::format("part-load case {} of {}: {:g} %", i + 1,
                              study.analyses.part_load_fractions.size(), 100 * f));
      const models::Model at_load = part_load_model(model, f * rated_pmi);
      LoadCaseResult c =
          compute_load_case(at_load, study, load_speeds, std::nullopt, options.threads);
      r.part_load.push_back({f, f * rated_pmi, std::move(c.assessment)});
    }
    r.part_load_worst = worst_part_load_cases(r);
  }

  before_time_domain = true;
  if (time_domain) {
    // Without the scenario's events: they are simulate's and the transient cases' content.
    const models::Model steady_model = without_events(model);
    const TimeDomainOptions td = time_domain_options(study);
    SimulateOptions so;
    so.speed = op.rated_speed;
    so.time_domain = td;
    so.time_domain.ice = false;  // the steady state, without the scenario's ice impacts
    // Problems named by the scenario keys (or run's flags) the options came from. run states no
    // duration: a scenario with events has no steady state to find.
    RunOptionSources simulate_sources = time_domain_sources(study);
    simulate_sources["speed"] = {{study.source_file, "/operating/rated_speed_rpm"},
                                 "operating.rated_speed_rpm"};
    simulate_sources["duration"] = {{study.source_file, "/events"}, "events"};
    check_run_option(so.validate(steady_model), "SimulateOptions", simulate_sources);
    begin_stage(model, study, r, options, sink, "the steady state at rated speed");
    if (options.progress) {
      so.progress = [&](double t) {
        options.progress(fmt::format("the steady state at rated speed, {:.3g} s simulated", t));
      };
    }
    r.simulate = run_simulate(steady_model, so);
    begin_stage(model, study, r, options, sink, "the run-up");
    RunupOptions ro;
    ro.progress = [&](double fraction, double speed) {
      check_interrupt(model, study, r, options, sink, "the run-up's end");
      if (options.progress) {
        options.progress(fmt::format("the run-up, {:.0f} rpm, {:.0f} %",
                                     units::rad_per_s_to_rpm(speed), 100 * fraction));
      }
    };
    // Over the passage range: the start from its lowest speed up to its highest (docs/run.md).
    ro.from = op.passage_from();
    ro.to = op.passage_to();
    ro.rate = runup_rate;
    ro.window_revolutions = study.analyses.runup_window_revolutions;
    ro.time_domain = td;
    RunOptionSources runup_sources = time_domain_sources(study);
    runup_sources["from"] = passage_source(study, true);
    runup_sources["to"] = passage_source(study, false);
    runup_sources["rate"] =
        options.runup_rate > 0
            ? std::pair<OptionSource, std::string>{{"command line", "--runup-rate"}, "--runup-rate"}
        : study.analyses.runup_rate > 0
            ? std::pair<OptionSource, std::string>{{study.source_file,
                                                    "/analyses/runup_rate_rpm_per_s"},
                                                   "analyses.runup_rate_rpm_per_s"}
            // The default: the passage range in 20 s.
            : std::pair<OptionSource, std::string>{{study.source_file, "/operating"},
                                                   "analyses.runup_rate_rpm_per_s"};
    runup_sources["window_revolutions"] = {
        {study.source_file, "/analyses/runup_window_revolutions"},
        "analyses.runup_window_revolutions"};
    check_run_option(ro.validate(steady_model), "RunupOptions", runup_sources);
    r.runup = run_runup(steady_model, ro);
    for (const std::string& w : r.runup->warnings) r.warnings.push_back(w);
    run_passages(steady_model, study, options, sink, ro, r);
  } else {
    r.notes.push_back("time domain (steady state at rated speed, run-up) not run: disabled");
  }
  if (options.time_domain && !study.analyses.transient_cases.empty()) {
    // The transient cases (engine/jobs/transient_cases.hpp), each from its own steady state.
    const auto& cases = study.analyses.transient_cases;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const std::string doing =
          fmt::format("transient case {} of {}: {}", i + 1, cases.size(), cases[i].name);
      begin_stage(model, study, r, options, sink, doing);
      r.transient_cases.push_back(run_transient_case(model, study, cases[i], [&](double t) {
        if (options.progress) options.progress(fmt::format("{}, {:.3g} s simulated", doing, t));
      }));
    }
  }

  begin_stage(model, study, r, options, sink, "the report");
  r.verdict = job_verdict(r, true);
  // Files: CSVs and the report first, results.json last.
  const WrittenFiles report = sink.write_report(model, study, r);
  r.files = report.files;
  r.plots_drawn = report.plots_drawn;
  for (const std::string& n : report.notes) r.notes.push_back(n);

  r.files.push_back("results.json");
  sink.write_results(model, study, r, true);
}

}  // namespace

}  // namespace torsim::engine
