#include "integrators/cvode_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integrators/fast_vector_ops.hpp"
#include "models/core/errors.hpp"

namespace torsim::integrators {

const char* linear_solver_name(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::kDense:
      return "dense";
    case LinearSolverKind::kBand:
      return "band";
    case LinearSolverKind::kStructured:
      return "structured";
  }
  return "?";
}

namespace {

/// CVODE's nonlinear convergence coefficient for affine systems with an exact Newton matrix
/// (IntegratorOptions::exact_newton), and CVODE's defaults of it and of the linear-solver
/// tolerance factor (CVODE guide, CVodeSetNonlinConvCoef, CVodeSetEpsLin).
constexpr double kExactNewtonConvCoef = 1.0;
constexpr double kDefaultConvCoef = 0.1;
constexpr double kDefaultEpsLin = 0.05;

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using SolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

// The structured ("matrix-embedded") linear solver: content is the Integrator.
SUNLinearSolver_Type structured_type(SUNLinearSolver) {
  return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}
SUNLinearSolver_ID structured_id(SUNLinearSolver) {
  return SUNLINEARSOLVER_CUSTOM;
}
int structured_free(SUNLinearSolver s) {
  if (s == nullptr) return SUNLS_SUCCESS;
  s->content = nullptr;  // owned by the Integrator
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

struct Integrator::Handles {
  ContextPtr context;
  VectorPtr y, tolerances, dky;
  MatrixPtr matrix;
  SolverPtr solver;
  CvodePtr cvode;
  std::string last_message;  // from CVODE's error handler
};

/// The C callbacks: no exception leaves them (STYLE.md 9).
struct CallbackAccess {
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Integrator*>(user_data);
    try {
      self->system_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      return 0;
    } catch (...) {
      self->stored_ = std::current_exception();
      return -1;
    }
  }

  static int jacobian(realtype t, N_Vector y, N_Vector, SUNMatrix jac, void* user_data, N_Vector,
                      N_Vector, N_Vector) {
    auto* self = static_cast<Integrator*>(user_data);
    try {
      const bool band = SUNMatGetID(jac) == SUNMATRIX_BAND;
      const sunindextype lower = band ? SUNBandMatrix_LowerBandwidth(jac) : 0;
      const sunindextype upper = band ? SUNBandMatrix_UpperBandwidth(jac) : 0;
      const JacobianWriter set = [jac, band, lower, upper](int row, int col, double value) {
        if (band) {
          const sunindextype d = static_cast<sunindextype>(col) - row;
          if (d > upper || -d > lower) {
            throw NumericalError(fmt::format(
                "time domain: Jacobian entry ({}, {}) outside the band (lower {}, upper {})", row,
                col, lower, upper));
          }
          SM_ELEMENT_B(jac, row, col) += value;
        } else {
          SM_ELEMENT_D(jac, row, col) += value;
        }
      };
      self->system_.jacobian(t, N_VGetArrayPointer(y), set);
      return 0;
    } catch (...) {
      self->stored_ = std::current_exception();
      return -1;
    }
  }

  static int structured_solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, realtype) {
    auto* self = static_cast<Integrator*>(s->content);
    try {
      void* mem = self->handles_->cvode.get();
      realtype gamma = 0;
      self->check(CVodeGetCurrentGamma(mem, &gamma), "CVodeGetCurrentGamma");
      // The factorization is O(N): redo it whenever γ changes (or the state, when J depends on
      // it), so that the Newton matrix is always I − γJ exactly.
      if (!self->factored_ || gamma != self->factored_gamma_ ||
          self->system_.jacobian_depends_on_state()) {
        N_Vector y = nullptr;
        realtype t = 0;
        self->check(CVodeGetCurrentState(mem, &y), "CVodeGetCurrentState");
        self->check(CVodeGetCurrentTime(mem, &t), "CVodeGetCurrentTime");
        self->system_.newton_factor(t, N_VGetArrayPointer(y), gamma);
        self->factored_gamma_ = gamma;
        self->factored_ = true;
        ++self->factorizations_;
      }
      const sunindextype n = N_VGetLength(b);
      std::memcpy(N_VGetArrayPointer(x), N_VGetArrayPointer(b),
                  static_cast<std::size_t>(n) * sizeof(double));
      self->system_.newton_solve(N_VGetArrayPointer(x));
      ++self->structured_solves_;
      return SUNLS_SUCCESS;
    } catch (...) {
      self->stored_ = std::current_exception();
      return SUNLS_PACKAGE_FAIL_UNREC;
    }
  }

