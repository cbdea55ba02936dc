#pragma once
/// \file
/// A small C++ layer over SUNDIALS CVODE (BDF, Newton iteration) for first-order systems
///
///   y' = f(t, y),   y(t0) = y0,
///
/// with an analytic Jacobian J = ∂f/∂y, and one of three linear solvers for the Newton matrix
/// I − γJ (CVODE user guide, §2.1 "IVP solution", eq. (2.6)):
///  - kDense: SUNDIALS dense LU, J written by the system (OdeSystem::jacobian);
///  - kBand: SUNDIALS band LU, same Jacobian, half-bandwidths from OdeSystem::bandwidths;
///  - kStructured: the system factorizes and solves I − γJ itself (OdeSystem::newton_factor,
///    newton_solve), as a SUNDIALS "matrix-embedded" linear solver. The shaft line reduces
///    I − γJ to the N×N matrix M + γC + γ²K with the pattern of its tree, factorized in O(N)
///    (models/numerics/tree_solver.hpp); that factorization is cheap enough to redo whenever γ
///    changes, so the Newton matrix is always exact and CVODE's γ-ratio rescaling is switched off.
///
/// Every SUNDIALS handle is owned by an RAII member; every return code is checked and reported
/// with the function and flag name (NumericalError). C++ exceptions never cross the C callbacks:
/// they are stored, the callback returns −1 (unrecoverable), and the exception is rethrown when
/// CVode() returns (STYLE.md 9).

#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace torsim::integrators {

/// Writes one Jacobian entry ∂f_row/∂y_col (entries not written are zero).
using JacobianWriter = std::function<void(int row, int col, double value)>;

/// The system the integrator advances. Implementations must not allocate in rhs(),
/// newton_factor() and newton_solve() (they run at every step).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Number of states.
  virtual int size() const = 0;
  /// ydot = f(t, y); both of size(). May throw (the integrator rethrows after CVode()).
  virtual void rhs(double t, const double* y, double* ydot) = 0;
  /// ∂f/∂y at (t, y) through `set` (dense and band solvers).
  virtual void jacobian(double t, const double* y, const JacobianWriter& set) = 0;
  /// Lower and upper half-bandwidths of ∂f/∂y (band solver).
  virtual std::pair<int, int> bandwidths() const { return {size() - 1, size() - 1}; }
  /// Whether newton_factor()/newton_solve() are provided (kStructured).
  virtual bool has_newton_solver() const { return false; }
  /// Whether ∂f/∂y depends on y (nonlinear elements): kStructured then refactorizes at every
  /// new Newton iterate, not only when γ changes.
  virtual bool jacobian_depends_on_state() const { return false; }
  /// Whether f is affine in y, f = A(t)·y + b(t), with newton_solve() solving I − γA exactly
  /// (kStructured only). Newton's method then converges in one iteration to rounding, and the
  /// integrator skips CVODE's second iteration, which only confirms it (see
  /// IntegratorOptions::exact_newton).
  virtual bool is_affine() const { return false; }
  /// Name of state component i in failure messages, e.g. `vibratory speed of disc "cyl3"`
  /// (default "state i").
  virtual std::string state_name(int i) const;
  /// What the system is doing at time t, for failure messages, e.g. "reference disc at
  /// 1234.5 rpm" (default: nothing).
  virtual std::string describe_time(double /*t*/) const { return {}; }
  /// Factorizes I − γ·∂f/∂y at (t, y).
  virtual void newton_factor(double /*t*/, const double* /*y*/, double /*gamma*/) {}
  /// Solves (I − γ·∂f/∂y) x = b in place (after newton_factor()).
  virtual void newton_solve(double* /*b*/) {}
};

enum class LinearSolverKind { kDense, kBand, kStructured };

/// Name as used on the command line and in results: "dense", "band", "structured".
const char* linear_solver_name(LinearSolverKind kind);

struct IntegratorOptions {
  double relative_tolerance = 1e-6;        ///< [-]; > 0.
  std::vector<double> absolute_tolerance;  ///< per state, in its unit; size() of the system, > 0.
  LinearSolverKind linear_solver = LinearSolverKind::kStructured;
  int max_order = 5;    ///< BDF order 1..5.
  double max_step = 0;  ///< [s]; 0: no limit.
  /// Internal steps of the whole integration (all calls of step() and advance_to() since
  /// construction, restarts included); > 0. Exceeding it is CVODE's "too much work" failure.
  long max_steps = 100000;
  /// Where the user sets max_steps, named in the failure hint (e.g. a scenario key).
  std::string max_steps_source = "the step limit";
  double initial_step = 0;  ///< [s]; 0: CVODE's estimate.
  /// BDF stability limit detection (CVODE guide §2.3): orders 3–5 are unstable for lightly
  /// damped modes with h·ω near the imaginary axis (FE shafts' high modes); it lowers the order.
  bool stability_limit_detection = false;
  /// With kStructured and an affine system (OdeSystem::is_affine): accept the first Newton
  /// iterate. For y' = A y + b, the BDF corrector equation y − γ(A y + b) = a is linear and one
  /// Newton step with the exact matrix I − γA solves it; CVODE's convergence test
  /// (‖δ_m‖·min(1, rate)/tol ≤ 1, CVODE guide §2.1, eq. (2.10)) would ask for a second iteration
  /// whose correction is rounding. The local error test of the step is unchanged (it uses the
  /// norm of the first correction, as CVODE does for a one-iteration convergence).
  bool exact_newton = true;
};

