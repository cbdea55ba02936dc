#pragma once
/// \file
/// The analyses' options that come from the study (models/study.hpp): the analyses see only
/// their options, the commands, the jobs and the tests fill them from the study here.

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "engine/assessment/assessment.hpp"
#include "models/study.hpp"

namespace torsim::engine {

/// The forced scan's options of the study: max_engine_order (analyses.max_order) and
/// limited_couplings (limits.couplings); the others at their defaults.
ForcedScanOptions forced_scan_options(const models::Study& study);

/// The Campbell diagram over the study's passage range (operating.passage_min_rpm..
/// passage_max_rpm, by default the continuous range) up to its analyses.max_order.
/// \throws InputError when the study has no "operating" (`command` needs it).
CampbellOptions campbell_options(const models::Study& study, const char* command);

/// Time-domain options with what the analyses take from the study: max_engine_order
/// (analyses.max_order), limited_couplings (limits.couplings), fe_reduction and fe_cutoff_ratio
/// (analyses), max_steps with its source when analyses.time_domain_max_steps is given; the others
/// at their defaults. The commands override these with their flags; `run` and its transient cases
/// take them as they are.
TimeDomainOptions time_domain_options(const models::Study& study);

/// The assessment's input of a forced scan (make_assessment_input) with the study's operating
/// speeds: the rated speed, the continuous range and whether the set runs at constant speed
/// (docs/assessment.md "Continuous and passage range").
AssessmentInput study_assessment_input(const models::Model& model, const models::Study& study,
                                       const ForcedResult& forced,
                                       std::span<const MeanTorques> mean);

}  // namespace torsim::engine
