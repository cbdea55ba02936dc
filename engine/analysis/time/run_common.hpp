#pragma once
/// \file
/// What the time-domain analyses (simulate.hpp, runup.hpp) share: the initial state, the solver
/// statistics of the results, and the set-up of a run (excitation orders and working cycle,
/// integrator options).

#include <string>
#include <vector>

#include "engine/analysis/time/shaft_line_system.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// Solver statistics of a run, as reported in results.
struct SolverStatistics {
  std::string linear_solver;
  std::vector<ReducedShaft> reduced_shafts;  ///< FE shafts reduced (empty: full model).
  double fe_cutoff = 0;                      ///< [rad/s] cutoff of the kept modes (with reduction).
  integrators::IntegratorStatistics counts;
  double relative_tolerance = 0;
  double hysteretic_frequency = 0;  ///< ω_eq used [rad/s] (0 unless the equivalent viscous model).
  std::string loss_factor_model;    ///< LossFactorModel::describe() (empty: no loss factors).
};

enum class InitialState {
  kSteadyState,  ///< frequency-domain steady state of (1) at Ω₀ (harmonics + static twist).
  kRest,         ///< q = q̇ = 0.
  kScenario,     ///< the scenario's `initial` (ShaftLineSystem::initial_state).
};

/// What both analyses need: excitation orders, working cycle, the highest frequency.
struct RunSetup {
  double revolutions = 1;  // common period of every excited order (simulate's window)
  double max_order = 1;    // highest reference order excited
  // The engine's working cycle in reference revolutions (2 crank revolutions four-stroke, 1
  // two-stroke, over |s| of the crank); one reference revolution without an engine.
  double working_cycle = 1;
};

/// The excitation orders of `model` at `speed` [rad/s] (engine orders up to `max_engine_order`,
/// TimeDomainOptions::max_engine_order), their common period and the working cycle.
/// \throws InputError without engine and excitations (`command` names the analysis).
RunSetup run_setup(const models::Model& model, double speed, double max_engine_order,
                   const char* command);

/// CVODE's options for a run of `system`: tolerances (rtol × `scale` per state), linear solver,
/// highest order, stability limit detection, step limit.
integrators::IntegratorOptions integrator_options(const ShaftLineSystem& system,
                                                  const TimeDomainOptions& td,
                                                  const std::vector<double>& scale);

/// The solver statistics of a finished run.
SolverStatistics statistics(const integrators::Integrator& integrator,
                            const ShaftLineSystem& system, const TimeDomainOptions& td);

/// −1 for x < 0, else 1 (the sense of rotation of a speed factor; 1 for −0).
inline double sign_of(double x) {
  return x < 0 ? -1.0 : 1.0;
}

}  // namespace torsim::engine
