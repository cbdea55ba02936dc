#pragma once
/// \file
/// ShaftLineSystem::Impl (shaft_line_system.hpp): the state layout, matrices, excitation sources
/// and output maps of the shaft line system. Private to engine/analysis/time: set up in
/// shaft_line_setup.cpp; right-hand side, Jacobian, Newton matrix and outputs in
/// shaft_line_system.cpp (the integrator's hot path, one translation unit); initial states in
/// initial_state.cpp.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <memory>

#include "engine/analysis/modes/damping_representation.hpp"
#include "engine/analysis/time/craig_bampton.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "excitation/engine_excitation.hpp"
#include "excitation/ice.hpp"
#include "models/core/errors.hpp"
#include "models/model.hpp"
#include "models/numerics/tree_solver.hpp"

namespace torsim::engine {

struct ShaftLineSystem::Impl {
  // The model with its catalogue couplings at their time-domain values
  // (time_domain_coupling_model, shaft_line_setup.cpp); null without such couplings.
  std::unique_ptr<const models::Model> coupling_model;
  const models::Model& model;
  TimeDomainOptions options;
  SpeedProfile profile;
  int n = 0;

  // Craig–Bampton reduced FE shafts (CbReduction; nullopt: the coordinates are the model's).
  std::optional<CbReduction> cb;
  double fe_cutoff = 0;
  std::vector<double> output_rate;  // scratch of outputs(): ẏ when the caller gives none

  // Matrices: tree form (diagonal + coupling to the parent, and to the second coordinate of
  // attached leaves: the CB modes) or dense.
  std::optional<models::TreeStructure> tree;
  std::vector<int> parent;
  std::vector<int> attached;  // coordinates with a second coupling
  Eigen::VectorXd md, me, cd, ce, kd, ke;
  Eigen::VectorXd mx, cx, kx;                             // couplings to the second coordinate
  Eigen::VectorXd negative_md, negative_me, negative_mx;  // −M (tree form), for the Newton solve
  Eigen::MatrixXd m_dense, c_dense, k_dense;
  Eigen::LLT<Eigen::MatrixXd> mass_llt;
  bool lumped = true;  // M diagonal
  std::optional<models::TreeLdl<double>> mass_ldl, newton_ldl;
  double omega_eq = 0;
  double gamma = 0;

  // Loss factors (engine/analysis/modes/damping_representation.hpp): the local part is in C; the
  // modal part is −U(K_r Uᵀ(q − q̄(t)) + C_r Uᵀq̇), U = TᵀV in the integrated coordinates (rank r, 0
  // without).
  LossFactorModel loss;
  Eigen::MatrixXd lr_u, lr_c, lr_k;
  Eigen::VectorXd lr_static_gas, lr_static_acceleration;  // K_r Uᵀq̄ per unit gas scale, per α
  Eigen::VectorXd lr_a, lr_b;                             // scratch, size r
  LowRankSolver<double> newton_lr;
  Eigen::Index rank() const { return lr_u.cols(); }

  // Rigid-body mode u (dof speed factors) and M·u.
  Eigen::VectorXd u, mu;
  double total_inertia = 0;

  // Excitation.
  std::optional<excitation::LineExcitation> line;
  const excitation::Cylinder* cylinder = nullptr;
  /// One per cylinder (of every bank), on its throw's coordinate.
  struct Throw {
    int dof = 0;
    double factor = 1;  // dof factor f_s
    double speed = 1;   // |s_j|
    double sense = 1;   // sign(s_j)
    double firing = 0;  // δ_j
    bool misfire = false;
  };
  std::vector<Throw> throws;
  bool has_trace = false;
  bool has_inertia_torque = false;
  double cycle_revolutions = 2;                     // of the engine's working cycle
  std::vector<std::complex<double>> gas_harmonics;  // index m: order m/P (tangential harmonics)
  std::vector<double> gas_re, gas_im;  // the same, split, at the load of harmonics_speed
  /// Harmonics on a p_mi grid: gas_re/gas_im follow p_mi(Ω) of the prescribed speed
  /// (update_harmonics; excitation/cylinder.hpp "Load").
  bool load_dependent = false;
  double harmonics_speed = -1;             // Ω [rad/s] of gas_re/gas_im
  std::vector<std::size_t> harmonic_slot;  // slot m of each of the cylinder's harmonics
  bool shared_recurrence = false;          // prescribed angles, one crank speed
  std::vector<double> throw_re, throw_im;  // [j·M + m]: e^{−imδ_j/P} per throw (0: misfire)
  std::vector<double> recurrence_c, recurrence_s;  // cos, sin of m·s·φ/P (scratch)
  double mean_unit = 0;                            // Σ_j |s_j|·T̄_j at mean scale 1
  double mean_firing = 0, mean_misfire = 0;  // T̄ of one cylinder at mean scale 1 (mean_scale)
  struct Generic {
    int dof = 0;
    double factor = 1;
    excitation::GenericExcitation g;
  };
  std::vector<Generic> generic;
  int load_dof = 0;
  double load_factor = 1;
  double load_speed = 1;
  double governor_stiffness = 0, governor_damping = 0;  // k_g, c_g (actual angles only)

