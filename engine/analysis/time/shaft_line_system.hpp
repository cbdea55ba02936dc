#pragma once
/// \file
/// The shaft line as a first-order CVODE system (integrators/cvode_integrator.hpp), which the
/// time-domain analyses integrate (time_domain.hpp: simulate.hpp, runup.hpp). Formulation
/// (docs/time-domain.md):
///
/// The reference disc turns at the prescribed mean rotation φ(t), φ̇ = Ω(t) = Ω₀ + α·t, and every
/// reduced coordinate d with it at its gear ratio: Q_d(t) = u_d·φ(t) + q_d(t), u_d the signed
/// speed factor of the coordinate. The state is the vibratory motion (q, q̇) about that rotation:
///
///   M q̈ + C q̇ + K q = T_exc(t, q, q̇) + e_L·T_L(t) − M u α                               (1)
///
/// with M, C, K the model's reduced matrices (models/model.hpp), C and K including the
/// representation (2) of the hysteretic loss factors, T_exc the engine's cylinder torques
/// at each throw's instantaneous crank angle and speed plus the generic excitations, and T_L the
/// torque of the load disc that balances the mean torque on the rigid-body mode u:
///
///   uᵀ(T̄_exc + e_L T_L − M u α) = 0  ⇔  T_L = (J_tot·α − Σ_j |s_j|·T̄_j(Ω))/s_L               (3)
///
/// (T̄_j the mean torque of cylinder j, J_tot = uᵀMu the line's inertia referred to the reference
/// disc). The rigid-body oscillation is kept: it is the cyclic irregularity. (1) is written as
/// the first-order system y = (q₀, q̇₀, q₁, q̇₁, …) (interleaved, so that chains are banded).
///
/// Hysteretic damping (2): k(1 + iη) has no causal time-domain form at all frequencies; the
/// modal representation of engine/analysis/modes/damping_representation.hpp (modal strain energy
/// with the couplings and a stiffness term, exact in magnitude at each resonance) replaces it, or,
/// with TimeDomainOptions::hysteretic_frequency, the equivalent viscous c_eq = η·k/ω_eq.
///
/// Zero-inertia coordinates (gear wheels, coupling halves) have no time-domain dynamics; each
/// gets the small regularising inertia ε_d = K_dd/Ω_reg² with Ω_reg = kRegularisationRatio × the
/// highest excitation frequency, which puts its local natural frequency far above everything
/// excited (its dynamic stiffness is off by (ω/Ω_reg)² ≤ 1e-6 relative); BDF integrates that
/// stiff local mode implicitly at no cost in step size.

#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/analysis/modes/damping_representation.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/core/errors.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// Local natural frequency of a regularised zero-inertia coordinate / highest excitation
/// frequency: 1000 keeps the error of its dynamic stiffness at (1/1000)² = 1e-6.
inline constexpr double kRegularisationRatio = 1000.0;

/// Governor frequency / lowest excitation frequency (actual-angle excitation of free lines): its
/// effect on the response at the excitation frequencies is of order 2·0.01 in phase, 2e-4 in
/// magnitude, of the rigid-body part only; the drift decays in 1/ω_g (about 16 working cycles).
inline constexpr double kGovernorRatio = 0.01;

/// Regularisation of a friction clutch's slip (docs/time-domain.md "Clutch"): while it slips,
/// the interface transmits T_c + c_reg·|ṡ| with c_reg = kClutchRegularisation·T_max/ω_ref, so the
/// slip torque is high by at most this fraction of T_max at the slip speed ω_ref (the larger of
/// the clutch's prescribed speed, every initial disc speed and 1 rad/s).
inline constexpr double kClutchRegularisation = 1e-6;

/// Highest BDF order for models with FE shafts. BDF orders 3, 4, 5 are A(α)-stable with
/// α = 86.0°, 73.4°, 51.8° (Hairer & Wanner II, §V.2, Table 2.3): a mode λ = ω(−ζ ± i√(1−ζ²))
/// with ζ < cos α can be unstable at some h|λ|. The internal modes of an FE shaft are lightly
/// damped (stiffness-proportional damping: ζ = βω/2, 0.5 %–40 % on shaftline80's 0.2–12 kHz
/// modes), so orders 4–5 are unstable over most of them at the step sizes accuracy allows,
/// while BDF3 only for ζ < 7 %, at h|λ| ≈ 0.6–2 (computed from the roots of the BDF
/// characteristic polynomials, docs/time-domain.md): on shaftline80 the step is stability
/// limited either way, and order ≤ 3 takes 16 % fewer steps, at a lower cost per step, than
/// order ≤ 5 with stability limit detection. Applies to FE shafts integrated in full
/// (--fe-reduction off); a Craig–Bampton reduced shaft keeps modes up to kFeCutoffRatio × the
/// highest excitation frequency only, and the model runs order ≤ 5 like a lumped one.
inline constexpr int kFeMaxOrder = 3;

