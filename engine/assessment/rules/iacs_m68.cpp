/// \file
/// The shaft rules of the assessment (engine/assessment/rules/iacs_m68.hpp): IACS UR M68,
/// allowable stress and torque, barred speed ranges.

#include "engine/assessment/rules/iacs_m68.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

namespace {

/// M68 speed-ratio breakpoints (docs/references.md §1.3): the (3 − 2λ²) branch ends at 0.9, the
/// rule's range at 1.05, τ_T is defined up to 0.8.
constexpr double kM68PlateauStart = 0.9;
constexpr double kM68RuleEnd = 1.05;
constexpr double kM68TransientEnd = 0.8;

/// τ of section x at speed v.
double section_tau(const SectionSeries& x, std::size_t v) {
  return nominal_shear_stress(x.vibratory_torque[v], x.where.outer_diameter,
                              x.where.inner_diameter);
}

/// The nominal stress of the mean torque at speed v in section x (the whole shaft carries the
/// same mean torque).
double section_mean_tau(const SectionSeries& x, const ShaftSeries& s, std::size_t v) {
  return nominal_shear_stress(std::abs(value_or_zero(s.mean_torque, v)), x.where.outer_diameter,
                              x.where.inner_diameter);
}

/// Per speed, the largest of `ratio(x, v)` over the sections, and which one (NaN ignored).
template <class Ratio>
void governing(RatioSeries& r, const std::vector<SectionSeries>& sections, std::size_t nv,
               const Ratio& ratio) {
  for (std::size_t v = 0; v < nv; ++v) {
    double worst = kRuleNaN;
    std::string where;
    for (const SectionSeries& x : sections) {
      const double q = ratio(x, v);
      if (!std::isnan(q) && !(q <= worst)) {
        worst = q;
        where = x.where.label;
      }
    }
    r.ratio.push_back(worst);
    r.section.push_back(where);
  }
}

/// M68 of shaft `id`: m68_continuous and m68_transient over its sections, the limit curves and
/// stress of the section of the largest continuous ratio.
void m68_series(const std::string& id, const models::ShaftLimit& l,
                const std::vector<SectionSeries>& sections, const AssessmentInput& input,
                Assessment& out, std::vector<RatioSeries>& series, M68Shafts& m68) {
  const std::vector<double>& speeds = input.speeds;
  const std::size_t nv = speeds.size();
  const auto lambda = [&](std::size_t v) { return speeds[v] / input.rated_speed; };
  m68.ids.insert(id);
  const auto shaft = [&](const SectionSeries& x) {
    return M68Shaft{l.tensile_strength, l.ck, x.where.outer_diameter};
  };
  RatioSeries c{"m68_continuous", id, {}, true, {}, {}};
  RatioSeries t{"m68_transient", id, {}, false, {}, {}};
  // Each section against its own τ_C and τ_T (its own C_D); NaN τ_T above λ = 0.8.
  governing(c, sections, nv, [&](const SectionSeries& x, std::size_t v) {
    return section_tau(x, v) / m68_continuous_limit(shaft(x), lambda(v));
  });
  governing(t, sections, nv, [&](const SectionSeries& x, std::size_t v) {
    return section_tau(x, v) / m68_transient_limit(shaft(x), lambda(v));
  });
  for (std::size_t v = 0; v < nv; ++v)
    m68.extrapolated = m68.extrapolated || lambda(v) > kM68RuleEnd;
  if (m68.extrapolated) c.note = "tau_C above lambda = 1.05 extrapolated (1.38 plateau)";
  t.note =
      "checked at every speed with lambda <= 0.8 (outside barred ranges tau <= tau_C < "
      "tau_T)";
  // Plotted: the section of the largest continuous ratio (in the continuous range), with its
  // own limit curves.
  const SectionSeries* g = &sections.front();
  double top = -1;
  for (const SectionSeries& x : sections) {
    for (std::size_t v = 0; v < nv; ++v) {
      if (!in_continuous_range(input, v)) continue;
      const double q = section_tau(x, v) / m68_continuous_limit(shaft(x), lambda(v));
      if (q > top) {
        top = q;
        g = &x;
      }
    }
  }
  out.limit_curves.emplace(id, m68_limit_curves(shaft(*g), speeds, input.rated_speed));
  SectionStressSeries& plotted = out.section_stress[id];
  plotted.section = g->where.label;
  for (std::size_t v = 0; v < nv; ++v) plotted.stress.push_back(section_tau(*g, v));
  series.push_back(std::move(c));
  series.push_back(std::move(t));
}

/// The limits of one shaft (shaft_limit_series).
void one_shaft_series(const std::string& id, const models::ShaftLimit& l,
                      const AssessmentInput& input, Assessment& out,
                      std::vector<RatioSeries>& series, M68Shafts& m68) {
  const std::size_t nv = input.speeds.size();
  const std::string path = "/limits/shafts/" + id;
  const ShaftSeries& s = shaft_series(input, id, path);
  const bool stress_limit = l.rule == models::ShaftRule::kIacsM68 || l.allowable_stress ||
                            l.allowable_mean_stress || l.minimum_diameter;
  const std::vector<SectionSeries> sections =
      stress_limit ? checked_sections(id, l, s) : std::vector<SectionSeries>{};
  for (const SectionSeries& x : sections) require_size(x.vibratory_torque, nv, path, "torque");
  if (l.rule == models::ShaftRule::kIacsM68) m68_series(id, l, sections, input, out, series, m68);
  if (l.allowable_stress) {
    RatioSeries a{"allowable_stress", id, {}, false, {}, {}};
    governing(a, sections, nv, [&](const SectionSeries& x, std::size_t v) {
      return section_tau(x, v) / *l.allowable_stress;
    });
    if (l.rule != models::ShaftRule::kIacsM68) {
      // Plotted: the largest stress over the sections at each speed.
      SectionStressSeries& plotted = out.section_stress[id];
      for (std::size_t v = 0; v < nv; ++v)
        plotted.stress.push_back(a.ratio[v] * *l.allowable_stress);
      plotted.section = sections.size() == 1 ? sections.front().where.label
                                             : "the most stressed section at each speed";
    }
    series.push_back(std::move(a));
  }
  if (l.allowable_torque) {
    RatioSeries a{"allowable_torque", id, {}, false, {}, {}};
    for (std::size_t v = 0; v < nv; ++v)
      a.ratio.push_back(s.vibratory_torque[v] / *l.allowable_torque);
    series.push_back(std::move(a));
  }
  if (l.allowable_mean_stress) {
    // Static: the mean torque's nominal stress at every speed (docs/assessment.md).
    check_optional(s.mean_torque, nv, path, "mean torque");
    RatioSeries a{"mean_stress", id, {}, false, {}, {}};
    governing(a, sections, nv, [&](const SectionSeries& x, std::size_t v) {
      return section_mean_tau(x, s, v) / *l.allowable_mean_stress;
    });
    a.note = "static: nominal shear stress of the mean torque";
    series.push_back(std::move(a));
  }
}

/// The mean torque at `speed`, linear between the scan's speeds (end values outside).
double mean_torque_at(const AssessmentInput& input, const ShaftSeries& s, double speed) {
  const std::vector<double>& n = input.speeds;
  if (s.mean_torque.empty()) return 0.0;
  if (speed <= n.front()) return s.mean_torque.front();
  if (speed >= n.back()) return s.mean_torque.back();
  const auto j = static_cast<std::size_t>(std::upper_bound(n.begin(), n.end(), speed) - n.begin());
  const double t = (speed - n[j - 1]) / (n[j] - n[j - 1]);
  return s.mean_torque[j - 1] + t * (s.mean_torque[j] - s.mean_torque[j - 1]);
}

/// The M68.3 minimum-diameter check of one shaft (shaft_static_checks).
Check minimum_diameter_check(const std::string& id, const models::ShaftLimit& l,
                             const AssessmentInput& input) {
  const models::ShaftLimit::MinimumDiameter& md = *l.minimum_diameter;
  const std::string path = "/limits/shafts/" + id;
  const ShaftSeries& s = shaft_series(input, id, path);
  check_optional(s.mean_torque, input.speeds.size(), path, "mean torque");
  // P and n0: given, or the mean torque at rated speed times the shaft's own rated speed.
  const double n0 = md.speed ? *md.speed : input.rated_speed * s.speed_ratio;
  const double power =
      md.power ? *md.power : std::abs(mean_torque_at(input, s, input.rated_speed)) * n0;
  Check c;
  c.kind = "m68_minimum_diameter";
  c.speed_range = "rated";
  c.element = id;
  c.at_speed = input.rated_speed;
  c.peak_at_speed = input.rated_speed;
  for (const SectionSeries& x : checked_sections(id, l, s)) {
    const double d = x.where.outer_diameter;
    const double d_min =
        m68_minimum_diameter(md.f, md.k, power, n0, l.tensile_strength, x.where.inner_diameter / d);
    if (d_min / d > c.worst_ratio) {
      c.worst_ratio = d_min / d;
      c.section = x.where.label;
      c.note = fmt::format(
          "static (IACS UR M68.3 [MEM] unverified, F = {}, k = {}): d_min = {:.1f} mm for "
          "P = {:.1f} kW at n0 = {:.1f} rpm{}, d = {:.1f} mm",
          md.f, md.k, d_min / units::kMmToM, power / 1e3, units::rad_per_s_to_rpm(n0),
          md.power ? " (given)" : " (mean torque at rated speed)", d / units::kMmToM);
    }
  }
  c.peak_ratio = c.worst_ratio;
  c.pass = c.worst_ratio <= 1.0;
  return c;
}

}  // namespace

