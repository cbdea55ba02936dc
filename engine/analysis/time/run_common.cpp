/// \file
/// What the time-domain analyses share (run_common.hpp).

#include "engine/analysis/time/run_common.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "engine/analysis/frequency/synthesis.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/errors.hpp"

namespace torsim::engine {

using models::Model;

RunSetup run_setup(const Model& model, double speed, double max_engine_order, const char* command) {
  const excitation::LineExcitation line(model);
  if (!line.engine() && line.generic().empty()) {
    throw InputError(model.source_file, "/",
                     fmt::format("an \"engine\" or \"excitations\" to drive {}", command),
                     "neither");
  }
  RunSetup r;
  std::vector<double> orders;
  for (const excitation::OrderLoad& l : line.harmonic_loads(speed, max_engine_order)) {
    orders.push_back(l.order);
  }
  const double minimum = line.engine() ? line.engine()->cylinder().revolutions_per_cycle() : 1.0;
  r.revolutions = orders.empty() ? minimum : common_period(orders, minimum, 64.0);
  if (line.engine()) {
    r.working_cycle = line.engine()->cylinder().revolutions_per_cycle() /
                      std::abs(line.engine()->speed_factors()[0]);
  }
  r.max_order = orders.empty() ? 1.0 : *std::max_element(orders.begin(), orders.end());
  if (line.engine() && line.engine()->cylinder().has_trace()) {
    r.max_order = std::max(r.max_order, line.engine()->cylinder().max_order());
  }
  return r;
}

integrators::IntegratorOptions integrator_options(const ShaftLineSystem& system,
                                                  const TimeDomainOptions& td,
                                                  const std::vector<double>& scale) {
  integrators::IntegratorOptions o;
  o.relative_tolerance = td.relative_tolerance;
  o.linear_solver = system.solver_kind(td.solver);
  // FE shafts integrated in full (their lightly damped high modes: kFeMaxOrder); reduced ones
  // keep only modes up to kFeCutoffRatio × the highest excitation frequency.
  bool fe = false;
  const std::vector<ReducedShaft>& reduced = system.reduced_shafts();
  for (std::size_t i = 0; i < system.model().shafts.size(); ++i) {
    const bool is_reduced = std::any_of(reduced.begin(), reduced.end(), [&](const ReducedShaft& r) {
      return r.shaft == static_cast<int>(i);
    });
    fe = fe || (system.model().shafts[i].inertia > 0 && !is_reduced);
  }
  o.max_order = td.max_order.value_or(fe ? kFeMaxOrder : 5);
  o.max_steps = td.max_steps;
  o.max_steps_source = td.max_steps_source;
  // Stability limit detection only pays at orders 4–5 (measured on shaftline80 at order ≤ 3: the
  // same steps, 20 % more instructions; docs/time-domain.md).
  o.stability_limit_detection = td.stability_limit_detection.value_or(fe && o.max_order > 3);
  o.absolute_tolerance.resize(scale.size());
  // Vector absolute tolerances: rtol × the steady-state amplitude of each state (angles in rad,
  // speeds in rad/s), STYLE.md 10.
  for (std::size_t i = 0; i < scale.size(); ++i)
    o.absolute_tolerance[i] = td.relative_tolerance * scale[i];
  return o;
}

SolverStatistics statistics(const integrators::Integrator& integrator,
                            const ShaftLineSystem& system, const TimeDomainOptions& td) {
  SolverStatistics s;
  s.linear_solver = integrators::linear_solver_name(integrator.options().linear_solver);
  s.counts = integrator.statistics();
  s.relative_tolerance = td.relative_tolerance;
  s.hysteretic_frequency = system.hysteretic_frequency();
  s.loss_factor_model = system.loss_factor_model().describe();
  s.reduced_shafts = system.reduced_shafts();
  s.fe_cutoff = system.fe_cutoff();
  return s;
}

}  // namespace torsim::engine