  static void error_handler(int, const char* module, const char* function, char* message,
                            void* user_data) {
    auto* handles = static_cast<Integrator::Handles*>(user_data);
    handles->last_message = fmt::format("{} {}: {}", module, function, message);
  }
};

void Integrator::check(int flag, const char* function) const {
  if (flag >= 0) return;
  // CVLS functions (linear-solver interface) have their own flag names.
  const bool linear =
      std::strstr(function, "Lin") != nullptr || std::strstr(function, "Jac") != nullptr;
  // SUNDIALS allocates the name with malloc; the caller frees it (found by LeakSanitizer).
  char* name = linear ? CVodeGetLinReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
  std::string why = name != nullptr ? name : "unknown flag";
  std::free(name);
  if (handles_ && !handles_->last_message.empty()) why += " (" + handles_->last_message + ")";
  throw NumericalError(
      fmt::format("time domain: {} failed at t = {:.9g} s with {} ({})", function, t_, why, flag));
}

std::string OdeSystem::state_name(int i) const {
  return fmt::format("state {}", i);
}

namespace {

/// What to try after a failed integration, by CVODE flag.
std::string failure_hint(int flag, const std::string& max_steps_source) {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return fmt::format(
          "raise {}; if the steps became tiny, check the stiffness units (a stiffness 1000 times "
          "too high puts natural frequencies 30 times higher), add damping or reduce the run-up "
          "rate",
          max_steps_source);
    case CV_ERR_FAILURE:
      return "the local error test failed repeatedly with the smallest step: reduce the run-up "
             "rate, add damping, check the stiffness units, or smooth a discontinuous "
             "characteristic or event";
    case CV_CONV_FAILURE:
      return "Newton's iteration failed repeatedly: check nonlinear characteristics (backlash, "
             "tabulated couplings) for steep slopes, add damping or reduce the run-up rate";
    case CV_TOO_MUCH_ACC:
      return "the tolerance is below what double precision resolves: raise --rtol";
    default:
      return "check the model (stiffness units, damping) and the solver options";
  }
}

}  // namespace

long Integrator::steps_taken() const {
  long steps = 0;
  check(CVodeGetNumSteps(handles_->cvode.get(), &steps), "CVodeGetNumSteps");
  return steps + carried_.steps;
}

void Integrator::fail(int flag, const std::string& why) const {
  void* mem = handles_->cvode.get();
  realtype t = t_;
  if (CVodeGetCurrentTime(mem, &t) != CV_SUCCESS) t = t_;
  std::string where = fmt::format("t = {:.9g} s", t);
  const std::string doing = system_.describe_time(t);
  if (!doing.empty()) where += ", " + doing;
  // The component with the largest weighted local error |w_i·e_i| of the last step (the
  // quantity CVODE's error test bounds: ‖w·e‖_WRMS ≤ 1).
  std::string component;
  const int n = system_.size();
  N_Vector weights = N_VClone(handles_->y.get());
  N_Vector errors = N_VClone(handles_->y.get());
  if (weights != nullptr && errors != nullptr && CVodeGetErrWeights(mem, weights) == CV_SUCCESS &&
      CVodeGetEstLocalErrors(mem, errors) == CV_SUCCESS) {
    const double* w = N_VGetArrayPointer(weights);
    const double* e = N_VGetArrayPointer(errors);
    int best = -1;
    double largest = 0;
    for (int i = 0; i < n; ++i) {
      const double x = std::abs(w[i] * e[i]);
      if (x > largest) {
        largest = x;
        best = i;
      }
    }
    if (best >= 0) {
      component = fmt::format(
          "; the largest weighted local error ({:.3g} of the tolerance) is in "
          "the {}",
          largest, system_.state_name(best));
    }
  }
  if (weights != nullptr) N_VDestroy(weights);
  if (errors != nullptr) N_VDestroy(errors);
  char* name = CVodeGetReturnFlagName(flag);
  const std::string flag_name = name != nullptr ? name : "unknown flag";
  std::free(name);
  throw NumericalError(fmt::format("time domain: CVode failed at {} with {} ({}){}; hint: {}",
                                   where, flag_name, why, component,
                                   failure_hint(flag, options_.max_steps_source)));
}