std::vector<SectionSeries> checked_sections(const std::string& id, const models::ShaftLimit& l,
                                            const ShaftSeries& s) {
  if (l.diameter > 0) {
    SectionSeries x;
    x.where = limit_section(l.diameter, l.inner_diameter);
    x.vibratory_torque = s.vibratory_torque;
    return {x};
  }
  if (s.sections.empty()) {
    throw InputError("", "/limits/shafts/" + id,
                     "a diameter_mm or a shaft with sections for the nominal stress", "neither");
  }
  return s.sections;
}

// ---------------------------------------------------------------------------------------------
// IACS UR M68 (assessment.hpp)

double m68_size_factor(double diameter) {
  // docs/references.md §1.3 [SRC S2]: C_D = 0.35 + 0.93·d^(−0.2), d in mm.
  const double d_mm = diameter / units::kMmToM;
  return 0.35 + 0.93 * std::pow(d_mm, -0.2);
}

double m68_continuous_limit(const M68Shaft& shaft, double lambda) {
  // docs/references.md §1.3 [SRC S5]: τ_C = (σ_B + 160)/18 · C_K · C_D · (3 − 2λ²) for λ < 0.9,
  // · 1.38 for 0.9 <= λ <= 1.05 (σ_B and τ in N/mm²); plateau kept above 1.05 (header).
  const double sigma_b_mpa = shaft.tensile_strength / units::kMpaToPa;
  const double base = (sigma_b_mpa + 160.0) / 18.0 * shaft.ck * m68_size_factor(shaft.diameter);
  const double shape = lambda < kM68PlateauStart ? 3.0 - 2.0 * lambda * lambda : 1.38;
  return base * shape * units::kMpaToPa;
}