  // Nonlinear shafts (backlash, tabulated characteristic): T(Δθ) replaces k·Δθ.
  struct Nonlinear {
    int da = 0, db = -1;  // dofs (db −1: ground)
    double fa = 1, fb = 1;
    double k = 0;          // linear stiffness in K
    double half_play = 0;  // backlash/2 [rad]
    const models::TorqueCharacteristic* table = nullptr;
    int off = -1;  // tree: index of the coupling in ke (the child's)
    std::size_t element = 0;
  };
  std::vector<Nonlinear> nonlinear;
  Eigen::VectorXd kd_t, ke_t;  // tangent stiffness (tree), = kd, ke for linear lines
  Eigen::MatrixXd k_dense_t;   // tangent stiffness (dense)
  // Events: time-defined torques at discs.
  struct Event {
    int dof = 0;
    double factor = 1;
    const models::EventSpec* spec = nullptr;
    double sense = 1;  // short circuit: −sign of the disc's speed factor (the torque brakes)
  };
  std::vector<Event> events;

  // Load-line propeller damping during a run-up (models/load_line.hpp): C holds f²·c(Ω₀); the
  // right-hand side adds −f²·(c(Ω(t)) − c(Ω₀))·q̇ at the prescribed speed Ω(t).
  struct PropellerDamping {
    int dof = 0;           // time-domain coordinate
    std::size_t law = 0;   // into Model::load_line_damping
    double factor_sq = 1;  // f² of the disc on its coordinate
    double initial = 0;    // c(Ω₀) [N·m·s/rad], in C
  };
  std::vector<PropellerDamping> propeller_runup;
  // Transient states after the 2n mechanical ones (docs/time-domain.md "Governor", "Ice
  // impacts"): the governor's integrator x_i, actuator u and charge-air b [N·m], its filtered
  // speed ω_f [rad/s], and each ice
  // sequence's propeller angle since its start ψ [rad].
  struct Governor {
    int integrator = -1, actuator = -1, charge_air = -1;  // index in the extra states (−1: none)
    int filter = -1;                                      // the speed filter's ω_f (−1: none)
    double tau_f = 0;                                     // its time constant [s]
    int sensor_dof = 0;
    double sensor_factor = 1;                   // dω/dq̇ of the sensor's own speed: sign(s)·f
    double sensor_speed = 1;                    // |s| of the sensor disc
    std::vector<std::pair<int, double>> drive;  // generalized force per N·m of rack torque
    double kp = 0, ki = 0, sigma = 0, lo = 0, hi = 0, margin = 0, tau_a = 0, tau_ca = 0;
    double rated = 0, initial = 0, set_speed = 0;  // T_rated, u₀, ω_set
    double firing_cylinders = 0;                   // N_f (engine) or 0
    double initial_cylinder_mean = 0;              // T̄ of a firing cylinder at the start [N·m]
    bool harmonics = false;  // the harmonics follow p_mi of the rack (p_mi grid)
  };
  std::optional<Governor> governor;
  /// The governor's law at sensor speed ω and extra states z: the rack command c and its
  /// partial derivatives, the speed error e, the derivatives of the states.
  struct GovernorPoint {
    double c = 0, dc_domega = 0, dc_dx = 0, dc_db = 0;
    double e = 0, de_domega = 0, de_dx = 0, de_db = 0;
    bool hold = false;  // integrator held (anti-windup)
    double u = 0;       // rack torque
  };
  GovernorPoint governor_point(double t, const double* y) const;
  struct Ice {
    int dof = 0;
    double force = 1;  // generalized force per N·m of the disc's own torque: f·sign(s)
    double speed = 1;  // |s| of the disc
    double sense = 1;  // dψ/dq̇: sign(s)·f (actual angles)
    int state = 0;     // index in the extra states
    excitation::IceSequence sequence;
  };
  std::vector<Ice> ice;
  // Friction clutches (models::ClutchSpec; docs/time-domain.md "Clutch"): the shaft's spring k
  // and damper c (the engaged clutch's) in series with a friction interface of capacity T_c(t).
  // Two extra states each: the spring's extension e [rad] and the energy dissipated at the
  // interface E [J]. With the trial torque T* = k·e + c·w (w = Δθ̇, the slip speed of the shaft):
  //   stuck (|T*| <= T_c): ṡ = 0, T = T*;  slipping: ṡ = sign(T*)(|T*| − T_c)/(c_reg + c),
  //   T = T* − c·ṡ = sign(T*)(T_c + c_reg|ṡ|);   ė = w − ṡ,  Ė = T·ṡ
  // (ṡ the interface's slip rate; c_reg = kClutchRegularisation·T_max/ω_ref). T replaces the
  // shaft's k·Δθ + c·w of K and C: its tangent stiffness in the Newton matrix is 0 (the torque
  // depends on e, not on Δθ), its damping stays c (exact while stuck; slipping, the exact
  // c·c_reg/(c + c_reg) ≈ 0: the Newton matrix is then approximate, docs/time-domain.md).
  struct Clutch {
    int da = 0, db = 0;  // coordinates of the shaft's ends
    double fa = 1, fb = 1;
    double k = 0, c = 0;  // the shaft's stiffness [N·m/rad] and damping [N·m·s/rad]
    int off = -1;         // tree: index of the coupling in ke (the child's)
    std::size_t element = 0;
    double c_reg = 0;  // [N·m·s/rad]
    int state = 0;     // e; E at state + 1 (in the extra states)
    const models::ClutchSpec* spec = nullptr;
    double capacity(double t) const {
      return spec->capacity * spec->fraction(t - spec->engagement_start);
    }
  };
  std::vector<Clutch> clutches;
  /// A clutch's law at extension e, slip speed w and capacity tc: T, ṡ and their derivatives.
  struct ClutchPoint {
    double torque = 0, slip = 0;
    double dslip_de = 0, dslip_dw = 0;
  };
  static ClutchPoint clutch_point(const Clutch& c, double e, double w, double tc) {
    ClutchPoint p;
    const double trial = c.k * e + c.c * w;
    const double excess = std::abs(trial) - tc;
    if (excess <= 0) {
      p.torque = trial;
      return p;
    }
    const double g = 1.0 / (c.c_reg + c.c);
    p.slip = (trial < 0 ? -excess : excess) * g;
    p.dslip_de = c.k * g;
    p.dslip_dw = c.c * g;
    p.torque = trial - c.c * p.slip;
    return p;
  }
  /// Slip speed w = Δθ̇ of clutch c's shaft at the state y.
  static double clutch_slip_speed(const Clutch& c, const double* y) {
    return c.fa * y[2 * c.da + 1] - c.fb * y[2 * c.db + 1];
  }
  int nz = 0;  // extra states
  int nt() const { return 2 * n + nz; }
  bool has_transients() const { return nz > 0; }
  /// The extra states' linearisation at (t, y): forces ∂f/∂z (n × nz) and the rank-one speed
  /// feedback B·gᵀ (B = the governor's drive, g = ∂c/∂q̇ at the sensor; without an actuator lag),
  /// ∂ż/∂z and ∂ż/∂q̇.
  Eigen::MatrixXd z_force;     // n × (nz + 1): columns ∂f/∂z_j, then B
  Eigen::VectorXd z_gain;      // g (n)
  Eigen::MatrixXd z_zz, z_zv;  // nz × nz, nz × n
  Eigen::MatrixXd z_w;         // (M + γC + γ²K)⁻¹ z_force (Newton)
  Eigen::MatrixXd z_s;         // the Newton's reduced matrix ((nz + 1)²)
  Eigen::PartialPivLU<Eigen::MatrixXd> z_lu;
  Eigen::VectorXd z_rhs, z_xi, z_col;
  void linearise_transients(double t, const double* y);
  void set_up_transients();
  /// ΔT of the governor (rack torque − u₀) and the ice torques into out; ż into zdot.
  void transient_forces(double t, const double* y, Eigen::VectorXd& out, double* zdot);
  /// gas_re/gas_im at the mean indicated pressure p_mi [Pa] (governor on p_mi grid harmonics).
  void update_harmonics_at(double pmi);
  double harmonics_pmi = -1;

