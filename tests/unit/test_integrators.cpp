/// Unit tests of the CVODE layer (integrators/cvode_integrator.hpp): closed-form solutions with
/// each linear solver, exceptions across the C callbacks, failures reported by flag name.

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "integrators/cvode_integrator.hpp"
#include "models/core/errors.hpp"

namespace torsim::integrators {
namespace {

/// Tight integration tolerance for the closed-form checks.
constexpr double kRtol = 1e-10;
/// Global error of the tight integration over a few periods, relative to the amplitude
/// (about 100 × rtol: CVODE controls the local error only).
constexpr double kGlobal = 1e-7;

/// Harmonic oscillator y0' = y1, y1' = −ω² y0 (solution cos ωt from (1, 0)), with a structured
/// Newton solve: (I − γJ) x = b ⇔ x1 = (b1 − γω² b0)/(1 + γ²ω²), x0 = b0 + γ x1.
class Oscillator : public OdeSystem {
 public:
  explicit Oscillator(double omega) : w2_(omega * omega) {}
  int size() const override { return 2; }
  void rhs(double, const double* y, double* ydot) override {
    ++rhs_calls;
    if (throw_at_call > 0 && rhs_calls == throw_at_call) throw std::domain_error("from rhs");
    ydot[0] = y[1];
    ydot[1] = -w2_ * y[0];
  }
  void jacobian(double, const double*, const JacobianWriter& set) override {
    set(0, 1, 1.0);
    set(1, 0, -w2_);
  }
  std::pair<int, int> bandwidths() const override { return {1, 1}; }
  bool has_newton_solver() const override { return true; }
  bool is_affine() const override { return affine; }
  void newton_factor(double, const double*, double gamma) override {
    gamma_ = gamma;
    ++factors;
  }
  void newton_solve(double* b) override {
    const double x1 = (b[1] - gamma_ * w2_ * b[0]) / (1.0 + gamma_ * gamma_ * w2_);
    b[0] += gamma_ * x1;
    b[1] = x1;
  }
  long rhs_calls = 0;
  long throw_at_call = 0;
  long factors = 0;
  bool affine = false;  // declare the (linear) system affine: one Newton iteration per step