void Integrator::rethrow_stored() {
  if (stored_) {
    std::exception_ptr e = stored_;
    stored_ = nullptr;
    std::rethrow_exception(e);
  }
}

Integrator::Integrator(OdeSystem& system, double t0, std::span<const double> y0,
                       const IntegratorOptions& options)
    : system_(system), options_(options), handles_(std::make_unique<Handles>()), t_(t0) {
  const int n = system.size();
  TORSIM_ASSERT(static_cast<int>(y0.size()) == n);
  TORSIM_ASSERT(static_cast<int>(options.absolute_tolerance.size()) == n);
  Handles& h = *handles_;
  SUNContext context = nullptr;
  check(SUNContext_Create(nullptr, &context), "SUNContext_Create");
  h.context.reset(context);
  auto vector = [&](const char* what) {
    N_Vector v = N_VNew_Serial(n, context);
    if (v == nullptr)
      throw NumericalError(fmt::format("time domain: N_VNew_Serial ({}) failed", what));
    return VectorPtr(v);
  };
  h.y = vector("state");
  install_fast_vector_ops(h.y.get());  // before any clone (fast_vector_ops.hpp)
  auto clone = [&](const char* what) {
    N_Vector v = N_VClone(h.y.get());
    if (v == nullptr) throw NumericalError(fmt::format("time domain: N_VClone ({}) failed", what));
    return VectorPtr(v);
  };
  h.tolerances = clone("tolerances");
  h.dky = clone("interpolation");
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(h.y.get()));
  std::copy(options.absolute_tolerance.begin(), options.absolute_tolerance.end(),
            N_VGetArrayPointer(h.tolerances.get()));

  h.cvode.reset(CVodeCreate(CV_BDF, context));
  if (!h.cvode) throw NumericalError("time domain: CVodeCreate failed");
  void* mem = h.cvode.get();
  check(CVodeSetErrHandlerFn(mem, &CallbackAccess::error_handler, &h), "CVodeSetErrHandlerFn");
  check(CVodeInit(mem, &CallbackAccess::rhs, t0, h.y.get()), "CVodeInit");
  check(CVodeSetUserData(mem, this), "CVodeSetUserData");
  check(CVodeSVtolerances(mem, options.relative_tolerance, h.tolerances.get()),
        "CVodeSVtolerances");
  check(CVodeSetMaxOrd(mem, options.max_order), "CVodeSetMaxOrd");
  check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.stability_limit_detection) {
    check(CVodeSetStabLimDet(mem, SUNTRUE), "CVodeSetStabLimDet");
  }
  if (options.max_step > 0) check(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep");
  if (options.initial_step > 0)
    check(CVodeSetInitStep(mem, options.initial_step), "CVodeSetInitStep");

  switch (options.linear_solver) {
    case LinearSolverKind::kDense:
      h.matrix.reset(SUNDenseMatrix(n, n, context));
      if (!h.matrix) throw NumericalError("time domain: SUNDenseMatrix failed");
      h.solver.reset(SUNLinSol_Dense(h.y.get(), h.matrix.get(), context));
      if (!h.solver) throw NumericalError("time domain: SUNLinSol_Dense failed");
      break;
    case LinearSolverKind::kBand: {
      const auto [lower, upper] = system.bandwidths();
      h.matrix.reset(SUNBandMatrix(n, upper, lower, context));
      if (!h.matrix) throw NumericalError("time domain: SUNBandMatrix failed");
      h.solver.reset(SUNLinSol_Band(h.y.get(), h.matrix.get(), context));
      if (!h.solver) throw NumericalError("time domain: SUNLinSol_Band failed");
      break;
    }
    case LinearSolverKind::kStructured: {
      TORSIM_ASSERT(system.has_newton_solver());
      SUNLinearSolver s = SUNLinSolNewEmpty(context);
      if (s == nullptr) throw NumericalError("time domain: SUNLinSolNewEmpty failed");
      s->content = this;
      s->ops->gettype = &structured_type;
      s->ops->getid = &structured_id;
      s->ops->solve = &CallbackAccess::structured_solve;
      s->ops->free = &structured_free;
      h.solver.reset(s);
      break;
    }
  }
  check(CVodeSetLinearSolver(mem, h.solver.get(), h.matrix.get()), "CVodeSetLinearSolver");
  if (options.linear_solver == LinearSolverKind::kStructured) {
    // The solve uses the current γ exactly: no rescaling by 2/(1 + γ/γ_old). cvode_ls.c only
    // rescales for matrix-based solvers and refuses the option (CVLS_ILL_INPUT) for the others,
    // which is then the answer we want.
    const int flag = CVodeSetLinearSolutionScaling(mem, SUNFALSE);
    if (flag != CVLS_ILL_INPUT) check(flag, "CVodeSetLinearSolutionScaling");
    if (options.exact_newton && system.is_affine()) {
      // CVODE's test is dcon = ‖δ₀‖·min(1, rate)·tq₂/nlscoef ≤ 1 (cvNlsConvTest, tq₄ =
      // nlscoef/tq₂), its error test ‖δ‖·tq₂ ≤ 1 (cvDoErrorTest). With nlscoef = 1 the first
      // iterate passes on every step whose error test can pass; on the others a second
      // iteration (a rounding-size correction) precedes the failing error test, as before.
      check(CVodeSetNonlinConvCoef(mem, kExactNewtonConvCoef), "CVodeSetNonlinConvCoef");
      // CVLS skips the solve of a non-direct linear solver when ‖b‖ ≤ eplifac·tq₄ (cvLsSolve);
      // keep that threshold where CVODE's defaults put it (0.05 × 0.1/tq₂).
      check(CVodeSetEpsLin(mem, kDefaultEpsLin * kDefaultConvCoef / kExactNewtonConvCoef),
            "CVodeSetEpsLin");
    }
  } else {
    check(CVodeSetJacFn(mem, &CallbackAccess::jacobian), "CVodeSetJacFn");
  }
}