/// Craig–Bampton reduction of FE shafts (docs/time-domain.md, "Reduced FE shafts"): every
/// fixed-interface mode of a shaft's inner nodes up to kFeCutoffRatio × the highest excitation
/// frequency of the run is kept, the others enter by their static part only (the constraint
/// modes) and, in the outputs, by their residual flexibility (mode-acceleration recovery of the
/// inner nodes). Measured on shaftline80 at 1500 rpm, 2 s, largest deviation of a shaft's
/// half-range from `forced` (integration error included): unreduced 3.2e-4; ratio 2: 2.1e-4,
/// 3: 6.3e-5, 4: 2.0e-5 (order ≤ 5); without the residual-flexibility recovery the line shaft was
/// off by 2.6e-3 at ratio 2 and 1.6e-3 at ratio 4. A grounded 20-element shaft whose first
/// fixed-interface mode is 4 × its highest excitation: 4.0e-4 at ratio 3 (mode omitted), 4.2e-5
/// at 4 (unreduced 3.7e-5, rtol 1e-6). Hence 4 (docs/time-domain.md).
inline constexpr double kFeCutoffRatio = 4.0;
static_assert(kFeCutoffRatio == models::AnalysesSpec{}.fe_cutoff_ratio,
              "the scenario key analyses.fe_cutoff_ratio defaults to kFeCutoffRatio");

/// Default step limit of one time-domain analysis: 100× the 110 k steps of genset6's 20 s at
/// 1500 rpm, so that only a run that is going wrong (steps collapsing) reaches it.
inline constexpr long kDefaultMaxSteps = 10'000'000;

/// Where the engine and generic excitations are evaluated.
enum class ExcitationAngle {
  kActual,      ///< each throw's instantaneous crank angle φ_j + θ_j and speed (default).
  kPrescribed,  ///< the prescribed rotation only (the linear model of the frequency domain).
};

/// Linear solver for the Newton matrix; kAuto: structured (tree LDLᵀ) when the coupling pattern
/// is a tree and there is no modal damping, dense otherwise.
enum class TimeSolver { kAuto, kStructured, kDense, kBand };

struct TimeDomainOptions {
  double relative_tolerance = 5e-6;  ///< CVODE rtol [-]; absolute tolerances are rtol × the
                                     ///< steady-state amplitude scale of each state.
  TimeSolver solver = TimeSolver::kAuto;
  ExcitationAngle excitation_angle = ExcitationAngle::kActual;
  /// ω_eq [rad/s] > 0: loss factors as c = η·k/ω_eq (the former model); 0: their modal
  /// representation (engine/analysis/modes/damping_representation.hpp).
  double hysteretic_frequency = 0;
  /// Highest BDF order; nullopt: kFeMaxOrder for models with FE shafts integrated in full, 5
  /// otherwise (reduced FE shafts included).
  std::optional<int> max_order;
  /// CVODE's BDF stability limit detection; nullopt: on for models with FE shafts integrated in
  /// full (not reduced) when the highest
  /// order is above 3 (their lightly damped high modes make BDF orders 4–5 unstable at the step
  /// sizes accuracy allows; it cut the shaftline80 steps at order ≤ 5 by 30 %), off otherwise (at
  /// order ≤ 3 it gave shaftline80 the same steps for 20 % more instructions; it costs genset6
  /// 10 % more steps).
  std::optional<bool> stability_limit_detection;
  /// Craig–Bampton reduction of FE shafts (kFeCutoffRatio); false: every inner node integrated.
  /// Not applied with the band solver, modal damping or loops (dense Newton matrix).
  bool fe_reduction = true;
  /// Cutoff of the kept fixed-interface modes / highest excitation frequency of the run.
  double fe_cutoff_ratio = kFeCutoffRatio;
  /// CVODE internal steps of the whole analysis; more is a NumericalError ("too much work").
  long max_steps = kDefaultMaxSteps;
  /// Where max_steps is set, for the failure hint.
  std::string max_steps_source = "analyses.time_domain_max_steps (--max-steps)";
  /// Highest engine order of the excitation per crank revolution (the study's
  /// analyses.max_order, models::AnalysesSpec::max_order; its default here).
  double max_engine_order = models::AnalysesSpec{}.max_order;
  /// As ForcedOptions::limited_couplings: the shafts with coupling limits, whose transmitted
  /// torque is reported (reports_transmitted_torque).
  std::set<std::string> limited_couplings;
  /// Use the scenario's `governor` (docs/time-domain.md "Governor"); false: the mean speed is
  /// held as without one (runup prescribes its ramp and sets it false).
  bool governor = true;
  /// Use the scenario's `ice` sequences; false: none (a steady state, a run-up).
  bool ice = true;
  /// Simulate the scenario's `clutches` (slip and stick); false: each clutch's shaft as it is
  /// (the clutch engaged: the frequency domain's model). run_simulate sets it false without a
  /// duration (the periodic steady state), runup always.
  bool clutches = true;

