#include "engine/output/run_files.hpp"

#include <cmath>
#include <filesystem>
#include <system_error>

#include "engine/output/assessment_json.hpp"
#include "engine/output/report/report.hpp"
#include "engine/output/report/transient_section.hpp"
#include "engine/output/results_json.hpp"
#include "models/core/atomic_file.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

/// The fields a worst case of a check over extra cases has in common (MisfireCase,
/// PartLoadCase): check kind, element, verdict, worst ratio and its speed.
template <class Worst>
Json worst_case_json(const Worst& w) {
  Json j;
  j["kind"] = w.kind;
  j["element"] = w.element;
  j["pass"] = w.pass;
  j["worst_ratio"] = std::isfinite(w.worst_ratio) ? Json(w.worst_ratio) : Json(nullptr);
  j["at_rpm"] =
      std::isfinite(w.at_speed) ? Json(units::rad_per_s_to_rpm(w.at_speed)) : Json(nullptr);
  return j;
}

Json misfire_to_json(const models::Model& model, const RunJobResults& r) {
  // A cylinder as the scenario names it: a number (in-line), a name such as "B3" (engine.banks).
  const bool named = model.engine && models::has_named_cylinders(*model.engine);
  Json cases = Json::array();
  for (const MisfireCase& m : r.misfire_worst) {
    Json j = worst_case_json(m);
    j["misfiring_cylinder"] = named ? Json(m.cylinder_name) : Json(m.cylinder);
    cases.push_back(j);
  }
  return cases;
}

/// The part-load cases (their loads) and the worst case per check.
Json part_load_to_json(const RunJobResults& r) {
  Json j;
  Json cases = Json::array();
  for (const PartLoadAssessment& p : r.part_load) {
    Json c;
    c["percent"] = 100 * p.fraction;
    c["mean_indicated_pressure_bar"] = p.mean_indicated_pressure / units::kBarToPa;
    c["pass"] = p.assessment.pass();
    cases.push_back(c);
  }
  j["cases"] = cases;
  Json worst = Json::array();
  for (const PartLoadCase& w : r.part_load_worst) {
    Json c = worst_case_json(w);
    c["percent"] = 100 * w.fraction;
    worst.push_back(c);
  }
  j["worst"] = worst;
  return j;
}

/// The transient cases (docs/run.md "Transient cases").
Json transient_cases_to_json(const models::Model& model, const RunJobResults& r) {
  Json out = Json::array();
  for (const TransientCaseResult& t : r.transient_cases) {
    Json j;
    j["name"] = t.name;
    j["kind"] = t.kind;
    j["speed_rpm"] = units::rad_per_s_to_rpm(t.speed);
    j["duration_s"] = t.duration;
    j["governor"] = t.governor;
    j["events"] = t.events.size();
    j["ice_sequences"] = t.ice.size();
    j["pass"] = t.assessment.pass();
    j["checks"] = transient_checks_to_json(t.checks);
    Json speeds = Json::object();
    for (const SpeedExtremes& s : t.speeds) {
      speeds[s.disc] = {{"min_rpm", units::rad_per_s_to_rpm(s.min)},
                        {"min_time_s", s.min_time},
                        {"max_rpm", units::rad_per_s_to_rpm(s.max)},
                        {"max_time_s", s.max_time}};
    }
    j["speeds"] = speeds;
    j["history_csv"] = transient_history_file(t.name);
    j["simulate"] = simulate_to_json(model, t.simulate);
    out.push_back(j);
  }
  return out;
}

}  // namespace

Json run_results_json(const models::Model& model, const RunJobResults& r, bool complete) {
  Json j;
  j["torsim"] = 1;
  j["name"] = model.name;
  j["scenario"] = model.source_file;
  j["complete"] = complete;
  if (!r.modes.modes.empty()) j["modes"] = modes_to_json(model, r.modes);
  if (!r.campbell.natural_frequencies.empty() || !r.campbell.critical_speeds.empty())
    j["campbell"] = campbell_to_json(model, r.campbell);
  if (!r.forced.speeds.empty()) j["forced"] = forced_to_json(model, r.forced);
  if (r.simulate) j["simulate"] = simulate_to_json(model, *r.simulate);
  if (r.runup) j["runup"] = runup_to_json(model, *r.runup);
  if (!r.transient_cases.empty()) j["transient_cases"] = transient_cases_to_json(model, r);
  if (r.rundown) j["rundown"] = runup_to_json(model, *r.rundown);
  if (complete || !r.assessment.checks.empty()) {
    j["assessment"] = assessment_to_json(r.assessment);
    if (!r.misfire.empty()) j["assessment"]["misfire"] = misfire_to_json(model, r);
    if (!r.part_load.empty()) j["assessment"]["part_load"] = part_load_to_json(r);
    if (r.passage) j["assessment"]["passages"] = passages_to_json(*r.passage);
    j["assessment"]["pass"] = r.verdict.pass();
  }
  j["verdict"] = verdict_to_json(r.verdict);
  j["warnings"] = r.warnings;
  j["notes"] = r.notes;
  j["files"] = r.files;
  return j;
}

void RunFiles::prepare() {
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  if (ec || !fs::is_directory(out_dir_)) {
    throw InputError(out_dir_, "", "a directory for the results (--out)",
                     ec ? ec.message() : "not a directory");
  }
  // A results.json in DIR must belong to this run: remove the one of an earlier run first.
  fs::remove(fs::path(out_dir_) / "results.json", ec);
}

WrittenFiles RunFiles::write_report(const models::Model& model, const models::Study& study,
                                    const RunJobResults& r) {
  return engine::write_report(model, study, r, out_dir_, plots_);
}

void RunFiles::write_results(const models::Model& model, const models::Study& /*study*/,
                             const RunJobResults& r, bool complete) {
  write_file_atomically((fs::path(out_dir_) / "results.json").string(),
                        run_results_json(model, r, complete).dump(1) + "\n");
}

RunJobResults run_job_to_files(const models::Model& model, const models::Study& study,
                               const RunJobOptions& options) {
  RunFiles files(options.out_dir, options.plots);
  return run_job(model, study, options, files);
}

}  // namespace torsim::engine
