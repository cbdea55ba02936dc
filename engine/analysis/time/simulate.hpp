#pragma once
/// \file
/// Time-domain steady state at constant speed (`torsim simulate`; docs/time-domain.md): the
/// shaft line system (shaft_line_system.hpp) integrated until consecutive working cycles agree,
/// or over a stated duration (events, starts from rest), sampled into half-ranges, peaks and a
/// CSV time history.

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/analysis/time/run_common.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "models/model.hpp"

namespace torsim::engine {

struct SimulateOptions {
  double speed = 0;               ///< reference-disc speed [rad/s]; > 0.
  double duration = 0;            ///< exact duration [s]; 0: until consecutive cycles agree.
  double cycle_tolerance = 1e-4;  ///< relative change of the half-ranges between cycles.
  int max_cycles = 2000;  ///< without duration: stop (not converged) after this many cycles.
  InitialState initial = InitialState::kSteadyState;
  TimeDomainOptions time_domain;
  /// Sink of the time history (CSV: time, shaft torques, disc speeds, transmitted torques, the
  /// governor's, ice sequences' and clutches' signals);
  /// nullptr: none. The caller owns the stream (a file, a string) and checks it when done.
  std::ostream* csv = nullptr;
  /// Called with the time reached [s] after each working cycle (without a duration) or every
  /// 4 working cycles of samples (with one); may throw to stop the run (the command's Interrupted
  /// on SIGINT). Empty: none.
  std::function<void(double time)> progress;

  /// The first field that cannot serve `model` (speed > 0 unless the line is driven by events
  /// only; a duration of at least one working cycle, required with events; tolerance > 0;
  /// at least 2 cycles; time_domain, as "time_domain.…"), or nullopt. Pure.
  std::optional<OptionProblem> validate(const models::Model& model) const;
};

struct ShaftSteady {
  double vibratory_torque = 0;  ///< half-range of k·Δθ over the last cycle [N·m] (max over FE
                                ///< elements), by phase-correct synthesis of its harmonics.
  double mean_torque = 0;       ///< mean of k·Δθ [N·m].
  double stress = -1;           ///< vibratory nominal stress [Pa]; < 0 without geometry.
  double peak_torque = -1;      ///< max |k·Δθ| over the whole run [N·m] (with events or a CSV
                                ///< history: every cycle sampled); < 0 when not tracked.
  /// Half-range of the transmitted torque k·Δθ + c·Δθ̇ + the loss factor's share
  /// (ShaftLineSystem::outputs, docs/time-domain.md "Transmitted torque"), like
  /// vibratory_torque [N·m]; < 0: not reported (reports_transmitted_torque() false).
  double transmitted_torque = -1;
  double peak_transmitted_torque = -1;  ///< max |transmitted| over the whole run [N·m], where
                                        ///< peak_torque is tracked; else < 0.
  /// Time of the sample with the largest |k·Δθ| [s] (within half a sample interval of the peak's
  /// time), and that torque's sign (±1); with a governor, ice or events, else < 0 / 0.
  double peak_time = -1;
  double peak_sign = 0;
  double peak_transmitted_time = -1;  ///< the same for the transmitted torque [s].
};

/// The governor's speed and rack over a run with a duration (SimulateResult::governor).
struct GovernorHistory {
  double min_speed = 0, min_speed_time = 0;  ///< sensor disc's own speed [rad/s], at [s].
  double max_speed = 0, max_speed_time = 0;
  double final_speed = 0;     ///< [rad/s] at the end of the run.
  double initial_torque = 0;  ///< u₀: rack torque of the balance at the start [N·m].
  double max_torque = 0, max_torque_time = 0;  ///< rack torque u [N·m], at [s].
  double min_torque = 0, min_torque_time = 0;
  double final_torque = 0;  ///< [N·m]
};

/// One ice sequence's torque over a run (SimulateResult::ice).
struct IceHistory {
  double peak_torque = 0;  ///< max |Q| [N·m] of the sampled sequence torque.
  double mean_torque = 0;  ///< mean of Q over the run [N·m] (< 0: against the rotation).
};

/// One friction clutch over a run with a duration (SimulateResult::clutches; docs/time-domain.md
/// "Clutch"). A sample slips when the capacity is > 0 and the interface's slip rate ṡ ≠ 0; a slip
/// phase ends at its lock-up time, where ṡ, extrapolated linearly from the phase's last two
/// samples, reaches 0 (at most at the first stuck sample).
struct ClutchHistory {
  int shaft = 0;                ///< index into Model::shafts.
  double capacity = 0;          ///< T_max [N·m].
  double engagement_start = 0;  ///< [s] (0 for a clutch engaged from the start).
  double first_lock_up = -1;    ///< end of the first slip phase [s]; < 0: none ended.
  double last_lock_up = -1;     ///< end of the last slip phase that ended [s]; < 0: none.
  int slip_phases = 0;          ///< slip phases (a re-slip after a lock-up starts another).
  bool slipping_at_end = false;
  double peak_torque = 0, peak_time = 0;  ///< max |T| of the sampled clutch torque [N·m], at [s].
  double max_slip_speed = 0;     ///< max |Δθ̇| of the clutch's shaft while slipping [rad/s].
  double dissipated_energy = 0;  ///< E at the end of the run [J].
};

struct DiscSteady {
  double amplitude = 0;            ///< half-range of the vibratory angle [rad], own coordinates.
  double cyclic_irregularity = 0;  ///< (ω_max − ω_min)/ω_mean [-].
};

struct SimulateResult {
  double speed = 0;                  ///< [rad/s]
  double revolutions_per_cycle = 1;  ///< P of the working cycle.
  int cycles = 0;              ///< working cycles sampled (with a duration: a leading partial one
                               ///< included; 0 for an event-only run, which has no working cycle).
  double sample_interval = 0;  ///< [s] of the whole-run samples (with a duration), else 0.
  double duration = 0;         ///< [s]
  bool converged = true;       ///< consecutive cycles agreed (always true with duration).
  double cycle_change = 0;     ///< relative change in the last cycle comparison.
  std::vector<ShaftSteady> shafts;
  std::vector<DiscSteady> discs;
  std::optional<GovernorHistory> governor;  ///< with the scenario's governor and a duration.
  std::vector<IceHistory> ice;              ///< one per ice sequence (in the scenario's order).
  std::vector<ClutchHistory> clutches;      ///< one per clutch, with a duration (else empty).
  SolverStatistics solver;
};

/// Time-domain steady state at constant speed.
/// \throws OptionError (SimulateOptions.…) for options that fail validate(); InputError without any
/// excitation; NumericalError when CVODE fails
///   (time and reason).
SimulateResult run_simulate(const models::Model& model, const SimulateOptions& options);

}  // namespace torsim::engine