  /// The first field out of range (relative tolerance > 0, highest order 1–5, steps > 0, cutoff
  /// ratio ≥ 1, ω_eq ≥ 0), or nullopt. Pure; the linear solver's fit to the model is checked
  /// when the system is built (ShaftLineSystem::solver_kind).
  std::optional<OptionProblem> validate(const models::Model& model) const;
};

/// Prescribed mean rotation of the reference disc: Ω(t) = Ω₀ + α·t, φ(t) = Ω₀·t + ½·α·t².
struct SpeedProfile {
  double initial_speed = 0;  ///< Ω₀ [rad/s]; > 0.
  double acceleration = 0;   ///< α [rad/s²].
  double speed(double t) const { return initial_speed + acceleration * t; }
  double angle(double t) const { return initial_speed * t + 0.5 * acceleration * t * t; }
  /// Time at which φ reaches `angle` (≥ 0) [s].
  double time_at_angle(double angle) const;
};

/// One FE shaft reduced by Craig–Bampton (TimeDomainOptions::fe_reduction).
struct ReducedShaft {
  int shaft = 0;             ///< index into Model::shafts.
  std::string id;            ///< the shaft's id.
  int inner_nodes = 0;       ///< coordinates replaced.
  int modes = 0;             ///< fixed-interface modes kept.
  double highest_kept = 0;   ///< [rad/s] (0 without modes).
  double first_omitted = 0;  ///< [rad/s] lowest mode left out (0: none left out).
};

/// The shaft line (1) as a first-order CVODE system. Exposed for tests (Jacobian check) and the
/// benchmark; the analyses (simulate.hpp, runup.hpp) build it.
class ShaftLineSystem : public integrators::OdeSystem {
 public:
  /// \param max_excitation_frequency highest excitation frequency of the run [rad/s] (sets the
  ///        regularising inertia of zero-inertia coordinates).
  ShaftLineSystem(const models::Model& model, const TimeDomainOptions& options,
                  const SpeedProfile& profile, double max_excitation_frequency);
  ~ShaftLineSystem() override;

  int size() const override;
  void rhs(double t, const double* y, double* ydot) override;
  void jacobian(double t, const double* y, const integrators::JacobianWriter& set) override;
  std::pair<int, int> bandwidths() const override;
  bool has_newton_solver() const override;
  bool jacobian_depends_on_state() const override;
  bool is_affine() const override;
  /// `vibratory angle|speed of disc "id"` or `... of node k of shaft "id"` (FE inner node).
  std::string state_name(int i) const override;
  /// "reference disc at … rpm" (the prescribed speed at t).
  std::string describe_time(double t) const override;
  void newton_factor(double t, const double* y, double gamma) override;
  void newton_solve(double* b) override;

