/// \file
/// The time-domain options of simulate and runup and their solver statistics.

#include "engine/app/commands/time_domain_cli.hpp"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/jobs/study_options.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

void TimeDomainCli::add(CLI::App* sub) {
  sub->add_option("--fe-reduction", fe_reduction,
                  "Craig-Bampton reduction of FE shafts: on (fixed-interface modes up to "
                  "--fe-cutoff-ratio × the highest excitation frequency kept) or off (default: "
                  "analyses.fe_reduction, else on)")
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--fe-cutoff-ratio", fe_cutoff_ratio,
                  "cutoff of the kept FE shaft modes / highest excitation frequency (default: "
                  "analyses.fe_cutoff_ratio, else 4)")
      ->check(CLI::Range(1.0, 1e6));
  sub->add_option("--stability-limit-detection", stald,
                  "CVODE's BDF stability limit detection: on, off or auto (default: on for "
                  "models with unreduced FE shafts at --max-order 4 or 5)")
      ->check(CLI::IsMember({"on", "off", "auto"}));
  sub->add_option("--max-order", max_order,
                  "highest BDF order (default: 3 for models with FE shafts not reduced, 5 "
                  "otherwise)")
      ->check(CLI::Range(1, 5));
  sub->add_option("--max-steps", max_steps,
                  "CVODE internal steps allowed for the whole run (default: "
                  "analyses.time_domain_max_steps, else 10000000)")
      ->check(CLI::Range(1L, 2'000'000'000L));
  sub->add_option("--rtol", rtol, "CVODE relative tolerance (default 5e-6)")
      ->check(CLI::Range(1e-12, 1e-2));
  sub->add_option("--linear-solver", solver,
                  "auto (default), structured (tree LDLᵀ of M + γC + γ²K), dense or band")
      ->check(CLI::IsMember({"auto", "structured", "dense", "band"}));
  sub->add_option("--excitation-angle", angle,
                  "actual (default: instantaneous crank angles and speeds) or prescribed (the "
                  "mean rotation, as the frequency domain)")
      ->check(CLI::IsMember({"actual", "prescribed"}));
  sub->add_option("--hysteretic-frequency-hz", hysteretic_hz,
                  "loss factors as the equivalent viscous damping c = η·k/ω_eq at this "
                  "frequency (default: their modal representation, docs/time-domain.md)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--from-rest", from_rest,
                "start from q = q̇ = 0 instead of the frequency-domain steady state (or the "
                "scenario's \"initial\")");
}

engine::TimeDomainOptions TimeDomainCli::options(const models::Study& study) const {
  engine::TimeDomainOptions o = engine::time_domain_options(study);
  o.relative_tolerance = rtol;
  if (max_steps > 0) {
    o.max_steps = max_steps;
    o.max_steps_source = "--max-steps";
  }
  if (max_order > 0) o.max_order = max_order;
  if (stald != "auto") o.stability_limit_detection = stald == "on";
  o.solver = solver == "structured" ? engine::TimeSolver::kStructured
             : solver == "dense"    ? engine::TimeSolver::kDense
             : solver == "band"     ? engine::TimeSolver::kBand
                                    : engine::TimeSolver::kAuto;
  o.excitation_angle = angle == "prescribed" ? engine::ExcitationAngle::kPrescribed
                                             : engine::ExcitationAngle::kActual;
  o.hysteretic_frequency = 2.0 * units::kPi * hysteretic_hz;
  if (!fe_reduction.empty()) o.fe_reduction = fe_reduction == "on";
  if (fe_cutoff_ratio > 0) o.fe_cutoff_ratio = fe_cutoff_ratio;
  return o;
}

std::optional<InputError> OptionFlags::error(const OptionProblem& problem,
                                             const std::string& options) const {
  const auto source = sources_.find(problem.field);
  if (source == sources_.end()) return std::nullopt;
  return option_input_error(problem, source->second, [&](const std::string& field) {
    const auto flag = flags_.find(field);
    return flag != flags_.end() ? flag->second : options + "." + field;
  });
}

void TimeDomainCli::add_flags(OptionFlags& flags, const models::Study& study) const {
  const auto scenario = [&](const char* field, bool from_flag, const char* key, const char* flag) {
    if (from_flag) {
      flags.flag(field, flag);
    } else {
      flags.from(field, {study.source_file, key}, flag);
    }
  };
  flags.flag("time_domain.relative_tolerance", "--rtol");
  flags.flag("time_domain.max_order", "--max-order");
  scenario("time_domain.max_steps", max_steps > 0 || study.analyses.time_domain_max_steps <= 0,
           "/analyses/time_domain_max_steps", "--max-steps");
  scenario("time_domain.fe_cutoff_ratio", fe_cutoff_ratio > 0, "/analyses/fe_cutoff_ratio",
           "--fe-cutoff-ratio");
  flags.flag("time_domain.hysteretic_frequency", "--hysteretic-frequency-hz");
  // The solver's fit is checked against the model: the message names the scenario's file.
  flags.from("time_domain.solver", {study.source_file, "--linear-solver"}, "--linear-solver");
}

void print_solver(const engine::SolverStatistics& s) {
  const integrators::IntegratorStatistics& c = s.counts;
  fmt::print(
      "\n  CVODE BDF, {} linear solver, rtol {:g}: {} steps, {} RHS evaluations, {} Jacobian "
      "evaluations, {} Newton iterations ({} convergence failures), {} error-test failures\n",
      s.linear_solver, s.relative_tolerance, c.steps, c.rhs_evaluations, c.jacobian_evaluations,
      c.nonlinear_iterations, c.nonlinear_convergence_failures, c.error_test_failures);
  if (!s.loss_factor_model.empty()) fmt::print("  loss factors: {}\n", s.loss_factor_model);
  for (const engine::ReducedShaft& r : s.reduced_shafts) {
    fmt::print(
        "  FE shaft \"{}\" reduced (Craig-Bampton; --fe-reduction off: full model): {} inner "
        "nodes → {} fixed-interface modes up to {:.5g} Hz (cutoff {:.5g} Hz; first omitted {:.5g} "
        "Hz)\n",
        r.id, r.inner_nodes, r.modes, units::rad_per_s_to_hz(r.highest_kept),
        units::rad_per_s_to_hz(s.fe_cutoff), units::rad_per_s_to_hz(r.first_omitted));
  }
}

}  // namespace torsim::engine
