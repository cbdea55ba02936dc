/// \file
/// The transient cases of `run` and `sweep` (transient_cases.hpp).

#include "engine/jobs/transient_cases.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "engine/jobs/study_options.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

namespace {

/// M68 τ_T is defined up to λ = 0.8 (docs/references.md §1.3; m68_transient_limit is NaN above).
constexpr double kM68TransientEnd = 0.8;

/// The history's disc speed columns [rpm] → each disc's extremes (own speed [rad/s]). The CSV
/// holds time_s, one torque per shaft, then one speed per disc (Sampling::start_csv).
std::vector<SpeedExtremes> speed_extremes(const models::Model& model, const std::string& csv) {
  const std::size_t first = 1 + model.shafts.size(), nd = model.discs.size();
  std::vector<SpeedExtremes> out(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    out[d].disc = model.discs[d].id;
    out[d].min = std::numeric_limits<double>::infinity();
    out[d].max = -std::numeric_limits<double>::infinity();
  }
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // the header
  std::vector<double> row;
  while (std::getline(in, line)) {
    row.clear();
    const char* p = line.c_str();
    while (*p != '\0') {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      p = *end == ',' ? end + 1 : end;
      if (end == p && *p != '\0') break;
    }
    if (row.size() < first + nd) continue;
    for (std::size_t d = 0; d < nd; ++d) {
      const double w = units::rpm_to_rad_per_s(row[first + d]);
      if (w < out[d].min) out[d].min = w, out[d].min_time = row[0];
      if (w > out[d].max) out[d].max = w, out[d].max_time = row[0];
    }
  }
  return out;
}

}  // namespace

std::vector<TransientCheck> transient_peak_checks(const models::Model& model,
                                                  const models::LimitsSpec& limits,
                                                  const SimulateResult& result, double lambda) {
  std::vector<TransientCheck> out;
  const auto add = [&](const std::string& id, const char* kind, const char* limit,
                       const char* quantity, double allowed, double actual, double time,
                       bool stress, std::string note) {
    TransientCheck t;
    t.check.kind = kind;
    t.check.element = id;
    t.check.worst_ratio = actual / allowed;
    t.check.pass = actual <= allowed;
    t.check.at_speed = result.speed;
    t.check.peak_ratio = t.check.worst_ratio;
    t.check.peak_at_speed = result.speed;
    t.check.speed_range = "transient";
    t.check.note = std::move(note);
    t.limit = limit;
    t.quantity = quantity;
    t.allowed = allowed;
    t.actual = actual;
    t.time = time;
    t.stress = stress;
    out.push_back(std::move(t));
  };
  for (std::size_t i = 0; i < model.shafts.size() && i < result.shafts.size(); ++i) {
    const ShaftSteady& s = result.shafts[i];
    const std::string& id = model.shafts[i].id;
    const auto c = limits.couplings.find(id);
    if (c != limits.couplings.end() && c->second.tkmax && s.peak_torque >= 0) {
      const bool transmitted = s.peak_transmitted_torque >= 0;
      add(id, "transient_tkmax", "coupling T_Kmax",
          transmitted ? "peak transmitted torque" : "peak torque", *c->second.tkmax,
          transmitted ? s.peak_transmitted_torque : s.peak_torque,
          transmitted ? s.peak_transmitted_time : s.peak_time, false, "");
    }
    const auto l = limits.shafts.find(id);
    if (l == limits.shafts.end()) continue;
    if (l->second.allowable_peak_torque && s.peak_torque >= 0) {
      add(id, "transient_peak_torque", "allowable peak torque", "peak torque",
          *l->second.allowable_peak_torque, s.peak_torque, s.peak_time, false, "");
    }
    if (l->second.rule == models::ShaftRule::kIacsM68 && std::isfinite(lambda) &&
        lambda <= kM68TransientEnd) {
      // Each checked section (the frequency domain's choice, checked_sections) against its own
      // τ_T (its own C_D); the worst one. Every section with the shaft's half-range.
      ShaftSeries series;
      series.vibratory_torque = {s.vibratory_torque};
      for (const StressSection& x : stress_sections(model, static_cast<int>(i)))
        series.sections.push_back({x, {s.vibratory_torque}});
      double worst = -1, tau = 0, allowed = 0;
      std::string where;
      for (const SectionSeries& x : checked_sections(id, l->second, series)) {
        const double t = nominal_shear_stress(x.vibratory_torque.front(), x.where.outer_diameter,
                                              x.where.inner_diameter);
        const double a = m68_transient_limit(
            M68Shaft{l->second.tensile_strength, l->second.ck, x.where.outer_diameter}, lambda);
        if (t / a > worst) worst = t / a, tau = t, allowed = a, where = x.where.label;
      }
      if (worst >= 0) {
        add(id, "m68_transient", "M68 tau_T", "half-range stress of the run", allowed, tau, -1,
            true,
            fmt::format("half-range (max - min)/2 of the torque over the whole run at {}, "
                        "lambda = {:.3f}",
                        where, lambda));
        out.back().check.section = where;
      }
    }
  }
  return out;
}