  /// The linear solver to use for the requested option (kAuto resolved).
  /// \throws OptionError (TimeDomainOptions.solver) when structured or band is requested for a
  ///   model it cannot serve.
  integrators::LinearSolverKind solver_kind(TimeSolver requested) const;
  const models::Model& model() const;
  /// ω_eq of (2) used [rad/s] (0 unless the equivalent viscous model is asked for).
  double hysteretic_frequency() const;
  /// The time-domain representation of the loss factors
  /// (engine/analysis/modes/damping_representation.hpp).
  const LossFactorModel& loss_factor_model() const;
  /// Frequency-domain steady state of (1) at the profile's initial speed (linear, prescribed
  /// angles, harmonic orders up to analyses.max_order, plus the static twist of the mean
  /// torques); also returns per-state amplitude scales for the absolute tolerances.
  void steady_state(std::vector<double>& y0, std::vector<double>& scale) const;
  /// The scenario's initial state (models::InitialSpec) as the state y0: named discs at their
  /// values (in their own coordinates), other discs with inertia at rest, FE inner nodes and
  /// unnamed zero-inertia discs at their static positions between them (K_ff q_f = −K_fc q_c;
  /// reduced FE shafts: their modal coordinates 0, the same static shapes). Raises each state's
  /// tolerance scale to at least its initial magnitude.
  void initial_state(std::vector<double>& y0, std::vector<double>& scale) const;
  /// The sampled signals at a state y at time t, into `signals` (signal_count()): the elastic
  /// torque k·Δθ of every element [N·m] (T(Δθ) for nonlinear shafts), every disc's vibratory
  /// angle [rad] and vibratory velocity [rad/s] (own coordinates), and the transmitted torque
  /// [N·m] of every shaft of transmitted_shafts(): T(Δθ) or k·Δθ, plus c·Δθ̇, plus the
  /// element's share of the loss-factor damping (docs/time-domain.md "Transmitted torque").
  /// With reduced FE shafts the inner elements are recovered from q = T q_r + R_a q̈_r + R_v q̇_r
  /// (static, modal and residual-flexibility parts) with q̈_r from `ydot`, the integrator's
  /// interpolated derivative (Integrator::derivative_at), or, when ydot is null, from rhs() at
  /// (t, y); other models do not read ydot (outputs_need_rate()). Not const: like rhs(), it works
  /// in the system's scratch (and evaluates rhs() when ydot is null); allocates nothing.
  void outputs(double t, const double* y, const double* ydot, std::span<double> signals);
  /// Signals of outputs(): elements + 2 × discs + transmitted_shafts().
  std::size_t signal_count() const;
  /// Whether outputs() uses ẏ (the recovery of reduced FE shafts' inner elements).
  bool outputs_need_rate() const;
  /// Shafts with a transmitted torque (reports_transmitted_torque), in the order of outputs().
  const std::vector<int>& transmitted_shafts() const;
  /// FE shafts reduced by Craig–Bampton (empty: the full model), and the cutoff [rad/s].
  const std::vector<ReducedShaft>& reduced_shafts() const;
  double fe_cutoff() const;
  /// Whether the run has the governor's or ice sequences' extra states (docs/time-domain.md).
  bool has_governor() const;
  std::size_t ice_count() const;
  /// The governor's rack torque u [N·m] and its sensor's own speed ω [rad/s] (both 0 without a
  /// governor), then each ice sequence's torque [N·m, the disc's own sense] at (t, y), into
  /// `signals` (2 + ice_count()). No allocation.
  void transient_outputs(double t, const double* y, std::span<double> signals) const;
  /// Clutches simulated (TimeDomainOptions::clutches and the scenario's `clutches`).
  std::size_t clutch_count() const;
  /// Clutch i's signals at (t, y) into `signals` (kClutchSignals): its torque T [N·m] (the
  /// shaft's sense), slip speed Δθ̇ of its shaft [rad/s], interface slip rate ṡ [rad/s] (0 while
  /// it sticks), capacity T_c(t) [N·m] and dissipated energy E [J].
  void clutch_outputs(std::size_t i, double t, const double* y, std::span<double> signals) const;
  static constexpr std::size_t kClutchSignals = 5;
  /// The index of clutch i's shaft in Model::shafts.
  int clutch_shaft(std::size_t i) const;
  /// The extra states' initial values (governor at the balance of the start, ice angles 0,
  /// clutch extensions: the shaft's twist if engaged, else 0; energies 0) and tolerance scales,
  /// appended to the mechanical ones (y0, scale resized to size()).
  void transient_initial_state(std::vector<double>& y0, std::vector<double>& scale) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace torsim::engine