Integrator::~Integrator() = default;

std::string Integrator::failure_reason(int flag) const {
  if (flag == CV_TOO_MUCH_WORK) {
    return fmt::format("too much work: the limit of {} steps ({}) was reached", options_.max_steps,
                       options_.max_steps_source);
  }
  return handles_->last_message.empty() ? std::string("CVode") : handles_->last_message;
}

double Integrator::step(double t_stop) {
  void* mem = handles_->cvode.get();
  if (steps_taken() >= options_.max_steps) fail(CV_TOO_MUCH_WORK, failure_reason(CV_TOO_MUCH_WORK));
  check(CVodeSetStopTime(mem, t_stop), "CVodeSetStopTime");
  realtype t = t_;
  const int flag = CVode(mem, t_stop, handles_->y.get(), &t, CV_ONE_STEP);
  rethrow_stored();
  t_ = t;
  stale_ = false;
  if (flag < 0) fail(flag, failure_reason(flag));
  return t_;
}

int Integrator::normal_mode(double t_out, double t_stop, Into into, double& reached) {
  void* mem = handles_->cvode.get();
  // The step limit is for the whole integration: this call may take what is left of it.
  const long left = options_.max_steps - steps_taken();
  if (left <= 0) fail(CV_TOO_MUCH_WORK, failure_reason(CV_TOO_MUCH_WORK));
  check(CVodeSetMaxNumSteps(mem, left), "CVodeSetMaxNumSteps");
  check(CVodeSetStopTime(mem, t_stop), "CVodeSetStopTime");
  realtype t = t_;
  const int flag = CVode(mem, t_out, into == Into::kState ? handles_->y.get() : handles_->dky.get(),
                         &t, CV_NORMAL);
  rethrow_stored();
  reached = t;
  return flag;
}

void Integrator::advance_to(double t_out) {
  double reached = t_;
  const int flag = normal_mode(t_out, t_out, Into::kState, reached);
  t_ = reached;
  stale_ = false;
  if (flag < 0) fail(flag, failure_reason(flag));
}

void Integrator::state_at(double t, std::span<double> y) const {
  if (t == t_) {  // exact, and the only valid answer before the first step
    const std::span<const double> now = state();
    std::copy(now.begin(), now.end(), y.begin());
    return;
  }
  check(CVodeGetDky(handles_->cvode.get(), t, 0, handles_->dky.get()), "CVodeGetDky");
  const double* d = N_VGetArrayPointer(handles_->dky.get());
  std::copy(d, d + y.size(), y.begin());
}

