/// \file
/// Transient assessment of passages (engine/assessment/passage.hpp; docs/assessment.md
/// "Passages in the time domain").

#include "engine/assessment/passage.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "engine/assessment/rules/iacs_m68.hpp"
#include "engine/assessment/rules/ratio_series.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

namespace {

/// The series of shaft `id` in passage `p`. \throws InputError when it has none.
const PassageShaft& passage_shaft(const PassageSeries& p, const std::string& id,
                                  const std::string& path) {
  const auto it = p.shafts.find(id);
  if (it == p.shafts.end()) {
    throw InputError("", path, "a shaft of the model with a time-domain series",
                     "no series in the " + p.direction);
  }
  return it->second;
}

/// Window w of point `pt` when its ratio q is the worst so far (NaN never is).
void keep_worst(PassagePoint& pt, double q, double actual, double allowable, const PassageSeries& p,
                std::size_t w, const std::string& section) {
  if (std::isnan(q) || (!std::isnan(pt.ratio) && !(q > pt.ratio))) return;
  pt.ratio = q;
  pt.actual = actual;
  pt.allowable = allowable;
  pt.speed = p.speeds[w];
  pt.time = p.times[w];
  pt.section = section;
}

/// M68 τ_T of shaft `id` in passage `p` (passage.hpp): every section in every window with
/// λ <= 0.8 against its own τ_T.
PassagePoint m68_point(const std::string& id, const models::ShaftLimit& l, const PassageSeries& p,
                       double rated_speed) {
  const std::string path = "/limits/shafts/" + id;
  const PassageShaft& s = passage_shaft(p, id, path);
  PassagePoint pt{"m68_transient_passage",
                  id,
                  p.direction,
                  {},
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN};
  const std::size_t nw = p.speeds.size();
  for (const SectionSeries& x : checked_sections(id, l, s.series)) {
    require_size(x.vibratory_torque, nw, path, "torque per window");
    const M68Shaft shaft{l.tensile_strength, l.ck, x.where.outer_diameter};
    for (std::size_t w = 0; w < nw; ++w) {
      // λ from the window's mean speed; τ_T is NaN above λ = 0.8 (not evaluated there).
      const double allowable = m68_transient_limit(shaft, p.speeds[w] / rated_speed);
      const double tau = nominal_shear_stress(x.vibratory_torque[w], x.where.outer_diameter,
                                              x.where.inner_diameter);
      keep_worst(pt, tau / allowable, tau, allowable, p, w, x.where.label);
    }
  }
  return pt;
}

/// T_Kmax of coupling `id` in passage `p`: the largest |T| per window.
PassagePoint tkmax_point(const std::string& id, double tkmax, const PassageSeries& p) {
  const std::string path = "/limits/couplings/" + id;
  const PassageShaft& s = passage_shaft(p, id, path);
  require_size(s.peak_torque, p.speeds.size(), path, "peak torque per window");
  PassagePoint pt{"coupling_peak_torque_passage",
                  id,
                  p.direction,
                  {},
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN,
                  kRuleNaN};
  for (std::size_t w = 0; w < p.speeds.size(); ++w) {
    keep_worst(pt, s.peak_torque[w] / tkmax, s.peak_torque[w], tkmax, p, w, {});
  }
  return pt;
}

/// The check of one kind and element: the worst of its points (one per passage).
Check passage_check(std::span<const PassagePoint> points, const std::string& what) {
  Check c;
  c.kind = points.front().kind;
  c.element = points.front().element;
  c.speed_range = "passage";
  const PassagePoint* worst = nullptr;
  std::string each;
  for (const PassagePoint& pt : points) {
    if (!std::isnan(pt.ratio) && (worst == nullptr || pt.ratio > worst->ratio)) worst = &pt;
    each += fmt::format("{}{} {}", each.empty() ? "" : ", ", pt.direction,
                        std::isnan(pt.ratio)
                            ? std::string("not evaluated")
                            : fmt::format("{:.3f} at {:.1f} rpm, t = {:.3f} s", pt.ratio,
                                          units::rad_per_s_to_rpm(pt.speed), pt.time));
  }
  c.note = fmt::format("time domain, {}: {}", what, each);
  if (worst != nullptr) {
    c.worst_ratio = worst->ratio;
    c.at_speed = worst->speed;
    c.at_time = worst->time;
    c.passage = worst->direction;
    c.section = worst->section;
  } else {
    c.note += "; no window of the passages where the limit is defined";
  }
  c.peak_ratio = c.worst_ratio;
  c.peak_at_speed = c.at_speed;
  c.pass = c.worst_ratio <= 1.0;
  return c;
}

}  // namespace

PassageAssessment assess_passages(const models::LimitsSpec& limits,
                                  std::span<const PassageSeries> passages, double rated_speed) {
  TORSIM_ASSERT(rated_speed > 0);
  PassageAssessment out;
  if (passages.empty()) return out;
  for (const PassageSeries& p : passages) {
    if (p.times.size() != p.speeds.size()) {
      throw NumericalError(fmt::format("passage {}: {} window times for {} window speeds",
                                       p.direction, p.times.size(), p.speeds.size()));
    }
  }
  const auto add = [&](std::vector<PassagePoint> points, const std::string& what) {
    out.checks.push_back(passage_check(points, what));
    for (PassagePoint& pt : points) out.points.push_back(std::move(pt));
  };
  for (const auto& [id, l] : limits.shafts) {
    if (l.rule != models::ShaftRule::kIacsM68) continue;
    std::vector<PassagePoint> points;
    for (const PassageSeries& p : passages) points.push_back(m68_point(id, l, p, rated_speed));
    add(std::move(points),
        "half-range of the torque per window / W_p against tau_T(lambda), lambda <= 0.8");
  }
  for (const auto& [id, l] : limits.couplings) {
    if (!l.tkmax) continue;
    std::vector<PassagePoint> points;
    for (const PassageSeries& p : passages) points.push_back(tkmax_point(id, *l.tkmax, p));
    const bool transmitted =
        passages.front().shafts.count(id) > 0 && passages.front().shafts.at(id).transmitted;
    add(std::move(points), fmt::format("largest |T| of the {} (mean plus vibratory) against "
                                       "T_Kmax",
                                       transmitted ? "transmitted torque" : "elastic torque"));
  }
  return out;
}

}  // namespace torsim::engine