models::Model without_events(const models::Model& model) {
  models::Model m = model;
  m.events.clear();
  return m;
}

models::Model transient_case_model(const models::Model& model, const models::TransientCaseSpec& c) {
  models::Model m = model;
  m.events.clear();
  for (const std::size_t i : c.events) m.events.push_back(model.events.at(i));
  m.ice.clear();
  for (const std::size_t i : c.ice) m.ice.push_back(model.ice.at(i));
  if (!c.governor) m.governor.reset();
  return m;
}

std::string transient_case_title(const std::string& name) {
  return "transient case " + name;
}

TransientCaseResult run_transient_case(const models::Model& model, const models::Study& study,
                                       const models::TransientCaseSpec& c,
                                       const std::function<void(double)>& progress) {
  const models::Model m = transient_case_model(model, c);
  TransientCaseResult r;
  r.name = c.name;
  r.kind = c.kind;
  r.speed = c.speed;
  r.duration = c.duration;
  r.events = c.events;
  r.ice = c.ice;
  r.governor = m.governor.has_value();
  // The time-domain options as `run` and `simulate` take them from the scenario.
  SimulateOptions so;
  so.speed = c.speed;
  so.duration = c.duration;
  so.time_domain = time_domain_options(study);
  if (const auto p = so.validate(m)) {
    // Named at the case (its speed and duration) or at the scenario key the option came from.
    static const std::map<std::string, std::string> keys = {{"speed", "/speed_rpm"},
                                                            {"duration", "/duration_s"}};
    const auto k = keys.find(p->field);
    const std::string path =
        k != keys.end()                             ? c.path + k->second
        : p->field == "time_domain.max_steps"       ? "/analyses/time_domain_max_steps"
        : p->field == "time_domain.fe_cutoff_ratio" ? "/analyses/fe_cutoff_ratio"
                                                    : c.path;
    throw option_input_error(*p, {study.source_file, path},
                             [&](const std::string& field) { return "SimulateOptions." + field; });
  }
  std::ostringstream csv;
  so.csv = &csv;
  if (progress) so.progress = progress;
  try {
    r.simulate = run_simulate(m, so);
  } catch (const NumericalError& e) {
    throw NumericalError(fmt::format("{}: {}", transient_case_title(c.name), e.what()));
  }
  r.history_csv = std::move(csv).str();
  r.speeds = speed_extremes(m, r.history_csv);
  const double lambda = study.operating && study.operating->rated_speed > 0
                            ? c.speed / study.operating->rated_speed
                            : std::numeric_limits<double>::quiet_NaN();
  r.checks = transient_peak_checks(m, study.limits, r.simulate, lambda);
  for (const TransientCheck& t : r.checks) r.assessment.checks.push_back(t.check);
  return r;
}

}  // namespace torsim::engine