void Integrator::derivative_at(double t, std::span<double> ydot) const {
  if (steps_taken() == carried_.steps) {
    // No step since (re)start: the Nordsieck array holds no step size yet.
    const std::span<const double> now = state();
    system_.rhs(t, now.data(), ydot.data());
    return;
  }
  check(CVodeGetDky(handles_->cvode.get(), t, 1, handles_->dky.get()), "CVodeGetDky");
  const double* d = N_VGetArrayPointer(handles_->dky.get());
  std::copy(d, d + ydot.size(), ydot.begin());
}

void Integrator::sample(double t, double t_stop, std::span<double> y) {
  if (t <= t_ || steps_taken() == carried_.steps) {
    // Within the last step; or before the first, whose size CVODE chooses from the first call's
    // t_out (step() passes t_stop): step as step() does.
    while (t_ < t) step(t_stop);
    state_at(t, y);
    return;
  }
  // Normal mode: internal steps until t_n ≥ t (each as in one-step mode: the stop time limits
  // the step the same way), then y(t) = CVodeGetDky(t, 0) into dky.
  double reached = t_;
  const int flag = normal_mode(t, t_stop, Into::kScratch, reached);
  realtype now = t_;
  if (CVodeGetCurrentTime(handles_->cvode.get(), &now) == CV_SUCCESS) t_ = now;
  stale_ = true;
  if (flag < 0) fail(flag, failure_reason(flag));
  const double* d = N_VGetArrayPointer(handles_->dky.get());
  std::copy(d, d + y.size(), y.begin());
}

std::span<const double> Integrator::state() const {
  if (stale_) {
    // After sample(): the state at the internal time t_ (the Nordsieck array's first column).
    check(CVodeGetDky(handles_->cvode.get(), t_, 0, handles_->y.get()), "CVodeGetDky");
    stale_ = false;
  }
  return {N_VGetArrayPointer(handles_->y.get()), static_cast<std::size_t>(system_.size())};
}

void Integrator::restart(double t0, std::span<const double> y0) {
  // CVodeReInit zeroes CVODE's counters: carry them over.
  const IntegratorStatistics now = statistics();
  carried_ = now;
  carried_.jacobian_evaluations = 0;  // kept by this class for the structured solver
  carried_.linear_solves = 0;
  if (options_.linear_solver != LinearSolverKind::kStructured) {
    carried_.jacobian_evaluations = now.jacobian_evaluations;
  }
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(handles_->y.get()));
  t_ = t0;
  stale_ = false;
  factored_ = false;
  check(CVodeReInit(handles_->cvode.get(), t0, handles_->y.get()), "CVodeReInit");
}

IntegratorStatistics Integrator::statistics() const {
  void* mem = handles_->cvode.get();
  IntegratorStatistics s;
  check(CVodeGetNumSteps(mem, &s.steps), "CVodeGetNumSteps");
  check(CVodeGetNumRhsEvals(mem, &s.rhs_evaluations), "CVodeGetNumRhsEvals");
  check(CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations), "CVodeGetNumNonlinSolvIters");
  check(CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_convergence_failures),
        "CVodeGetNumNonlinSolvConvFails");
  check(CVodeGetNumErrTestFails(mem, &s.error_test_failures), "CVodeGetNumErrTestFails");
  check(CVodeGetLastOrder(mem, &s.last_order), "CVodeGetLastOrder");
  check(CVodeGetLastStep(mem, &s.last_step), "CVodeGetLastStep");
  if (options_.linear_solver == LinearSolverKind::kStructured) {
    s.jacobian_evaluations = factorizations_;
    s.linear_solves = structured_solves_;
  } else {
    check(CVodeGetNumJacEvals(mem, &s.jacobian_evaluations), "CVodeGetNumJacEvals");
    check(CVodeGetNumLinSolvSetups(mem, &s.linear_solver_setups), "CVodeGetNumLinSolvSetups");
  }
  s.steps += carried_.steps;
  s.rhs_evaluations += carried_.rhs_evaluations;
  s.jacobian_evaluations += carried_.jacobian_evaluations;
  s.linear_solver_setups += carried_.linear_solver_setups;
  s.nonlinear_iterations += carried_.nonlinear_iterations;
  s.nonlinear_convergence_failures += carried_.nonlinear_convergence_failures;
  s.error_test_failures += carried_.error_test_failures;
  return s;
}

}  // namespace torsim::integrators