double m68_transient_limit(const M68Shaft& shaft, double lambda) {
  // docs/references.md §1.3 [SRC S5]: τ_T = 1.7·τ_C/√C_K for λ <= 0.8.
  if (lambda > kM68TransientEnd) return kRuleNaN;
  return 1.7 * m68_continuous_limit(shaft, lambda) / std::sqrt(shaft.ck);
}

LimitCurves m68_limit_curves(const M68Shaft& shaft, std::span<const double> speeds,
                             double rated_speed) {
  LimitCurves c;
  for (double n : speeds) {
    const double lambda = n / rated_speed;
    c.speeds.push_back(n);
    c.tau_c.push_back(m68_continuous_limit(shaft, lambda));
    c.tau_t.push_back(m68_transient_limit(shaft, lambda));
  }
  return c;
}

double m68_minimum_diameter(double f, double k, double power, double shaft_speed,
                            double tensile_strength, double bore_ratio) {
  // docs/references.md §1.6 [MEM]: d = F·k·[P/(n0·(1 − (dᵢ/d)⁴))·560/(σ_B + 160)]^(1/3),
  // d mm, P kW, n0 rpm, σ_B N/mm².
  const double p_kw = power / 1e3;
  const double n0_rpm = units::rad_per_s_to_rpm(shaft_speed);
  const double sigma_b = tensile_strength / units::kMpaToPa;
  const double r4 = std::pow(bore_ratio, 4);
  const double d_mm = f * k * std::cbrt(p_kw / (n0_rpm * (1.0 - r4)) * 560.0 / (sigma_b + 160.0));
  return d_mm * units::kMmToM;
}