  // Transmitted torque of lumped damped shafts (reports_transmitted_torque; docs/time-domain.md
  // "Transmitted torque"): T(Δθ) or k·Δθ, + (c + ηk/ω_c)·Δθ̇ (ω_eq for the equivalent viscous
  // model), + the loss factor's modal share Σ_r ηk·d_r·(1/ω_r − 1/ω_c)·ṗ_r, ṗ = Uᵀq̇.
  struct Transmitted {
    int shaft = 0;
    std::size_t element = 0;
    int da = 0, db = -1;  // model dofs of the ends (db −1: ground)
    int ya = 0, yb = -1;  // their angles' index in the (integrated) state y
    double fa = 1, fb = 1;
    double damping = 0;  // c + the loss factor's element-local part [N·m·s/rad]
  };
  std::vector<Transmitted> transmitted;
  std::vector<int> transmitted_shafts;
  Eigen::MatrixXd transmitted_modal;  // row j: ηk·d_r·(1/ω_r − 1/ω_c) [N·m·s/rad per modal unit]
  Eigen::VectorXd modal_velocity;  // ṗ (scratch of outputs())

  // The sampled outputs (ShaftLineSystem::outputs), precomputed on the integrated state y, in
  // flat lists without branches per sample: the torque k·(f_a y_a − f_b y_b) of every element
  // between two integrated coordinates (or k·f_a y_a to ground), and for the inner elements of
  // reduced FE shafts the row k·(f_a e_a − f_b e_b)ᵀ(T q + R_v q̇ + R_a q̈) over x = (q, q̇, q̈):
  // the static, modal and residual-flexibility parts of the recovery (6), of these elements only.
  struct Twist {
    int out = 0;         // signal
    int ya = 0, yb = 0;  // indices of the angles in y
    double fa = 1, fb = 1, k = 0;
  };
  std::vector<Twist> coupled_output, grounded_output;
  // Inner elements of reduced FE shafts, one dense block per shaft over the entries of
  // x = (q, q̇, q̈) its rows use (the shaft's ends and modes): element torques = map · x_columns.
  struct RecoveredBlock {
    std::vector<std::size_t> elements;  // signals (model elements)
    std::vector<int> columns;           // 2c, 2c + 1: y's angle, velocity of coordinate c;
                                        // 2n + 2c + 1: ẏ's 2c + 1 (its acceleration)
    Eigen::MatrixXd map;                // elements × columns
    Eigen::VectorXd input, output;      // scratch of outputs()
  };
  std::vector<RecoveredBlock> recovered_blocks;
  struct DiscOutput {
    int y = 0;  // index of the angle in y
    double f = 1;
  };
  std::vector<DiscOutput> disc_output;
  // Transmitted torques: signal j (of the transmitted block), its element, the twist rate's
  // coefficients and c + the loss factor's local part (k: that damping).
  std::vector<Twist> coupled_transmitted, grounded_transmitted;
  std::vector<std::size_t> transmitted_element;