 private:
  double w2_;
  double gamma_ = 0;
};

IntegratorOptions tight(LinearSolverKind kind) {
  IntegratorOptions o;
  o.relative_tolerance = kRtol;
  o.absolute_tolerance = {kRtol, kRtol};
  o.linear_solver = kind;
  return o;
}

class EachSolver : public ::testing::TestWithParam<LinearSolverKind> {};

TEST_P(EachSolver, HarmonicOscillatorMatchesCosine) {
  // Closed form: y0 = cos ωt, y1 = −ω sin ωt.
  const double omega = 2.0;
  Oscillator system(omega);
  const std::vector<double> y0{1.0, 0.0};
  Integrator integrator(system, 0.0, y0, tight(GetParam()));
  const double t_end = 3.0 * 2.0 * M_PI / omega;
  integrator.advance_to(t_end);
  EXPECT_DOUBLE_EQ(integrator.time(), t_end);
  EXPECT_NEAR(integrator.state()[0], std::cos(omega * t_end), kGlobal);
  EXPECT_NEAR(integrator.state()[1], -omega * std::sin(omega * t_end), omega * kGlobal);
  // Dense output inside the last step, against the closed form.
  std::vector<double> y(2);
  const IntegratorStatistics s = integrator.statistics();
  const double t_mid = t_end - 0.5 * s.last_step;
  integrator.state_at(t_mid, y);
  EXPECT_NEAR(y[0], std::cos(omega * t_mid), kGlobal);
  EXPECT_GT(s.steps, 0);
  EXPECT_GT(s.rhs_evaluations, 0);
  EXPECT_GT(s.jacobian_evaluations, 0);
  if (GetParam() == LinearSolverKind::kStructured) {
    EXPECT_EQ(s.jacobian_evaluations, system.factors);
    EXPECT_GT(s.linear_solves, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, EachSolver,
                         ::testing::Values(LinearSolverKind::kDense, LinearSolverKind::kBand,
                                           LinearSolverKind::kStructured));

TEST(Integrator, AffineSystemTakesOneNewtonIterationPerStepAtTheSameAccuracy) {
  // The oscillator is linear and its structured solve exact: IntegratorOptions::exact_newton
  // accepts the first Newton iterate. Closed form cos ωt as in HarmonicOscillatorMatchesCosine;
  // the run with CVODE's own convergence test is the reference for the counts.
  const double omega = 2.0;
  const double t_end = 3.0 * 2.0 * M_PI / omega;
  const std::vector<double> y0{1.0, 0.0};
  IntegratorStatistics counts[2];
  for (const bool affine : {false, true}) {
    Oscillator system(omega);
    system.affine = affine;
    Integrator integrator(system, 0.0, y0, tight(LinearSolverKind::kStructured));
    integrator.advance_to(t_end);
    EXPECT_NEAR(integrator.state()[0], std::cos(omega * t_end), kGlobal);
    EXPECT_NEAR(integrator.state()[1], -omega * std::sin(omega * t_end), omega * kGlobal);
    counts[affine ? 1 : 0] = integrator.statistics();
  }
  const IntegratorStatistics& reference = counts[0];
  const IntegratorStatistics& affine = counts[1];
  // One iteration per attempted step: steps + error-test failures (each failed attempt has one
  // iteration, possibly two) and no convergence failures.
  EXPECT_LE(affine.nonlinear_iterations, affine.steps + 2 * affine.error_test_failures);
  EXPECT_EQ(affine.nonlinear_convergence_failures, 0);
  // CVODE's own test needs more iterations than steps on this problem (it is what the option
  // saves); if it did not, the comparison below would not test anything.
  EXPECT_GT(reference.nonlinear_iterations, reference.steps + reference.error_test_failures);
  EXPECT_LT(affine.rhs_evaluations, reference.rhs_evaluations);
}

TEST(Integrator, ExceptionFromRhsIsRethrownAfterCVode) {
  Oscillator system(1.0);
  system.throw_at_call = 5;
  const std::vector<double> y0{1.0, 0.0};
  Integrator integrator(system, 0.0, y0, tight(LinearSolverKind::kStructured));
  EXPECT_THROW(integrator.advance_to(10.0), std::domain_error);
}

TEST(Integrator, TooMuchWorkIsReportedByFlagName) {
  Oscillator system(1.0);
  const std::vector<double> y0{1.0, 0.0};
  IntegratorOptions o = tight(LinearSolverKind::kDense);
  o.max_steps = 3;
  Integrator integrator(system, 0.0, y0, o);
  try {
    integrator.advance_to(100.0);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("CV_TOO_MUCH_WORK"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CVode"), std::string::npos) << e.what();
  }
}

TEST(Integrator, StepNeverPassesStopTimeAndRestartKeepsCounting) {
  Oscillator system(1.0);
  const std::vector<double> y0{1.0, 0.0};
  Integrator integrator(system, 0.0, y0, tight(LinearSolverKind::kStructured));
  while (integrator.time() < 0.5) EXPECT_LE(integrator.step(0.5), 0.5);
  EXPECT_DOUBLE_EQ(integrator.time(), 0.5);
  const long steps = integrator.statistics().steps;
  // Restart from the exact state at 0.5 and continue: still the closed form.
  const std::vector<double> y_half{std::cos(0.5), -std::sin(0.5)};
  integrator.restart(0.5, y_half);
  integrator.advance_to(1.0);
  EXPECT_NEAR(integrator.state()[0], std::cos(1.0), kGlobal);
  EXPECT_GE(integrator.statistics().steps, steps);
}

TEST(Integrator, SampleTakesTheStepsAndGivesTheStatesOfOneStepCalls) {
  // Integrator::sample (CVODE's normal mode per sample) against step() until time() ≥ t and
  // state_at(t) (one-step mode): the same internal steps, right-hand sides and, bit for bit,
  // the same states on a grid of 333 samples over 3 periods; derivative_at against the rhs.
  const double omega = 2.0, stop = 3.0 * 2.0 * M_PI / omega;
  const std::vector<double> y0{1.0, 0.0};
  Oscillator a(omega), b(omega);
  IntegratorOptions o = tight(LinearSolverKind::kStructured);
  o.relative_tolerance = o.absolute_tolerance[0] = o.absolute_tolerance[1] = 1e-7;
  Integrator one_step(a, 0.0, y0, o), normal(b, 0.0, y0, o);
  std::vector<double> ya(2), yb(2), rate(2), f(2);
  const int count = 333;
  for (int k = 0; k <= count; ++k) {
    const double t = stop * k / count;
    while (one_step.time() < t) one_step.step(stop);
    one_step.state_at(t, ya);
    normal.sample(t, stop, yb);
    ASSERT_EQ(ya, yb) << "t = " << t;
    EXPECT_EQ(normal.state()[0], one_step.state()[0]);
    normal.derivative_at(t, rate);
    a.rhs(t, ya.data(), f.data());
    EXPECT_NEAR(rate[0], f[0], 1e-5 * omega);  // the interpolation error (rtol 1e-7)
    EXPECT_NEAR(rate[1], f[1], 1e-5 * omega * omega);
  }
  EXPECT_EQ(normal.statistics().steps, one_step.statistics().steps);
  // a's extra: the count + 1 calls above; b's: derivative_at(0) before the first step.
  EXPECT_EQ(b.rhs_calls + count, a.rhs_calls);
}

}  // namespace
}  // namespace torsim::integrators
