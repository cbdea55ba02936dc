/// \file
/// The analyses' options that come from the study (engine/jobs/study_options.hpp).

#include "engine/jobs/study_options.hpp"

namespace torsim::engine {

ForcedScanOptions forced_scan_options(const models::Study& study) {
  ForcedScanOptions o;
  o.max_engine_order = study.analyses.max_order;
  o.limited_couplings = models::limited_couplings(study.limits);
  return o;
}

CampbellOptions campbell_options(const models::Study& study, const char* command) {
  const SpeedGrid grid = default_speed_grid(study, command);
  CampbellOptions o;
  o.speed_min = grid.from;
  o.speed_max = grid.to;
  o.max_engine_order = study.analyses.max_order;
  return o;
}

TimeDomainOptions time_domain_options(const models::Study& study) {
  TimeDomainOptions o;
  o.max_engine_order = study.analyses.max_order;
  o.limited_couplings = models::limited_couplings(study.limits);
  o.fe_reduction = study.analyses.fe_reduction;
  o.fe_cutoff_ratio = study.analyses.fe_cutoff_ratio;
  if (study.analyses.time_domain_max_steps > 0) {
    o.max_steps = study.analyses.time_domain_max_steps;
    o.max_steps_source = "analyses.time_domain_max_steps";
  }
  return o;
}

AssessmentInput study_assessment_input(const models::Model& model, const models::Study& study,
                                       const ForcedResult& forced,
                                       std::span<const MeanTorques> mean) {
  const models::OperatingSpec& op = *study.operating;
  AssessmentInput in = make_assessment_input(model, forced, mean, op.rated_speed);
  in.continuous_range = SpeedRange{op.speed_min, op.speed_max};
  in.constant_speed = op.governor_band.has_value();
  return in;
}

}  // namespace torsim::engine
