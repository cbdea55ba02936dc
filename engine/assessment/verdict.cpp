#include "engine/assessment/verdict.hpp"

#include <cmath>

#include <fmt/format.h>

#include "models/core/units.hpp"

namespace torsim::engine {

namespace {

/// M68 τ_C and τ_T are proportional to σ_B + 160 N/mm² (docs/references.md §1.3).
constexpr double kM68StrengthOffset = 160e6;  // [Pa]

void scale(std::optional<double>& value, double factor) {
  if (value) *value *= factor;
}

}  // namespace

models::LimitsSpec misfire_limits(const models::LimitsSpec& limits, double factor) {
  models::LimitsSpec out = limits;
  // The static checks (mean stress, M68.3 minimum diameter) are the normal firing case's: a
  // misfire case relaxes vibratory limits only, and its rescaled σ_B must not enter M68.3.
  for (auto& [id, s] : out.shafts) {
    s.allowable_mean_stress.reset();
    s.minimum_diameter.reset();
  }
  if (factor == 1.0) return out;
  for (auto& [id, s] : out.shafts) {
    if (s.rule == models::ShaftRule::kIacsM68) {
      s.tensile_strength = factor * (s.tensile_strength + kM68StrengthOffset) - kM68StrengthOffset;
    }
    scale(s.allowable_stress, factor);
    scale(s.allowable_torque, factor);
  }
  for (auto& [id, c] : out.couplings) {
    scale(c.tkw, factor);
    scale(c.pkw, factor);
    scale(c.tkmax, factor);
  }
  for (auto& [id, d] : out.discs) {
    scale(d.max_cyclic_irregularity, factor);
    scale(d.max_electrical_angle, factor);
  }
  for (auto& [id, p] : out.damper_max_power) p *= factor;
  return out;
}

std::string Verdict::status_name() const {
  switch (status) {
    case Status::kPass:
      return "pass";
    case Status::kFail:
      return "fail";
    case Status::kIncomplete:
      break;
  }
  return "incomplete";
}

std::string Verdict::headline() const {
  // The first case is normal firing; the others misfire, part-load, passage, transient cases.
  const std::size_t extra = part_load_cases + transient_cases + (passages ? 1 : 0);
  const std::size_t misfire = cases > extra + 1 ? cases - 1 - extra : 0;
  const auto count = [](std::size_t n, const char* what) {
    return fmt::format("{} {} case{}", n, what, n == 1 ? "" : "s");
  };
  std::vector<std::string> kinds;
  if (misfire > 0) kinds.push_back(count(misfire, "misfire"));
  if (part_load_cases > 0) kinds.push_back(count(part_load_cases, "part-load"));
  if (passages) kinds.emplace_back("the passages");
  if (transient_cases > 0) kinds.push_back(count(transient_cases, "transient"));
  std::string others;
  for (std::size_t i = 0; i < kinds.size(); ++i)
    others += (i == 0                  ? (kinds.size() == 1 ? " and " : ", ")
               : i + 1 == kinds.size() ? " and "
                                       : ", ") +
              kinds[i];
  const std::string what =
      cases <= 1 ? fmt::format("{} checks", checks)
                 : fmt::format("{} checks in {} cases: normal firing{}", checks, cases, others);
  switch (status) {
    case Status::kPass:
      return fmt::format("every check passes ({})", what);
    case Status::kFail:
      return fmt::format("limits exceeded: {} failed ({})", failed, what);
    case Status::kIncomplete:
      break;
  }
  return "INCOMPLETE, no verdict: " + incomplete_reason;
}

Verdict compute_verdict(std::span<const AssessedCase> cases, bool complete,
                        const std::string& incomplete_reason) {
  Verdict v;
  v.cases = cases.size();
  for (const AssessedCase& c : cases) {
    v.part_load_cases += c.part_load ? 1 : 0;
    v.transient_cases += c.transient ? 1 : 0;
    v.passages = v.passages || c.passage;
  }
  for (const AssessedCase& c : cases) {
    for (const Check& k : c.assessment->checks) {
      ++v.checks;
      if (k.pass) continue;
      ++v.failed;
      v.failures.push_back({c.name, k.kind, k.element, k.worst_ratio, k.at_speed});
    }
  }
  if (!complete) {
    v.status = Verdict::Status::kIncomplete;
    v.incomplete_reason =
        incomplete_reason.empty() ? std::string("the job did not finish") : incomplete_reason;
  } else {
    v.status = v.failed == 0 ? Verdict::Status::kPass : Verdict::Status::kFail;
  }
  return v;
}

}  // namespace torsim::engine
