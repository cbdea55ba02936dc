#pragma once
/// \file
/// The analyses' options that come from the study (models/study.hpp): the analyses see only
/// their options, the commands, the jobs and the tests fill them from the study here.

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "models/study.hpp"

namespace torsim::engine {

/// The forced scan's options of the study: max_engine_order (analyses.max_order) and
/// limited_couplings (limits.couplings); the others at their defaults.
ForcedScanOptions forced_scan_options(const models::Study& study);

/// The Campbell diagram over the study's operating range up to its analyses.max_order.
/// \throws InputError when the study has no "operating" (`command` needs it).
CampbellOptions campbell_options(const models::Study& study, const char* command);

/// Time-domain options with what the analyses take from the study, max_engine_order
/// (analyses.max_order) and limited_couplings (limits.couplings); the others at their defaults
/// (the commands and the job set analyses' time-domain keys themselves, with their sources).
TimeDomainOptions time_domain_options(const models::Study& study);

}  // namespace torsim::engine
