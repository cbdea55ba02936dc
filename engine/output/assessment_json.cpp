#include "engine/output/assessment_json.hpp"

#include <cmath>
#include <utility>

#include "models/core/units.hpp"

namespace torsim::engine {

nlohmann::ordered_json assessment_to_json(const Assessment& a) {
  using nlohmann::ordered_json;
  const auto number = [](double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(); };
  const auto rpm = [&](double speed) { return number(units::rad_per_s_to_rpm(speed)); };
  ordered_json checks = ordered_json::array();
  for (const Check& c : a.checks) {
    ordered_json j;
    j["kind"] = c.kind;
    j["element"] = c.element;
    j["pass"] = c.pass;
    j["worst_ratio"] = number(c.worst_ratio);
    j["at_rpm"] = rpm(c.at_speed);
    j["peak_ratio"] = number(c.peak_ratio);
    j["peak_at_rpm"] = rpm(c.peak_at_speed);
    if (!c.section.empty()) j["section"] = c.section;
    j["note"] = c.note;
    if (!c.speed_range.empty()) j["speed_range"] = c.speed_range;
    if (!c.passage.empty()) {
      j["passage"] = c.passage;
      j["at_time_s"] = number(c.at_time);
    }
    checks.push_back(std::move(j));
  }
  ordered_json ranges = ordered_json::array();
  for (const SpeedRange& r : a.barred_ranges) ranges.push_back({rpm(r.from), rpm(r.to)});
  ordered_json curves = ordered_json::object();
  for (const auto& [id, c] : a.limit_curves) {
    ordered_json speeds = ordered_json::array(), tau_c = ordered_json::array(),
                 tau_t = ordered_json::array();
    for (std::size_t i = 0; i < c.speeds.size(); ++i) {
      speeds.push_back(rpm(c.speeds[i]));
      tau_c.push_back(number(c.tau_c[i] / units::kMpaToPa));
      tau_t.push_back(number(c.tau_t[i] / units::kMpaToPa));
    }
    curves[id] = {{"speeds_rpm", speeds}, {"tau_c_mpa", tau_c}, {"tau_t_mpa", tau_t}};
    const auto stress = a.section_stress.find(id);
    if (stress != a.section_stress.end()) curves[id]["section"] = stress->second.section;
  }
  ordered_json out;
  out["checks"] = std::move(checks);
  out["barred_speed_ranges_rpm"] = std::move(ranges);
  out["limit_curves"] = std::move(curves);
  // The ranges the checks were evaluated over (docs/assessment.md "Continuous and passage
  // range"); none before an assessment was made.
  if (a.passage_range.to > 0) {
    out["continuous_range_rpm"] = {rpm(a.continuous_range.from), rpm(a.continuous_range.to)};
    out["passage_range_rpm"] = {rpm(a.passage_range.from), rpm(a.passage_range.to)};
    out["constant_speed"] = a.constant_speed;
  }
  out["assumptions"] = a.assumptions;
  out["pass"] = a.pass();
  return out;
}

nlohmann::ordered_json verdict_to_json(const Verdict& v) {
  using Json = nlohmann::ordered_json;
  auto finite = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  Json j;
  j["status"] = v.status_name();
  j["pass"] = v.pass();
  j["complete"] = v.status != Verdict::Status::kIncomplete;
  j["cases"] = v.cases;
  j["checks"] = v.checks;
  j["failed"] = v.failed;
  j["headline"] = v.headline();
  Json failures = Json::array();
  for (const VerdictFailure& f : v.failures) {
    Json e;
    e["case"] = f.case_name;
    e["kind"] = f.kind;
    e["element"] = f.element;
    e["worst_ratio"] = finite(f.worst_ratio);
    e["at_rpm"] = finite(units::rad_per_s_to_rpm(f.at_speed));
    failures.push_back(e);
  }
  j["failures"] = failures;
  return j;
}

nlohmann::ordered_json passages_to_json(const PassageAssessment& passage) {
  using nlohmann::ordered_json;
  // The checks in the format of every other check (assessment_to_json's "checks").
  Assessment checks;
  checks.checks = passage.checks;
  ordered_json out;
  out["checks"] = assessment_to_json(checks)["checks"];
  const auto number = [](double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(); };
  ordered_json points = ordered_json::array();
  for (const PassagePoint& p : passage.points) {
    // Stresses in MPa, torques in N·m (as the checks' kinds say).
    const bool stress = p.kind == "m68_transient_passage";
    const double unit = stress ? 1e-6 : 1.0;
    ordered_json j;
    j["kind"] = p.kind;
    j["element"] = p.element;
    j["passage"] = p.direction;
    j["ratio"] = number(p.ratio);
    j[stress ? "stress_mpa" : "torque_nm"] = number(p.actual * unit);
    j[stress ? "allowable_mpa" : "allowable_nm"] = number(p.allowable * unit);
    j["at_rpm"] = number(units::rad_per_s_to_rpm(p.speed));
    j["at_time_s"] = number(p.time);
    if (!p.section.empty()) j["section"] = p.section;
    points.push_back(std::move(j));
  }
  out["windows"] = points;
  return out;
}

}  // namespace torsim::engine