  // Scratch (no allocation in rhs() or outputs()): the methods that use these, lr_a/lr_b,
  // recurrence_c/s, output_rate, modal_velocity and the blocks' input/output are not const.
  Eigen::VectorXd q, v, f, w, r;

  // --- Set-up (shaft_line_setup.cpp) ---

  Impl(const models::Model& m, const TimeDomainOptions& o, const SpeedProfile& p,
       double max_frequency);
  Eigen::SparseMatrix<double> regularised_mass(double max_frequency) const;
  void set_up_matrices(const Eigen::SparseMatrix<double>& mass,
                       const Eigen::SparseMatrix<double>& damping,
                       const Eigen::SparseMatrix<double>& stiffness);
  void reduce(Eigen::SparseMatrix<double>& mass, Eigen::SparseMatrix<double>& damping,
              Eigen::SparseMatrix<double>& stiffness);
  void set_up_rigid_body_mode();
  void set_up_excitation();
  void set_up_harmonic_tables();
  void set_up_trace_means();
  void set_up_nonlinear_and_events();
  void set_up_governor();
  double static_shift() const;
  void set_up_loss_factor_statics();
  void set_up_transmitted();
  void set_up_outputs();

  /// Coordinate of model dof d (a disc's: never condensed).
  int coordinate(int d) const {
    if (!cb) return d;
    const int c = cb->index[static_cast<std::size_t>(d)];
    TORSIM_ASSERT(c >= 0);
    return c;
  }