void shaft_static_checks(const models::LimitsSpec& limits, const AssessmentInput& input,
                         Assessment& out) {
  for (const auto& [id, l] : limits.shafts) {
    if (l.minimum_diameter) out.checks.push_back(minimum_diameter_check(id, l, input));
  }
}

void shaft_limit_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                        Assessment& out, std::vector<RatioSeries>& series, M68Shafts& m68) {
  for (const auto& [id, l] : limits.shafts) one_shaft_series(id, l, input, out, series, m68);
}

std::vector<SpeedRange> exceedance_ranges(std::span<const double> speeds,
                                          std::span<const double> ratio) {
  TORSIM_ASSERT(speeds.size() == ratio.size());
  std::vector<SpeedRange> out;
  const auto over = [&](std::size_t i) { return ratio[i] > 1.0; };  // NaN > 1 is false.
  // Where the straight line from (n_i, r_i) to (n_j, r_j) crosses r = 1; an infinite ratio
  // crosses at its own grid speed.
  const auto crossing = [&](std::size_t i, std::size_t j) {
    if (std::isinf(ratio[i])) return speeds[i];
    if (std::isinf(ratio[j])) return speeds[j];
    if (std::isnan(ratio[i])) return speeds[j];
    if (std::isnan(ratio[j])) return speeds[i];
    const double t = (1.0 - ratio[i]) / (ratio[j] - ratio[i]);
    return speeds[i] + t * (speeds[j] - speeds[i]);
  };
  std::size_t i = 0;
  const std::size_t n = speeds.size();
  while (i < n) {
    if (!over(i)) {
      ++i;
      continue;
    }
    SpeedRange r;
    r.from = i == 0 ? speeds[0] : crossing(i - 1, i);
    std::size_t j = i;
    while (j + 1 < n && over(j + 1)) ++j;
    r.to = j + 1 == n ? speeds[j] : crossing(j, j + 1);
    out.push_back(r);
    i = j + 1;
  }
  return out;
}

std::vector<SpeedRange> merge_ranges(std::vector<SpeedRange> ranges) {
  std::sort(ranges.begin(), ranges.end(),
            [](const SpeedRange& a, const SpeedRange& b) { return a.from < b.from; });
  std::vector<SpeedRange> out;
  for (const SpeedRange& r : ranges) {
    if (!out.empty() && r.from <= out.back().to) {
      out.back().to = std::max(out.back().to, r.to);
    } else {
      out.push_back(r);
    }
  }
  return out;
}

std::vector<SpeedRange> widen_and_merge(std::vector<SpeedRange> ranges, double margin, double lo,
                                        double hi) {
  for (SpeedRange& r : ranges) {
    r.from = std::max(lo, r.from * (1.0 - margin));
    r.to = std::min(hi, r.to * (1.0 + margin));
  }
  return merge_ranges(std::move(ranges));
}

Check barred_range_check(const std::string& id, const std::vector<SpeedRange>& ranges,
                         double rated_speed, double lambda_max, bool m68) {
  Check c;
  c.kind = "barred_range";
  c.speed_range = "continuous";
  c.element = id;
  for (const SpeedRange& r : ranges) {
    const double ratio = r.to / rated_speed / lambda_max;
    if (ratio > c.worst_ratio) {
      c.worst_ratio = ratio;
      c.at_speed = r.to;
    }
  }
  c.peak_ratio = c.worst_ratio;
  c.peak_at_speed = c.at_speed;
  c.pass = c.worst_ratio <= 1.0;
  std::string list;
  for (const SpeedRange& r : ranges) {
    list += fmt::format("{}[{:.1f}, {:.1f}] rpm", list.empty() ? "" : ", ",
                        units::rad_per_s_to_rpm(r.from), units::rad_per_s_to_rpm(r.to));
  }
  c.note = fmt::format("barred {}; none may reach above lambda = {}{}", list, lambda_max,
                       m68 ? " (IACS UR M68)" : " (torsim default, as M68)");
  return c;
}

}  // namespace torsim::engine
