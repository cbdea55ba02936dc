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
  return o;
}

}  // namespace torsim::engine