  /// Index of station st's angle in the integrated state, −1 for a condensed inner node.
  int state_index(const models::Station& st) const {
    if (cb && cb->index[static_cast<std::size_t>(st.dof)] < 0) return -1;
    return 2 * coordinate(st.dof);
  }

  // --- The integrator's calls (shaft_line_system.cpp) ---

  /// T(Δθ) and dT/dΔθ of a nonlinear shaft (ShaftSpec::backlash, ::characteristic).
  static std::pair<double, double> nonlinear_torque(const Nonlinear& e, double twist) {
    if (e.table == nullptr) {
      // Dead zone of total width 2·half_play, then the linear stiffness.
      if (twist > e.half_play) return {e.k * (twist - e.half_play), e.k};
      if (twist < -e.half_play) return {e.k * (twist + e.half_play), e.k};
      return {0.0, 0.0};
    }
    const std::vector<double>& x = e.table->twist;
    const std::vector<double>& y = e.table->torque;
    // Segment by binary search; outside the table the end segments extend.
    const auto it = std::upper_bound(x.begin() + 1, x.end() - 1, twist);
    const auto i = static_cast<std::size_t>(it - x.begin());  // 1 .. size−1
    const double slope = (y[i] - y[i - 1]) / (x[i] - x[i - 1]);
    return {y[i - 1] + slope * (twist - x[i - 1]), slope};
  }

  double twist(const Nonlinear& e, const Eigen::VectorXd& qv) const {
    return e.fa * qv[e.da] - (e.db >= 0 ? e.fb * qv[e.db] : 0.0);
  }

  /// Tangent stiffness at the state y (interleaved) into kd_t/ke_t or k_dense_t.
  void update_tangent(const double* y);

  /// y += A x for the couplings of attached leaves (x_s: A(v, second(v))).
  void attached_multiply(const Eigen::VectorXd& xs, const Eigen::VectorXd& x,
                         Eigen::VectorXd& y) const {
    for (int a : attached) {
      const int s = tree->second(a);
      y[a] += xs[a] * x[s];
      y[s] += xs[a] * x[a];
    }
  }

  /// y = M x.
  void multiply_mass(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

  double gas_scale(double omega) const { return has_trace ? cylinder->gas_scale(omega) : 1.0; }
  /// The factor of the mean torques mean_firing, mean_misfire, mean_unit at the prescribed speed
  /// Ω: the trace's scale s, or p_mi(Ω) [Pa] with tangential harmonics (T̄ = p_mi·V_s/Θ).
  double mean_scale(double omega) const {
    if (cylinder == nullptr) return 0.0;
    return has_trace ? cylinder->gas_scale(omega)
                     : cylinder->gas_load(omega).mean_indicated_pressure;
  }
  /// gas_re/gas_im at the load of Ω (harmonics on a p_mi grid; no allocation).
  void update_harmonics(double omega);

  /// Load torque T_L of (3) at speed Ω [N·m].
  double load_torque(double omega) const {
    return (total_inertia * profile.acceleration - mean_scale(omega) * mean_unit) / load_speed;
  }

  /// Generalized forces of (1) (right-hand side without −Kq − Cq̇) into f.
  void forces(double t, const Eigen::VectorXd& qv, const Eigen::VectorXd& vv, Eigen::VectorXd& out);

  void unpack(const double* y) {
    for (int i = 0; i < n; ++i) {
      q[i] = y[2 * i];
      v[i] = y[2 * i + 1];
    }
  }

  void rhs(double t, const double* y, double* ydot);
  /// x ← M⁻¹x: diagonal, tree LDLᵀ or Cholesky solves (never an inverse).
  void solve_mass(Eigen::VectorXd& x) const;
  /// Column j of M⁻¹A for A given by its action (for the dense/band Jacobian).
  void jacobian(double t, const double* y, const integrators::JacobianWriter& set);
  void newton_factor(double t, const double* y, double g);
  void newton_solve(double* b);
};

}  // namespace torsim::engine
