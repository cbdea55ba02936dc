/// \file
/// One frequency-domain load case, assessed (engine/jobs/load_case.hpp).

#include "engine/jobs/load_case.hpp"

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/assessment/verdict.hpp"

namespace torsim::engine {

LoadCaseResult compute_load_case(const models::Model& model, const std::vector<double>& speeds,
                                 const std::optional<std::vector<int>>& misfiring, int threads) {
  LoadCaseResult r;
  r.forced = run_forced(model, speeds, {.misfiring = misfiring, .threads = threads});
  r.mean = compute_mean_torques(model, speeds, misfiring);
  const bool misfire_case = misfiring && !misfiring->empty();
  const models::LimitsSpec limits =
      misfire_case ? misfire_limits(model.limits, model.analyses.misfire_limit_factor)
                   : model.limits;
  DamperLimits dampers;
  for (const auto& [id, power] : limits.damper_max_power) dampers[id] = DamperLimit{power};
  r.assessment = assess(
      limits, dampers, make_assessment_input(model, r.forced, r.mean, model.operating->rated_speed),
      assessment_options(model.analyses));
  return r;
}

}  // namespace torsim::engine
