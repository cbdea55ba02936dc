#pragma once
/// \file
/// The transient cases of `torsim run` and `torsim sweep` (`analyses.transient_cases`,
/// docs/run.md "Transient cases"): each case is `simulate` (engine/analysis/time/simulate.hpp)
/// at the case's speed for its duration, from the steady state, with the scenario's events and
/// ice sequences it names and the scenario's governor unless it says otherwise; its peaks are
/// checked against the limits that hold for transients (transient_peak_checks, the one function
/// `simulate --json` uses too).

#include <functional>
#include <string>
#include <vector>

#include "engine/analysis/time/simulate.hpp"
#include "engine/assessment/assessment.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace torsim::engine {

/// One check of a transient peak, with what it compared (for results.json and the report).
struct TransientCheck {
  Check check;           ///< kind, element (the shaft), ratio, pass; at_speed the run's speed.
  std::string limit;     ///< "coupling T_Kmax", "allowable peak torque", "M68 tau_T".
  std::string quantity;  ///< what was compared: "peak transmitted torque", "peak torque", ...
  double allowed = 0;    ///< [N·m] (torque limits) or [Pa] (M68 τ_T).
  double actual = 0;     ///< the same unit.
  double time = -1;      ///< of the peak [s]; < 0 when not tracked (M68: the half-range).
  bool stress = false;   ///< allowed/actual are stresses [Pa] (else torques [N·m]).
};

/// The peaks of a time-domain run (SimulateResult with a duration) against the limits that hold
/// for transients, one check per shaft and limit, in model order:
///  - `transient_tkmax`: limits.couplings.<id>.tkmax_nm against the peak |transmitted torque|
///    where the shaft reports it, else the peak |k·Δθ| (both include the mean torque);
///  - `transient_peak_torque`: limits.shafts.<id>.allowable_peak_torque_nm against the peak
///    |k·Δθ|;
///  - `m68_transient` (`lambda` <= 0.8 only, M68 shafts): the run's half-range of the torque,
///    (max − min)/2 over the whole run, as nominal stress at each checked section (the limit's
///    diameter_mm, else every section of the shaft) against τ_T(λ) of that section
///    (m68_transient_limit); the worst section. λ NaN (unknown rated speed): not checked.
/// \param lambda the run's speed / rated speed.
std::vector<TransientCheck> transient_peak_checks(const models::Model& model,
                                                  const models::LimitsSpec& limits,
                                                  const SimulateResult& result, double lambda);

/// The model `run`'s steady state and run-up use: without the scenario's `events` (they are
/// `simulate`'s and the transient cases' content; a run with events has no steady state).
models::Model without_events(const models::Model& model);

/// The model of one case: the scenario's events and ice sequences the case names, its governor
/// unless the case sets "governor": false.
models::Model transient_case_model(const models::Model& model, const models::TransientCaseSpec& c);

/// The extremes of one disc's speed over a case (from the sampled history).
struct SpeedExtremes {
  std::string disc;
  double min = 0, min_time = 0;  ///< [rad/s] of the disc's own speed, at [s].
  double max = 0, max_time = 0;
};

/// One case's results.
struct TransientCaseResult {
  std::string name;
  std::string kind;
  double speed = 0;                      ///< [rad/s] of the reference disc.
  double duration = 0;                   ///< [s]
  std::vector<std::size_t> events, ice;  ///< as TransientCaseSpec.
  bool governor = false;                 ///< the scenario's governor took part.
  SimulateResult simulate;
  std::vector<TransientCheck> checks;
  /// The checks as an assessment (for the verdict), element the shaft id.
  Assessment assessment;
  /// Every disc's lowest and highest own speed over the run (model order), from the samples.
  std::vector<SpeedExtremes> speeds;
  /// The sampled history as `simulate --csv` writes it (time_s, shaft torques, disc speeds,
  /// transmitted torques, governor and ice columns).
  std::string history_csv;
};

/// Runs case `c` on the model and study of the scenario (the study's time-domain keys as `run`
/// uses them). \throws InputError naming the case's JSON path for options that cannot serve
/// the model; NumericalError naming the case.
/// \param progress called with the simulated time [s]; may throw to stop. Empty: none.
TransientCaseResult run_transient_case(const models::Model& model, const models::Study& study,
                                       const models::TransientCaseSpec& c,
                                       const std::function<void(double)>& progress = {});

/// How the verdict and the report name a case: "transient case NAME".
std::string transient_case_title(const std::string& name);

}  // namespace torsim::engine
