#pragma once
/// \file
/// Shared sample models for tests and examples (STYLE.md 16), with their analytic
/// companions where they exist.

#include <string>

#include "engine/jobs/run_job.hpp"
#include "models/model.hpp"
#include "models/scenario.hpp"
#include "models/study.hpp"

namespace torsim::testing {

/// The one-cylinder test line of the load-line, part-load and misfire tests (J1 = 0.5 and
/// J2 = 20 kg·m², k = 2e5 N·m/rad, c = 50 N·m·s/rad, free-free): elastic shaft torque amplitude
/// k·|Δ̂| for torque amplitude `torque` [N·m] on disc 1 at ω [rad/s]. Closed form: the twist
/// Δ = θ1 − θ2 obeys J_r Δ̈ + cΔ̇ + kΔ = (J2/(J1 + J2))·T, J_r = J1·J2/(J1 + J2).
double one_cylinder_line_shaft_torque(double torque, double omega);

/// `run_job` of scenario text without plots (and without the time domain unless asked), one
/// thread, writing no file (the job's numbers are what the caller reads).
engine::RunJobResults run_job_without_files(const std::string& text, bool time_domain = false);

/// Parses scenario text (file name "test.json" in messages) and builds the model.
models::Model model_from_json(const std::string& text);
models::Scenario scenario_from_json(const std::string& text);
/// Parses scenario text as model_from_json and returns its study (models/study.hpp).
models::Study study_from_json(const std::string& text);

/// Two discs J1, J2 on a spring k, free-free: ω = sqrt(k (J1 + J2)/(J1 J2)).
std::string two_disc(double j1, double j2, double k);

/// n equal discs J joined by n-1 springs k, free-free, and (grounded = true) with an extra
/// spring k from the first disc to ground (fixed-free). Closed forms:
///   free-free:  ω_r = 2 sqrt(k/J) sin(r π/(2n)),        r = 0..n-1
///   fixed-free: ω_r = 2 sqrt(k/J) sin((2r-1) π/(2(2n+1))), r = 1..n
std::string uniform_chain(int n, double j, double k, bool grounded);

/// Whole file as text.
std::string read_file(const std::string& path);
/// Path of the source tree (bench/models/ holds the benchmark models, scenarios/data/ measured
/// data).
std::string source_dir();
/// Whether `program` is on PATH (gnuplot, chromium: tests that need one skip without it).
bool have_program(const std::string& program);
/// Path of the built torsim executable.
std::string torsim_exe();

/// What a torsim command printed and returned.
struct CommandResult {
  int exit_code = -1;  ///< -1 when it did not exit normally (or could not be started)
  std::string out;
  std::string err;
};

/// Runs `torsim ARGS` through the shell (ARGS may hold redirections of stdin), capturing
/// stdout and stderr; stderr goes through a file unique to this process, because ctest runs
/// the tests of one file in parallel processes.
CommandResult run_torsim(const std::string& args);

}  // namespace torsim::testing
