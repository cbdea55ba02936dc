#pragma once
/// \file
/// Time-domain speed ramp (`torsim runup`; docs/time-domain.md "runup"): the shaft line system
/// (shaft_line_system.hpp) under a constant acceleration, sampled uniformly in angle per window
/// (the working cycle), into half-ranges, stresses, cyclic irregularity and peaks per window.

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/analysis/time/run_common.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "models/model.hpp"

namespace torsim::engine {

struct RunupOptions {
  double from = 0;  ///< [rad/s]; > 0.
  double to = 0;    ///< [rad/s]; > 0, != from.
  double rate = 0;  ///< |α| [rad/s²]; > 0 (sign from from → to).
  InitialState initial = InitialState::kSteadyState;
  TimeDomainOptions time_domain;
  int samples_per_cycle = 720;  ///< per window, uniform in φ.
  /// Window of the per-window results [revolutions of the reference disc]; > 0, or 0: the
  /// engine's working cycle (2 crank revolutions four-stroke, 1 two-stroke, referred to the
  /// reference disc), one revolution of the reference disc without an engine
  /// (docs/time-domain.md "runup").
  double window_revolutions = 0;
  /// Sink of the time history (CSV, every kCsvDecimation-th sample); nullptr: none. The caller
  /// owns the stream and checks it when done.
  std::ostream* csv = nullptr;
  /// Called after every cycle with the fraction done and the cycle's mean speed [rad/s].
  std::function<void(double fraction, double speed)> progress;

  /// The first field that cannot serve `model` (speeds > 0 and different, rate > 0, at least
  /// 16 samples per window, window ≥ 0, a ramp of at least one window, time_domain as
  /// "time_domain.…"), or nullopt. Pure.
  std::optional<OptionProblem> validate(const models::Model& model) const;
};

struct RunupResult {
  std::vector<double> speeds;        ///< mean speed of each window [rad/s]
  std::vector<double> times;         ///< mid time (t₀ + t₁)/2 of each window [s]
  double revolutions_per_cycle = 1;  ///< the window [reference revolutions].
  /// What the user should know about the result, e.g. windows too long for the ramp.
  std::vector<std::string> warnings;
  double duration = 0;  ///< [s]
  struct Shaft {
    std::vector<double> vibratory_torque;  ///< half-range per cycle [N·m]
    std::vector<double> stress;            ///< per cycle [Pa]; empty without geometry
    double peak = 0;                       ///< [N·m]
    double peak_speed = 0;                 ///< [rad/s]
    /// Half-range of the transmitted torque per cycle [N·m] (ShaftSteady::transmitted_torque);
    /// empty when not reported (reports_transmitted_torque() false).
    std::vector<double> transmitted_torque;
    double peak_transmitted = -1;       ///< largest of transmitted_torque [N·m]; < 0: none
    double peak_transmitted_speed = 0;  ///< [rad/s]
    /// Per window, the largest |T| of the torque (the transmitted torque where
    /// transmitted_torque is reported, else the elastic torque of every element of the shaft):
    /// mean plus vibratory, max(|T_max|, |T_min|) [N·m].
    std::vector<double> peak_torque;
  };
  std::vector<Shaft> shafts;
  std::vector<std::vector<double>> cyclic_irregularity;  ///< per disc, per cycle [-]
  /// Per model element, the half-range of its elastic torque per window [N·m] (an FE shaft's
  /// elements each carry their own section's torque; models/section_stress.hpp).
  std::vector<std::vector<double>> element_vibratory_torque;
  SolverStatistics solver;
};

/// Time-domain speed ramp from → to at constant rate.
/// \throws OptionError (RunupOptions.…) for options that fail validate(); InputError without any
/// excitation; NumericalError when CVODE fails.
RunupResult run_runup(const models::Model& model, const RunupOptions& options);

}  // namespace torsim::engine
