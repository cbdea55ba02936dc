#pragma once
/// \file
/// The JSON results of docs/cli.md ("JSON results"), with units in the keys.

#include <complex>
#include <optional>
#include <ostream>

#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/jobs/transient_cases.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/model.hpp"

namespace torsim::engine {

using Json = nlohmann::ordered_json;

/// `torsim check`: the model as used, after derivation from geometry and engine data.
Json check_to_json(const models::Model& model);

/// `torsim modes`.
Json modes_to_json(const models::Model& model, const ModesResult& result);

/// The phase of a phasor as the per_order output gives it: arg z in degrees in (−180°, 180°],
/// 0 where z is 0.
double phase_deg(std::complex<double> z);

/// `torsim forced`: curves over speed (rpm), torques N·m, stresses MPa, powers W. The text of
/// forced_to_json(...).dump(2) (shortest digits), written to `out` as it is produced, without
/// building the document (tens of thousands of numbers; engine/output/json_writer.hpp).
/// `per_order` (`forced --per-order`) adds the "per_order" block (docs/cli.md): amplitude and
/// phase of every order per shaft, disc and gear; it needs the result's shaft and gear phasors
/// (ForcedOptions::keep_phasors) and disc phasors (keep_disc_phasors).
void write_forced_json(std::ostream& out, const models::Model& model, const ForcedResult& result,
                       bool per_order = false);
/// The same document as a value (results.json of `torsim run`, the Python module).
Json forced_to_json(const models::Model& model, const ForcedResult& result, bool per_order = false);

/// `torsim campbell`: critical speeds and the diagram's lines.
Json campbell_to_json(const models::Model& model, const CampbellResult& result);

/// `torsim excitation`: one cylinder's harmonics (amplitudes per cylinder) at one speed.
Json excitation_to_json(const excitation::CylinderHarmonics& h, double mean_engine_torque);
/// The same, and for an engine with engine.banks (`throws` given) the cylinder list
/// ("cylinders": name, bank, throw, firing angle) and the throws' harmonics ("throws").
Json excitation_to_json(const models::Model& model, const excitation::CylinderHarmonics& h,
                        double mean_engine_torque,
                        const std::optional<excitation::ThrowHarmonics>& throws);
/// The cylinder list (models/engine_cylinders.hpp) as JSON: [{"name", "bank", "throw",
/// "disc", "bank_angle_deg", "firing_angle_deg"}], throw 1-based.
Json cylinders_to_json(const models::Model& model);

/// `torsim simulate`: the last working cycle of the time-domain steady state (docs/cli.md).
/// With `limits`, a run with a governor or ice sequences adds `transient.assessment`: each shaft's
/// peak against its coupling T_Kmax and its allowable_peak_torque_nm (docs/time-domain.md).
Json simulate_to_json(const models::Model& model, const SimulateResult& result,
                      const models::LimitsSpec* limits = nullptr);

/// The checks of transient peaks (transient_peak_checks) as JSON: [{"shaft", "limit", "kind",
/// "allowed_nm", "peak_nm" (M68: "allowed_mpa", "stress_mpa", "section"), "peak_time_s" (null
/// when not tracked), "ratio", "pass"}].
Json transient_checks_to_json(const std::vector<TransientCheck>& checks);

/// `torsim runup`: per working cycle vs its mean speed, peaks per shaft (docs/cli.md).
Json runup_to_json(const models::Model& model, const RunupResult& result);

}  // namespace torsim::engine