/// Counters since construction (or the last reset()).
struct IntegratorStatistics {
  long steps = 0;
  long rhs_evaluations = 0;       ///< by the integrator (none are used for Jacobians).
  long jacobian_evaluations = 0;  ///< dense/band: J evaluations; structured: factorizations.
  long linear_solver_setups = 0;  ///< dense/band: LU factorizations of I − γJ.
  long linear_solves = 0;         ///< structured: solves.
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  long error_test_failures = 0;
  int last_order = 0;
  double last_step = 0;  ///< [s]
};

/// CVODE integrator for one OdeSystem (which must outlive it).
class Integrator {
 public:
  /// \throws NumericalError when CVODE cannot be set up (message with function and flag name).
  Integrator(OdeSystem& system, double t0, std::span<const double> y0,
             const IntegratorOptions& options);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// One internal step, never past t_stop; returns the time reached.
  /// \throws NumericalError or the exception a callback threw. A failure of the integration
  ///   (too much work, repeated error-test or convergence failures, …) names the CVODE flag,
  ///   the time and OdeSystem::describe_time(), the state component that dominates the
  ///   weighted local error estimate (CVodeGetErrWeights × CVodeGetEstLocalErrors) by
  ///   OdeSystem::state_name(), and a hint.
  double step(double t_stop);
  /// Integrates to exactly t_out (internal steps, stop time t_out).
  void advance_to(double t_out);
  /// State interpolated at t within the last internal step (CVodeGetDky), size of the system.
  void state_at(double t, std::span<double> y) const;
  /// The state at t ≥ the start of the last internal step: the same internal steps (never past
  /// t_stop) and the same interpolated state as step(t_stop) until time() ≥ t followed by
  /// state_at(t), taken in one call of CVODE's normal mode (no call and no copy of the state per
  /// internal step). time() is then the internal time reached.
  void sample(double t, double t_stop, std::span<double> y);
  /// Time derivative ẏ at t within the last internal step: the derivative of CVODE's
  /// interpolating polynomial (CVodeGetDky, order 1), which at the step's end is the corrector's
  /// f(t_n, y_n) and in between differs from f(t, y(t)) by the interpolation error; before the
  /// first step the system's rhs() at the initial state. Size of the system.
  void derivative_at(double t, std::span<double> ydot) const;
  /// Current time and state (after step() / advance_to()).
  double time() const { return t_; }
  std::span<const double> state() const;
  /// Restarts at (t0, y0) with order 1 (after a discontinuity); options kept, counters summed.
  void restart(double t0, std::span<const double> y0);

  IntegratorStatistics statistics() const;
  const IntegratorOptions& options() const { return options_; }

 private:
  struct Handles;
  void check(int flag, const char* function) const;
  /// Throws the NumericalError of a failed CVode() call (see step()).
  [[noreturn]] void fail(int flag, const std::string& why) const;
  /// What went wrong, for fail(): CVODE's message, or the step limit for too much work.
  std::string failure_reason(int flag) const;
  /// Internal steps taken since construction (summed over restarts).
  long steps_taken() const;
  void rethrow_stored();
  /// Where normal_mode() puts the solution at t_out.
  enum class Into { kState, kScratch };
  /// CVode() in normal mode towards t_out, stopping at t_stop, within what is left of the step
  /// limit: the solution at t_out into the state or into the scratch vector dky.
  /// \returns CVode()'s flag, and the time it reached in `reached`.
  int normal_mode(double t_out, double t_stop, Into into, double& reached);
  friend struct CallbackAccess;  // the C callbacks (cvode_integrator.cpp)

  OdeSystem& system_;
  IntegratorOptions options_;
  std::unique_ptr<Handles> handles_;
  double t_ = 0;
  mutable bool stale_ = false;  // handles_->y is not the state at t_ (after sample())
  std::exception_ptr stored_;
  // Structured solver: the γ and the state of the current factorization.
  double factored_gamma_ = 0;
  bool factored_ = false;
  long factorizations_ = 0;
  long structured_solves_ = 0;
  IntegratorStatistics carried_;  // counters from before the last restart()
};

}  // namespace torsim::integrators
