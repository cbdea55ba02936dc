/// \file
/// The shaft line as a CVODE system (time_domain.hpp, docs/time-domain.md) and the two analyses
/// that integrate it: steady state at constant speed and speed ramps.

#include "engine/analysis/time/time_domain.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>

#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/modes/damping_representation.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/model_tree.hpp"
#include "models/numerics/tree_solver.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

using Complex = std::complex<double>;
using models::Model;

namespace {

/// Samples per working cycle for the mean gas torque of a trace (trapezoidal rule on the
/// periodic curve; the interpolated trace is piecewise smooth, so the error is O(h²) ≈ 1e-8).
constexpr int kMeanSamples = 8192;
/// Floor of the absolute-tolerance scale, relative to the largest scale of the same kind
/// (angles or speeds), so that states with no steady-state motion still get a tolerance.
constexpr double kScaleFloor = 1e-3;
/// Samples per working cycle of the steady-state analysis (orders up to N/(2P) resolved;
/// the synthesis then finds the extremes of the resolved signal exactly).
constexpr int kSteadySamples = 256;
/// Samples handed to the whole run's extremes at a time (simulate --duration).
constexpr int kExtremesBlock = 64;
/// Largest regularising inertia of a zero-inertia coordinate, relative to the smallest inertia of
/// the line: its inertia torque then errs a neighbour's by at most this share.
constexpr double kRegularisationInertia = 1e-6;
/// A zero-inertia coordinate's K_dd exceeds the sum of its couplings by more than this
/// fraction of K_dd only when a spring holds it to ground (rounding of the assembly: ~1e-16).
constexpr double kGroundSpringFraction = 1e-9;
/// Event-only runs (no working cycle): samples per period of the highest natural frequency, so
/// that the fastest mode's extremes, refined by parabolas, are within ≈ (2π/32)⁴/24 ≈ 6e-5 of
/// its amplitude.
constexpr double kEventSamplesPerPeriod = 32;
/// ... and at most this many samples per run (a stiff FE model over a long duration); the
/// interval used is in the result (sample_interval_s).
constexpr double kMaxEventSamples = 1e6;
/// Shift μ of K + μM for the static twist of free-free lines, relative to the largest K_dd/M_dd:
/// it only moves the (unloaded) rigid-body component; the elastic part is off by μ/ω_r².
constexpr double kStaticShift = 1e-12;
/// Every kCsvDecimation-th run-up sample goes to the CSV time history.
constexpr int kCsvDecimation = 8;
/// A run-up with fewer windows than this says so (RunupResult::warnings): each window then
/// spans more than 2 % of the ramp's speed range, eight times the step of the default
/// 400-speed forced scan, enough to merge a resonance passage with its flanks.
constexpr int kMinRunupWindows = 50;

double sign_of(double x) {
  return x < 0 ? -1.0 : 1.0;
}

/// y = A x for a symmetric matrix with tree pattern (diagonal d, couplings e to the parent).
void tree_multiply(const std::vector<int>& parent, const Eigen::VectorXd& d,
                   const Eigen::VectorXd& e, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const Eigen::Index n = d.size();
  for (Eigen::Index v = 0; v < n; ++v) y[v] = d[v] * x[v];
  for (Eigen::Index v = 0; v < n; ++v) {
    const int p = parent[static_cast<std::size_t>(v)];
    if (p < 0) continue;
    y[v] += e[v] * x[p];
    y[p] += e[v] * x[v];
  }
}

/// y ← y − (A x + B z) for two symmetric matrices with the same tree pattern (diagonals a, b,
/// couplings ae, be to the parent): K q + C q̇ of the right-hand side, and M v − γ K q of the
/// Newton solve, in one pass over the tree.
void tree_subtract_two(const std::vector<int>& parent, const Eigen::VectorXd& a,
                       const Eigen::VectorXd& ae, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& b, const Eigen::VectorXd& be,
                       const Eigen::VectorXd& z, Eigen::VectorXd& y) {
  const Eigen::Index n = a.size();
  for (Eigen::Index v = 0; v < n; ++v) {
    double sum = a[v] * x[v] + b[v] * z[v];
    const int p = parent[static_cast<std::size_t>(v)];
    if (p >= 0) {
      sum += ae[v] * x[p] + be[v] * z[p];
      y[p] -= ae[v] * x[v] + be[v] * z[v];
    }
    y[v] -= sum;
  }
}

/// Craig–Bampton reduction of the FE shafts (docs/time-domain.md, "Reduced FE shafts"). For the
/// inner nodes I of a shaft between end coordinates B (one or two; a grounded end has none):
///
///   q_I = Ψ q_B + Φ η,   Ψ = −K_II⁻¹ K_IB (constraint modes: the static shape),
///   K_II φ_k = ω_k² M_II φ_k, φ_kᵀ M_II φ_k = 1 (fixed-interface modes, ω_k ≤ cutoff kept)
///
/// (Craig & Bampton, AIAA J. 6 (1968) 1313). Then q_model = T q with q = (kept model coordinates,
/// η of every reduced shaft), and M_r = TᵀMT, C_r = TᵀCT, K_r = TᵀKT: η_k has unit mass, stiffness
/// ω_k² and no stiffness coupling to q_B (KΨ + K_IB = 0); its mass couples it to the two ends.
/// The shaft's damping is stiffness-proportional (c_e/k_e equal for all its elements, and the
/// loss factor's c_eq ∝ k), so C_r has the same pattern: checked, else the shaft stays full.
struct CbReduction {
  int kept = 0;                           // kept model coordinates (lead the coordinates)
  std::vector<int> index;                 // model dof → coordinate, −1: condensed inner node
  std::vector<int> model_dof;             // coordinate → model dof, −1: modal coordinate
  Eigen::SparseMatrix<double> transform;  // T (model dofs × coordinates)
  // Residual-flexibility recovery of the inner nodes (the omitted modes' quasi-static response
  // to the ends' inertia and damping loads): q_model = T q + R_a q̈ + R_v q̇ (model dofs ×
  // coordinates, nonzero in the ends' columns only).
  Eigen::SparseMatrix<double> recover_a, recover_v;
  struct Modal {
    int shaft = 0, number = 0;
    double omega = 0;
    int a = -1, b = -1;  // model dofs of the shaft's ends (b −1: grounded end)
  };
  std::vector<Modal> modal;  // coordinate kept + i
  std::vector<ReducedShaft> shafts;
};

/// Dropped entries of the reduced matrices (rounding of exact CB zeros) must be this small
/// relative to √(A_ii·A_jj).
constexpr double kCbZero = 1e-9;

std::optional<CbReduction> craig_bampton(const Model& m, const Eigen::SparseMatrix<double>& mass,
                                         const Eigen::SparseMatrix<double>& damping,
                                         const Eigen::SparseMatrix<double>& stiffness,
                                         double cutoff) {
  const int n = m.dof_count;
  std::vector<int> stations_on(static_cast<std::size_t>(n), 0);
  for (const models::Station& st : m.stations) ++stations_on[static_cast<std::size_t>(st.dof)];
  std::vector<bool> massless(static_cast<std::size_t>(n), false);
  for (int d : m.massless_dofs) massless[static_cast<std::size_t>(d)] = true;
  struct Part {
    int shaft = 0;
    std::vector<int> inner;  // model dofs, node order
    int a = -1, b = -1;      // end dofs (b −1: ground)
    Eigen::MatrixXd psi, phi, ra, rv;
    Eigen::VectorXd omega;  // kept
    double first_omitted = 0;
  };
  std::vector<Part> parts;
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    const models::ShaftData& sh = m.shafts[s];
    if (sh.element_count < 2 || sh.inertia <= 0 || sh.backlash > 0 || sh.characteristic) continue;
    Part p;
    p.shaft = static_cast<int>(s);
    bool ok = true;
    for (const models::Station& st : m.stations) {
      if (st.disc >= 0 || st.shaft != p.shaft) continue;
      ok = ok && stations_on[static_cast<std::size_t>(st.dof)] == 1 &&
           !massless[static_cast<std::size_t>(st.dof)];
      p.inner.push_back(st.dof);
    }
    const models::Element& first = m.elements[static_cast<std::size_t>(sh.first_element)];
    const models::Element& last =
        m.elements[static_cast<std::size_t>(sh.first_element + sh.element_count - 1)];
    p.a = m.stations[static_cast<std::size_t>(first.a)].dof;
    p.b = last.b == models::kGround ? -1 : m.stations[static_cast<std::size_t>(last.b)].dof;
    if (!ok || p.inner.empty() || p.a == p.b) continue;
    const auto ni = static_cast<Eigen::Index>(p.inner.size());
    for (Eigen::Index i = 0; i < ni; ++i)
      local[static_cast<std::size_t>(p.inner[static_cast<std::size_t>(i)])] = static_cast<int>(i);
    const Eigen::Index nb = p.b >= 0 ? 2 : 1;
    // Dense blocks of the inner nodes (ii) and their couplings to the ends (ib).
    Eigen::MatrixXd kii = Eigen::MatrixXd::Zero(ni, ni), mii = kii, cii = kii;
    Eigen::MatrixXd kib = Eigen::MatrixXd::Zero(ni, nb), mib = kib, cib = kib;
    for (const auto& [a, ii, ib] :
         {std::tuple{&stiffness, &kii, &kib}, std::tuple{&mass, &mii, &mib},
          std::tuple{&damping, &cii, &cib}}) {
      for (Eigen::Index j = 0; j < ni && ok; ++j) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(*a, p.inner[j]); it; ++it) {
          const int row = static_cast<int>(it.row());
          const int l = local[static_cast<std::size_t>(row)];
          if (l >= 0) {
            (*ii)(l, j) = it.value();
          } else if (row == p.a) {
            (*ib)(j, 0) = it.value();
          } else if (row == p.b) {
            (*ib)(j, 1) = it.value();
          } else if (it.value() != 0) {
            ok = false;  // coupled to something else (not an FE shaft's inner node)
          }
        }
      }
    }
    for (int d : p.inner) local[static_cast<std::size_t>(d)] = -1;
    if (!ok) continue;
    const Eigen::LLT<Eigen::MatrixXd> kii_llt(kii);
    if (kii_llt.info() != Eigen::Success) continue;
    p.psi = -kii_llt.solve(kib);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kii, mii);
    if (eig.info() != Eigen::Success) continue;
    const Eigen::VectorXd& w2 = eig.eigenvalues();  // ascending
    Eigen::Index keep = 0;
    while (keep < ni && w2[keep] <= cutoff * cutoff) ++keep;
    p.phi = eig.eigenvectors().leftCols(keep);
    p.omega = w2.head(keep).cwiseMax(0.0).cwiseSqrt();
    p.first_omitted = keep < ni ? std::sqrt(w2[keep]) : 0.0;
    // Residual flexibility G = K_II⁻¹ − Φ Ω⁻² Φᵀ (the omitted modes' static flexibility) times the
    // loads on the inner nodes from the ends' motion, −(M_II Ψ + M_IB) q̈_B − (C_II Ψ + C_IB) q̇_B
    // (the mode-acceleration method, e.g. Craig & Kurdila, "Fundamentals of Structural
    // Dynamics", §14.3): the kept modes' own parts cancel exactly.
    const Eigen::MatrixXd la = mii * p.psi + mib, lv = cii * p.psi + cib;
    const Eigen::VectorXd inverse_w2 = w2.head(keep).cwiseInverse();
    p.ra = -(kii_llt.solve(la) - p.phi * inverse_w2.asDiagonal() * (p.phi.transpose() * la));
    p.rv = -(kii_llt.solve(lv) - p.phi * inverse_w2.asDiagonal() * (p.phi.transpose() * lv));
    // Stiffness-proportional damping: Φᵀ(C_II Ψ + C_IB) = 0 is not needed (mass-like coupling to
    // the ends is allowed), but ΦᵀC_IIΦ must be diagonal for η to stay uncoupled leaves.
    const Eigen::MatrixXd cmm = p.phi.transpose() * cii * p.phi;
    for (Eigen::Index i = 0; i < keep && ok; ++i) {
      for (Eigen::Index j = 0; j < keep; ++j) {
        if (i != j && std::abs(cmm(i, j)) > kCbZero * std::sqrt(std::abs(cmm(i, i) * cmm(j, j))))
          ok = false;
      }
    }
    if (ok) parts.push_back(std::move(p));
  }
  if (parts.empty()) return std::nullopt;

  CbReduction r;
  r.index.assign(static_cast<std::size_t>(n), 0);
  for (const Part& p : parts) {
    for (int d : p.inner) r.index[static_cast<std::size_t>(d)] = -1;
  }
  for (int d = 0; d < n; ++d) {
    if (r.index[static_cast<std::size_t>(d)] < 0) continue;
    r.index[static_cast<std::size_t>(d)] = r.kept++;
    r.model_dof.push_back(d);
  }
  std::vector<Eigen::Triplet<double>> t, ta, tv;
  for (int d = 0; d < n; ++d) {
    const int c = r.index[static_cast<std::size_t>(d)];
    if (c >= 0) t.emplace_back(d, c, 1.0);
  }
  for (const Part& p : parts) {
    const int first_mode = r.kept + static_cast<int>(r.modal.size());
    for (Eigen::Index k = 0; k < p.omega.size(); ++k) {
      r.modal.push_back({p.shaft, static_cast<int>(k) + 1, p.omega[k], p.a, p.b});
      r.model_dof.push_back(-1);
    }
    for (std::size_t i = 0; i < p.inner.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      for (Eigen::Index e = 0; e < p.psi.cols(); ++e) {
        const int c = r.index[static_cast<std::size_t>(e == 0 ? p.a : p.b)];
        t.emplace_back(p.inner[i], c, p.psi(ii, e));
        ta.emplace_back(p.inner[i], c, p.ra(ii, e));
        tv.emplace_back(p.inner[i], c, p.rv(ii, e));
      }
      for (Eigen::Index k = 0; k < p.omega.size(); ++k)
        t.emplace_back(p.inner[i], first_mode + static_cast<int>(k), p.phi(ii, k));
    }
    r.shafts.push_back(
        ReducedShaft{p.shaft, m.shafts[static_cast<std::size_t>(p.shaft)].id,
                     static_cast<int>(p.inner.size()), static_cast<int>(p.omega.size()),
                     p.omega.size() > 0 ? p.omega[p.omega.size() - 1] : 0.0, p.first_omitted});
  }
  r.transform.resize(n, r.kept + static_cast<int>(r.modal.size()));
  r.transform.setFromTriplets(t.begin(), t.end());
  r.recover_a.resize(n, r.transform.cols());
  r.recover_a.setFromTriplets(ta.begin(), ta.end());
  r.recover_v.resize(n, r.transform.cols());
  r.recover_v.setFromTriplets(tv.begin(), tv.end());
  return r;
}

}  // namespace

double SpeedProfile::time_at_angle(double angle) const {
  if (acceleration == 0) return angle / initial_speed;
  // ½αt² + Ω₀t − φ = 0, in the form without cancellation for either sign of α.
  const double disc = initial_speed * initial_speed + 2.0 * acceleration * angle;
  return 2.0 * angle / (initial_speed + std::sqrt(std::max(0.0, disc)));
}

struct ShaftLineSystem::Impl {
  const Model& model;
  TimeDomainOptions options;
  SpeedProfile profile;
  int n = 0;

  // Craig–Bampton reduced FE shafts (CbReduction; nullopt: the coordinates are the model's).
  std::optional<CbReduction> cb;
  double fe_cutoff = 0;
  std::vector<double> output_rate;  // ẏ at an output when the caller gives none (outputs())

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
  double cycle_revolutions = 2;                    // of the engine's working cycle
  std::vector<Complex> gas_harmonics;              // index m: order m/P (tangential harmonics)
  std::vector<double> gas_re, gas_im;              // the same, split
  bool shared_recurrence = false;                  // prescribed angles, one crank speed
  std::vector<double> throw_re, throw_im;          // [j·M + m]: T̂_m e^{−imδ_j/P} per throw
  std::vector<double> recurrence_c, recurrence_s;  // cos, sin of m·s·φ/P (scratch)
  double mean_unit = 0;                            // Σ_j |s_j|·T̄_j at gas scale 1
  double mean_firing = 0, mean_misfire = 0;        // T̄ of one cylinder at gas scale 1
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
  };
  std::vector<Event> events;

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
    Eigen::VectorXd input, output;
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

  // Scratch (no allocation in rhs).
  Eigen::VectorXd q, v, f, w, r;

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
  void update_tangent(const double* y) {
    if (nonlinear.empty()) return;
    if (tree) {
      kd_t = kd;
      ke_t = ke;
    } else {
      k_dense_t = k_dense;
    }
    for (const Nonlinear& e : nonlinear) {
      const double d = e.fa * y[2 * e.da] - (e.db >= 0 ? e.fb * y[2 * e.db] : 0.0);
      const double dk = nonlinear_torque(e, d).second - e.k;
      if (tree) {
        kd_t[e.da] += dk * e.fa * e.fa;
        if (e.db >= 0) {
          kd_t[e.db] += dk * e.fb * e.fb;
          ke_t[e.off] -= dk * e.fa * e.fb;
        }
      } else {
        k_dense_t(e.da, e.da) += dk * e.fa * e.fa;
        if (e.db >= 0) {
          k_dense_t(e.db, e.db) += dk * e.fb * e.fb;
          k_dense_t(e.da, e.db) -= dk * e.fa * e.fb;
          k_dense_t(e.db, e.da) -= dk * e.fa * e.fb;
        }
      }
    }
  }

  /// Coordinate of model dof d (a disc's: never condensed).
  int coordinate(int d) const {
    if (!cb) return d;
    const int c = cb->index[static_cast<std::size_t>(d)];
    TORSIM_ASSERT(c >= 0);
    return c;
  }

  Impl(const Model& m, const TimeDomainOptions& o, const SpeedProfile& p, double max_frequency)
      : model(m), options(o), profile(p), n(m.dof_count) {
    // Loss factors (2): the modal representation, or c_eq = η·k/ω_eq with
    // --hysteretic-frequency-hz; its element-local part goes into C, the rank-r part below.
    loss = compute_loss_factor_model(m, max_frequency, o.hysteretic_frequency);
    omega_eq = loss.equivalent_frequency;
    Eigen::SparseMatrix<double> mass = m.mass;
    Eigen::SparseMatrix<double> damping = m.damping;
    if (loss.kind != LossFactorModel::Kind::kNone) damping += loss.local_damping;
    // Zero-inertia coordinates: regularising inertia ε_d = k_soft/Ω_reg², k_soft the softest
    // spring at d (a coupling |K_dj|, or what K_dd has to ground). Its inertia torque then errs
    // the torque of that spring by ε_d·ω²/k_soft ≤ (ω/Ω_reg)² = 1e-6; with K_dd in its place the
    // error was (K_dd/k_soft)·(ω/Ω_reg)², 0.34 % for a hub between 4e7 and 2.7e4 N·m/rad
    // (found by tests/test_crosscheck.cpp; docs/time-domain.md).
    const double omega_reg = kRegularisationRatio * max_frequency;
    // ... and at most kRegularisationInertia × the smallest inertia of the line: the hub's
    // inertia torque ε_d·θ̈_d is a share ε_d/J of the torque that accelerates a neighbour of
    // inertia J, which the spring bound alone does not limit (a hub between two stiff springs
    // moves with its neighbours: 0.3 % with ε_d = 1.3e-3 next to 0.46 kg·m², docs/testing.md).
    double smallest_inertia = std::numeric_limits<double>::infinity();
    for (int d = 0; d < m.dof_count; ++d) {
      const double j = m.mass.coeff(d, d);
      if (j > 0) smallest_inertia = std::min(smallest_inertia, j);
    }
    for (int d : m.massless_dofs) {
      const double kdd = m.stiffness.coeff(d, d);
      double soft = kdd, coupled = 0;
      for (Eigen::SparseMatrix<double>::InnerIterator it(m.stiffness, d); it; ++it) {
        if (it.row() == d || it.value() == 0) continue;
        soft = std::min(soft, std::abs(it.value()));
        coupled += std::abs(it.value());
      }
      const double to_ground = kdd - coupled;
      if (to_ground > kGroundSpringFraction * kdd) soft = std::min(soft, to_ground);
      mass.coeffRef(d, d) =
          std::min(soft / (omega_reg * omega_reg), kRegularisationInertia * smallest_inertia);
    }
    Eigen::SparseMatrix<double> stiffness = m.stiffness;
    const bool dense = m.has_modal_damping();
    if (!dense) {
      tree = models::tree_structure(m, models::TreePattern::kDamped);
    }
    if (tree && o.fe_reduction && o.solver != TimeSolver::kBand) {
      fe_cutoff = o.fe_cutoff_ratio * max_frequency;
      cb = craig_bampton(m, mass, damping, stiffness, fe_cutoff);
      if (cb) reduce(mass, damping, stiffness);
      if (cb) output_rate.assign(static_cast<std::size_t>(2 * n), 0.0);
    }
    q.setZero(n);
    v.setZero(n);
    f.setZero(n);
    w.setZero(n);
    r.setZero(n);
    for (int d = 0; d < n; ++d) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(mass, d); it; ++it) {
        if (it.row() != d && it.value() != 0) lumped = false;
      }
    }
    if (tree) {
      parent.resize(static_cast<std::size_t>(n));
      for (int d = 0; d < n; ++d) {
        parent[static_cast<std::size_t>(d)] = tree->parent(d);
        if (tree->second(d) >= 0) attached.push_back(d);
      }
      md = tree->diagonal(mass);
      me = tree->to_parent(mass);
      mx = tree->to_second(mass);
      cd = tree->diagonal(damping);
      ce = tree->to_parent(damping);
      cx = tree->to_second(damping);
      kd = tree->diagonal(stiffness);
      ke = tree->to_parent(stiffness);
      kx = tree->to_second(stiffness);
      negative_md = -md;
      negative_me = -me;
      negative_mx = -mx;
      mass_ldl.emplace(*tree);
      newton_ldl.emplace(*tree);
      mass_ldl->factor(md, me, mx, 0.0);
      if (mass_ldl->replaced_zero_pivot()) {
        throw NumericalError("time domain: the mass matrix is singular");
      }
    } else {
      m_dense = Eigen::MatrixXd(mass);
      c_dense = Eigen::MatrixXd(damping);
      k_dense = Eigen::MatrixXd(stiffness);
      if (m.has_modal_damping()) {
        c_dense += compute_modal_damping_matrix(m, compute_modal_basis(m));  // as forced.cpp
      }
      mass_llt.compute(m_dense);
      if (mass_llt.info() != Eigen::Success) {
        throw NumericalError("time domain: the mass matrix is not positive definite");
      }
    }

    if (loss.rank() > 0) {
      lr_u = cb ? Eigen::MatrixXd(cb->transform.transpose() * loss.basis) : loss.basis;
      lr_c = loss.damping;
      lr_k = loss.stiffness;
      lr_a.setZero(rank());
      lr_b.setZero(rank());
    }

    // Rigid-body mode: u_d = s_s/f_s for a station s on coordinate d.
    u.setZero(n);
    for (const models::Station& st : m.stations) {
      // Condensed inner nodes move with their shaft's ends (the constraint modes reproduce the
      // rigid rotation); the modal coordinates have no rigid-body part.
      if (cb && cb->index[static_cast<std::size_t>(st.dof)] < 0) continue;
      u[coordinate(st.dof)] = st.speed_factor / st.dof_factor;
    }
    mu.setZero(n);
    multiply_mass(u, mu);
    total_inertia = u.dot(mu);

    // Excitation sources.
    line.emplace(m);
    if (line->engine()) {
      const excitation::EngineExcitation& e = *line->engine();
      cylinder = &e.cylinder();
      has_trace = cylinder->has_trace();
      has_inertia_torque = m.engine->reciprocating_mass > 0;
      cycle_revolutions = cylinder->revolutions_per_cycle();
      for (int j = 0; j < e.cylinder_count(); ++j) {
        const auto js = static_cast<std::size_t>(j);
        const models::Station& st = m.stations[static_cast<std::size_t>(e.throw_discs()[js])];
        Throw t;
        t.dof = coordinate(st.dof);
        t.factor = st.dof_factor;
        t.speed = std::abs(e.speed_factors()[js]);
        t.sense = sign_of(e.speed_factors()[js]);
        t.firing = e.firing_angles()[js];
        t.misfire = std::find(e.scenario_misfire().begin(), e.scenario_misfire().end(), j + 1) !=
                    e.scenario_misfire().end();
        throws.push_back(t);
      }
      if (!has_trace) {
        // Tangential harmonics: T_g(θ) = Σ Re(T̂_q e^{iqθ}), q = m/P, evaluated by powers of
        // e^{iθ/P} (one sin/cos per cylinder instead of one per order).
        int top = 0;
        for (const models::TangentialHarmonic& h : m.engine->tangential_harmonics) {
          top = std::max(top, static_cast<int>(std::lround(h.order * cycle_revolutions)));
        }
        gas_harmonics.assign(static_cast<std::size_t>(top) + 1, Complex{});
        for (const models::TangentialHarmonic& h : m.engine->tangential_harmonics) {
          const auto k = static_cast<std::size_t>(std::lround(h.order * cycle_revolutions));
          gas_harmonics[k] = cylinder->gas_amplitude(h.order, 1.0, false);
        }
        for (const Complex& a : gas_harmonics) {
          gas_re.push_back(a.real());
          gas_im.push_back(a.imag());
        }
        // Prescribed angles, one crank speed: θ_j = s·φ − δ_j, so T_j = Σ_m Re(T̂_m e^{−imδ_j/P}
        // e^{imsφ/P}): one recurrence of e^{isφ/P} serves every throw, each with its own
        // coefficients (0 for a misfiring cylinder's tangential harmonics).
        shared_recurrence = o.excitation_angle == ExcitationAngle::kPrescribed && !throws.empty();
        for (const Throw& t : throws) {
          shared_recurrence = shared_recurrence && t.speed == throws.front().speed;
        }
        if (shared_recurrence) {
          const std::size_t top_m = gas_harmonics.size();
          for (const Throw& t : throws) {
            for (std::size_t k = 0; k < top_m; ++k) {
              const Complex c =
                  t.misfire ? Complex{}
                            : gas_harmonics[k] * std::polar(1.0, -static_cast<double>(k) *
                                                                     t.firing / cycle_revolutions);
              throw_re.push_back(c.real());
              throw_im.push_back(c.imag());
            }
          }
          recurrence_c.assign(top_m, 0.0);
          recurrence_s.assign(top_m, 0.0);
        }
      } else {
        // Mean torque (3) of the interpolated trace, exactly as integrated (kMeanSamples).
        for (int misfire = 0; misfire < 2; ++misfire) {
          double sum = 0;
          for (int i = 0; i < kMeanSamples; ++i) {
            sum +=
                cylinder->gas_torque(cylinder->cycle_angle() * i / kMeanSamples, 1.0, misfire == 1);
          }
          (misfire == 1 ? mean_misfire : mean_firing) = sum / kMeanSamples;
        }
        for (const Throw& t : throws)
          mean_unit += t.speed * (t.misfire ? mean_misfire : mean_firing);
      }
    }
    for (const excitation::GenericExcitation& g : line->generic()) {
      const models::Station& st = m.stations[static_cast<std::size_t>(g.disc)];
      generic.push_back(Generic{coordinate(st.dof), st.dof_factor, g});
    }
    for (const models::ShaftData& sh : m.shafts) {
      if (sh.backlash <= 0 && !sh.characteristic) continue;
      const models::Element& el = m.elements[static_cast<std::size_t>(sh.first_element)];
      const models::Station& a = m.stations[static_cast<std::size_t>(el.a)];
      Nonlinear e;
      e.da = coordinate(a.dof);
      e.fa = a.dof_factor;
      if (el.b != models::kGround) {
        const models::Station& b = m.stations[static_cast<std::size_t>(el.b)];
        e.db = coordinate(b.dof);
        e.fb = b.dof_factor;
      }
      e.k = el.k;
      e.element = static_cast<std::size_t>(sh.first_element);
      e.half_play = 0.5 * sh.backlash;
      e.table = sh.characteristic ? &*sh.characteristic : nullptr;
      if (tree && e.db >= 0) e.off = parent[static_cast<std::size_t>(e.da)] == e.db ? e.da : e.db;
      nonlinear.push_back(e);
    }
    kd_t = kd;
    ke_t = ke;
    k_dense_t = k_dense;
    for (const models::EventSpec& ev : m.events) {
      const models::Station& st = m.stations[static_cast<std::size_t>(m.disc_index(ev.disc))];
      events.push_back(Event{coordinate(st.dof), st.dof_factor, &ev});
    }
    const models::Station& load = m.stations[static_cast<std::size_t>(m.load_disc)];
    load_dof = coordinate(load.dof);
    load_factor = load.dof_factor;
    load_speed = load.speed_factor;
    if (o.excitation_angle == ExcitationAngle::kActual && m.rigid_body_modes > 0 &&
        m.events.empty()) {
      // With the excitation at the actual crank angles, its mean over a cycle differs from T̄ at
      // second order in the vibration, and the rigid-body mode would drift. A weak governor pulls
      // it back: ω_g = kGovernorRatio × the lowest excitation frequency, critically damped.
      // Not with events: a transient's response must not depend on a numerical device (a net
      // event torque changes the mean speed as it would without a governor; the slow second-
      // order drift is then left as it is, docs/time-domain.md).
      double lowest = 0;
      for (const excitation::OrderLoad& l :
           line->harmonic_loads(p.initial_speed, m.analyses.max_order)) {
        lowest = lowest == 0 ? l.order : std::min(lowest, l.order);
      }
      const double omega_g = kGovernorRatio * lowest * p.initial_speed;
      governor_stiffness = total_inertia * omega_g * omega_g;
      governor_damping = 2.0 * total_inertia * omega_g;
    }
    if (rank() > 0) set_up_loss_factor_statics();
    set_up_transmitted();
    set_up_outputs();
  }

  /// Index of station st's angle in the integrated state, −1 for a condensed inner node.
  int state_index(const models::Station& st) const {
    if (cb && cb->index[static_cast<std::size_t>(st.dof)] < 0) return -1;
    return 2 * coordinate(st.dof);
  }

  /// The output map (coupled_output, grounded_output, recovered_blocks, disc_output and the
  /// transmitted lists).
  void set_up_outputs() {
    std::vector<Eigen::Triplet<double>> difference;  // rows: recovered elements, cols: model dofs
    std::vector<std::size_t> recovered;
    for (std::size_t e = 0; e < model.elements.size(); ++e) {
      const models::Element& el = model.elements[e];
      const models::Station& a = model.stations[static_cast<std::size_t>(el.a)];
      Twist o;
      o.out = static_cast<int>(e);
      o.k = el.k;
      o.fa = a.dof_factor;
      o.ya = state_index(a);
      const models::Station* b = nullptr;
      if (el.b != models::kGround) {
        b = &model.stations[static_cast<std::size_t>(el.b)];
        o.fb = b->dof_factor;
        o.yb = state_index(*b);
      }
      if (o.ya < 0 || (b != nullptr && o.yb < 0)) {
        const auto row = static_cast<int>(recovered.size());
        difference.emplace_back(row, a.dof, el.k * a.dof_factor);
        if (b != nullptr) difference.emplace_back(row, b->dof, -el.k * b->dof_factor);
        recovered.push_back(e);
      } else {
        (b != nullptr ? coupled_output : grounded_output).push_back(o);
      }
    }
    if (!recovered.empty()) {
      // Rows k·(f_a e_a − f_b e_b)ᵀ[T | R_v | R_a] over x = (q, q̇, q̈), then one dense block per
      // shaft over the columns its rows use.
      const auto rows = static_cast<Eigen::Index>(recovered.size());
      Eigen::SparseMatrix<double> d(rows, model.dof_count);
      d.setFromTriplets(difference.begin(), difference.end());
      std::vector<Eigen::Triplet<double>> map;
      int offset = 0;
      for (const Eigen::SparseMatrix<double>* part :
           {&cb->transform, &cb->recover_v, &cb->recover_a}) {
        const Eigen::SparseMatrix<double> product = d * *part;
        for (int col = 0; col < product.outerSize(); ++col) {
          for (Eigen::SparseMatrix<double>::InnerIterator it(product, col); it; ++it) {
            if (it.value() != 0) map.emplace_back(it.row(), offset + col, it.value());
          }
        }
        offset += n;
      }
      Eigen::SparseMatrix<double, Eigen::RowMajor> rowwise(rows, 3 * n);
      rowwise.setFromTriplets(map.begin(), map.end());
      std::map<int, std::vector<Eigen::Index>> by_shaft;
      for (Eigen::Index row = 0; row < rows; ++row) {
        by_shaft[model.elements[recovered[static_cast<std::size_t>(row)]].shaft].push_back(row);
      }
      for (const auto& entry : by_shaft) {
        const std::vector<Eigen::Index>& members = entry.second;
        RecoveredBlock block;
        std::vector<int> x_columns;
        for (const Eigen::Index member : members) {
          block.elements.push_back(recovered[static_cast<std::size_t>(member)]);
          for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rowwise, member); it;
               ++it) {
            x_columns.push_back(static_cast<int>(it.col()));
          }
        }
        std::sort(x_columns.begin(), x_columns.end());
        x_columns.erase(std::unique(x_columns.begin(), x_columns.end()), x_columns.end());
        std::vector<int> position(static_cast<std::size_t>(3 * n), -1);
        for (std::size_t c = 0; c < x_columns.size(); ++c) {
          position[static_cast<std::size_t>(x_columns[c])] = static_cast<int>(c);
          const int j = x_columns[c];  // x = (q, q̇, q̈): y[2i], y[2i + 1], ẏ[2i + 1]
          block.columns.push_back(j < n       ? 2 * j
                                  : j < 2 * n ? 2 * (j - n) + 1
                                              : 2 * n + 2 * (j - 2 * n) + 1);
        }
        const auto block_rows = static_cast<Eigen::Index>(members.size());
        const auto block_cols = static_cast<Eigen::Index>(x_columns.size());
        block.map.setZero(block_rows, block_cols);
        for (Eigen::Index i = 0; i < block_rows; ++i) {
          for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(
                   rowwise, members[static_cast<std::size_t>(i)]);
               it; ++it) {
            block.map(i, position[static_cast<std::size_t>(it.col())]) = it.value();
          }
        }
        block.input.setZero(block_cols);
        block.output.setZero(block_rows);
        recovered_blocks.push_back(std::move(block));
      }
    }
    for (std::size_t d = 0; d < model.discs.size(); ++d) {
      const models::Station& st = model.stations[d];
      disc_output.push_back({state_index(st), st.dof_factor});
    }
    for (std::size_t j = 0; j < transmitted.size(); ++j) {
      const Transmitted& t = transmitted[j];
      const Twist o{static_cast<int>(j), t.ya, t.yb, t.fa, t.fb, t.damping};
      (t.yb >= 0 ? coupled_transmitted : grounded_transmitted).push_back(o);
      transmitted_element.push_back(t.element);
    }
  }

  /// The transmitted torques' coefficients (docs/time-domain.md "Transmitted torque"). The loss
  /// factors' damping C_η = H/ω_c + V(C̃ − H̃/ω_c)Vᵀ is linear in H = Σ_e H_e; element e's share
  /// is its hysteretic torque η_e·k_e applied to the twist of the modal quadrature velocity
  /// L q̇ = q̇/ω_c + Φ(Ω⁻¹ − 1/ω_c)Vᵀq̇ (each kept mode's velocity over its own ω_r, the rest
  /// over ω_c): for a harmonic at ω_r that is iΔθ̂, so the share is iη_e·k_e·Δθ̂, exact at
  /// resonance. The stiffness term V K̃'V ᵀ (O(η²), quadratic in H) is not apportioned.
  void set_up_transmitted() {
    const double local = loss.kind == LossFactorModel::Kind::kModal ? 1.0 / loss.cutoff
                         : loss.kind == LossFactorModel::Kind::kEquivalentViscous
                             ? 1.0 / loss.equivalent_frequency
                             : 0.0;
    std::vector<Eigen::Index> modal_rows;
    for (std::size_t sh = 0; sh < model.shafts.size(); ++sh) {
      if (!reports_transmitted_torque(model, sh)) continue;
      const models::ShaftData& sd = model.shafts[sh];
      const models::Element& el = model.elements[static_cast<std::size_t>(sd.first_element)];
      const models::Station& a = model.stations[static_cast<std::size_t>(el.a)];
      Transmitted t;
      t.shaft = static_cast<int>(sh);
      t.element = static_cast<std::size_t>(sd.first_element);
      t.da = a.dof;
      t.ya = 2 * coordinate(a.dof);  // discs: never condensed
      t.fa = a.dof_factor;
      if (el.b != models::kGround) {
        const models::Station& b = model.stations[static_cast<std::size_t>(el.b)];
        t.db = b.dof;
        t.yb = 2 * coordinate(b.dof);
        t.fb = b.dof_factor;
      }
      t.damping = el.c + el.eta * el.k * local;
      transmitted.push_back(t);
      transmitted_shafts.push_back(t.shaft);
    }
    if (rank() == 0 || transmitted.empty()) return;
    // d_r = f_a φ_r(a) − f_b φ_r(b), the twist of the element in mode r.
    transmitted_modal.setZero(static_cast<Eigen::Index>(transmitted.size()), rank());
    for (std::size_t j = 0; j < transmitted.size(); ++j) {
      const Transmitted& t = transmitted[j];
      const models::Element& el = model.elements[t.element];
      if (el.eta <= 0) continue;
      for (Eigen::Index mode = 0; mode < rank(); ++mode) {
        double d = t.fa * loss.shapes(t.da, mode);
        if (t.db >= 0) d -= t.fb * loss.shapes(t.db, mode);
        transmitted_modal(static_cast<Eigen::Index>(j), mode) =
            el.eta * el.k * d * (1.0 / loss.omega[mode] - 1.0 / loss.cutoff);
      }
    }
    modal_velocity.setZero(rank());
  }

  /// The stiffness term (L2) of the loss factors acts on the vibration about the static twist:
  /// K_r Uᵀq̄ of the static solutions q̄ = K⁺f̄ of the mean loads of (1) per unit gas scale (the
  /// cylinders' mean torques and the load's share of (3)) and per unit α (−Mu and the load's
  /// J_tot share), subtracted in rhs(), so that the mean twist and torques are those of K.
  void set_up_loss_factor_statics() {
    Eigen::VectorXd gas = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd acceleration = -mu;
    for (const Throw& t : throws) {
      gas[t.dof] += t.factor * t.sense * (t.misfire ? mean_misfire : mean_firing);
    }
    gas[load_dof] -= load_factor * mean_unit / load_speed;
    acceleration[load_dof] += load_factor * total_inertia / load_speed;
    double shift = 0;  // free lines: the loads are balanced; the shift makes K regular
    if (model.rigid_body_modes > 0) {
      double top = 0;
      for (int i = 0; i < n; ++i) {
        const double mi = tree ? md[i] : m_dense(i, i);
        const double ki = tree ? kd[i] : k_dense(i, i);
        if (mi > 0) top = std::max(top, ki / mi);
      }
      shift = kStaticShift * top;
    }
    if (tree) {
      models::TreeLdl<double> st(*tree);
      st.factor(kd + shift * md, ke + shift * me, kx + shift * mx, 0.0);
      st.solve(gas);
      st.solve(acceleration);
    } else {
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(k_dense + shift * m_dense);
      gas = lu.solve(gas).eval();
      acceleration = lu.solve(acceleration).eval();
    }
    lr_static_gas = lr_k * (lr_u.transpose() * gas);
    lr_static_acceleration = lr_k * (lr_u.transpose() * acceleration);
  }

  /// Replaces the model's matrices by TᵀAT of the CB reduction and the model's tree by the
  /// reduced one (kept coordinates, modes as attached leaves); keeps the full model (cb reset)
  /// when an entry outside that pattern is more than rounding (kCbZero).
  void reduce(Eigen::SparseMatrix<double>& mass, Eigen::SparseMatrix<double>& damping,
              Eigen::SparseMatrix<double>& stiffness) {
    const Eigen::SparseMatrix<double>& t = cb->transform;
    const Eigen::SparseMatrix<double> tt = t.transpose();
    Eigen::SparseMatrix<double> mr = tt * mass * t, cr = tt * damping * t, kr = tt * stiffness * t;
    const int nr = static_cast<int>(t.cols());
    // Forest of the kept coordinates (their couplings), modes attached to the shaft's ends.
    std::vector<std::pair<int, int>> edges;
    for (const Eigen::SparseMatrix<double>* a : {&mr, &cr, &kr}) {
      for (int col = 0; col < cb->kept; ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
          if (it.row() < col && it.value() != 0)
            edges.emplace_back(static_cast<int>(it.row()), col);
        }
      }
    }
    std::vector<models::TreeStructure::Attached> leaves;
    for (std::size_t i = 0; i < cb->modal.size(); ++i) {
      const CbReduction::Modal& mo = cb->modal[i];
      leaves.push_back(
          {cb->kept + static_cast<int>(i), coordinate(mo.a), mo.b >= 0 ? coordinate(mo.b) : -1});
    }
    const int root = coordinate(model.stations[static_cast<std::size_t>(model.reference_disc)].dof);
    std::optional<models::TreeStructure> reduced =
        models::TreeStructure::from_graph(nr, edges, root, leaves);
    // Entries outside the pattern (mode–mode, the modes' stiffness coupling to the ends) are
    // zero in exact arithmetic: check that they are rounding, then drop them.
    auto structural = [&](int i, int j) {
      const models::TreeStructure& rt = *reduced;
      return rt.parent(i) == j || rt.parent(j) == i || rt.second(i) == j || rt.second(j) == i;
    };
    bool ok = reduced.has_value();
    for (const Eigen::SparseMatrix<double>* a : {&mr, &cr, &kr}) {
      for (int col = 0; col < nr && ok; ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
          const int row = static_cast<int>(it.row());
          if (row == col || structural(row, col)) continue;
          const double scale = std::sqrt(std::abs(mr.coeff(row, row) * mr.coeff(col, col))) +
                               std::sqrt(std::abs(a->coeff(row, row) * a->coeff(col, col)));
          if (std::abs(it.value()) > kCbZero * scale) ok = false;
        }
      }
    }
    if (!ok) {
      cb.reset();
      return;
    }
    tree = std::move(reduced);
    mass = std::move(mr);
    damping = std::move(cr);
    stiffness = std::move(kr);
    n = nr;
  }

  /// y += A x for the couplings of attached leaves (x_s: A(v, second(v))).
  void attached_multiply(const Eigen::VectorXd& xs, const Eigen::VectorXd& x,
                         Eigen::VectorXd& y) const {
    for (int a : attached) {
      const int s = tree->second(a);
      y[a] += xs[a] * x[s];
      y[s] += xs[a] * x[a];
    }
  }

  void multiply_mass(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
    if (tree) {
      tree_multiply(parent, md, me, x, y);
      attached_multiply(mx, x, y);
    } else {
      y.noalias() = m_dense * x;
    }
  }

  double gas_scale(double omega) const { return has_trace ? cylinder->gas_scale(omega) : 1.0; }

  /// Load torque T_L of (3) at speed Ω [N·m].
  double load_torque(double omega) const {
    return (total_inertia * profile.acceleration - gas_scale(omega) * mean_unit) / load_speed;
  }

  /// Generalized forces of (1) (right-hand side without −Kq − Cq̇) into f.
  void forces(double t, const Eigen::VectorXd& qv, const Eigen::VectorXd& vv,
              Eigen::VectorXd& out) {
    const double phi = profile.angle(t);
    const double omega = profile.speed(t);
    const bool actual = options.excitation_angle == ExcitationAngle::kActual;
    if (profile.acceleration != 0) {
      out = -profile.acceleration * mu;  // −M u α
    } else {
      out.setZero();
    }
    if (cylinder != nullptr && shared_recurrence) {
      const std::size_t top_m = recurrence_c.size();
      const double x = throws.front().speed * phi / cycle_revolutions;
      const double c1 = std::cos(x), s1 = std::sin(x);
      double c = 1.0, sn = 0.0;
      for (std::size_t k = 1; k < top_m; ++k) {
        const double cn = c * c1 - sn * s1;
        sn = sn * c1 + c * s1;
        c = cn;
        recurrence_c[k] = c;
        recurrence_s[k] = sn;
      }
      for (std::size_t j = 0; j < throws.size(); ++j) {
        const Throw& th = throws[j];
        const double* re = throw_re.data() + j * top_m;
        const double* im = throw_im.data() + j * top_m;
        double torque = 0;
        for (std::size_t k = 1; k < top_m; ++k)
          torque += re[k] * recurrence_c[k] - im[k] * recurrence_s[k];
        if (has_inertia_torque) {
          torque += cylinder->inertia_torque(th.speed * phi - th.firing, th.speed * omega);
        }
        out[th.dof] += th.factor * th.sense * torque;
      }
    } else if (cylinder != nullptr) {
      const double scale = gas_scale(omega);
      for (const Throw& th : throws) {
        // Crank angle from this cylinder's firing TDC and crank speed, in its sense of rotation.
        const double dq = actual ? th.sense * th.factor * qv[th.dof] : 0.0;
        const double dv = actual ? th.sense * th.factor * vv[th.dof] : 0.0;
        const double theta = th.speed * phi + dq - th.firing;
        const double crank_speed = th.speed * omega + dv;
        double torque = 0;
        if (has_trace) {
          torque = cylinder->gas_torque(theta, scale, th.misfire);
        } else if (!th.misfire) {
          // Σ_m Re(T̂_m e^{imθ/P}) (docs/scenario-format.md: p_q·A_p·r·cos(qθ + φ_q), q = m/P), by
          // the recurrence of e^{iθ/P} in real arithmetic: one sin/cos per throw.
          const double x = theta / cycle_revolutions;
          const double c1 = std::cos(x), s1 = std::sin(x);
          double c = 1.0, sn = 0.0;
          for (std::size_t k = 1; k < gas_re.size(); ++k) {
            const double cn = c * c1 - sn * s1;
            sn = sn * c1 + c * s1;
            c = cn;
            torque += gas_re[k] * c - gas_im[k] * sn;
          }
        }
        if (has_inertia_torque) torque += cylinder->inertia_torque(theta, crank_speed);
        out[th.dof] += th.factor * th.sense * torque;  // virtual work f_s·T_s, common sense
      }
    }
    for (const Generic& g : generic) {
      // T = A·cos(q·φ_disc + phase), φ_disc = s_d·φ_ref + θ_d (engine_excitation.hpp)
      const double angle = g.g.speed_factor * phi + (actual ? g.factor * qv[g.dof] : 0.0);
      out[g.dof] += g.factor * g.g.amplitude_at(omega) * std::cos(g.g.order * angle + g.g.phase);
    }
    out[load_dof] += load_factor * load_torque(omega);
    if (governor_stiffness > 0) {
      // Mean-speed governor at the load disc (docs/time-domain.md): on the rigid-body angle
      // θ_rb = uᵀMq/J_tot, the torque −(k_g θ_rb + c_g θ̇_rb), k_g = J_tot ω_g², c_g = 2 J_tot ω_g.
      const double angle = mu.dot(qv) / total_inertia;
      const double rate = mu.dot(vv) / total_inertia;
      out[load_dof] -=
          load_factor * (governor_stiffness * angle + governor_damping * rate) / load_speed;
    }
    for (const Event& ev : events) {
      // EventSpec: piecewise linear in t − start, 0 before, the last value after.
      const double tau = t - ev.spec->start;
      if (tau <= 0) continue;
      const std::vector<double>& x = ev.spec->time;
      const std::vector<double>& y = ev.spec->torque;
      double torque = y.back();
      if (tau < x.back()) {
        const auto i =
            static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), tau) - x.begin());
        torque = y[i - 1] + (y[i] - y[i - 1]) * (tau - x[i - 1]) / (x[i] - x[i - 1]);
      }
      out[ev.dof] += ev.factor * torque;
    }
  }

  void unpack(const double* y) {
    for (int i = 0; i < n; ++i) {
      q[i] = y[2 * i];
      v[i] = y[2 * i + 1];
    }
  }

  void rhs(double t, const double* y, double* ydot) {
    unpack(y);
    forces(t, q, v, f);
    // f − K q − C q̇
    if (tree) {
      tree_subtract_two(parent, kd, ke, q, cd, ce, v, f);
      for (int a : attached) {  // the CB modes' couplings to their shaft's second end
        const int sc = tree->second(a);
        f[a] -= kx[a] * q[sc] + cx[a] * v[sc];
        f[sc] -= kx[a] * q[a] + cx[a] * v[a];
      }
    } else {
      f.noalias() -= k_dense * q;
      f.noalias() -= c_dense * v;
    }
    if (rank() > 0) {
      // Loss factors' rank-r part: −U(K_r Uᵀ(q − q̄(t)) + C_r Uᵀq̇).
      lr_a.noalias() = lr_u.transpose() * q;
      lr_b.noalias() = lr_k * lr_a;
      lr_a.noalias() = lr_u.transpose() * v;
      lr_b.noalias() += lr_c * lr_a;
      lr_b -= gas_scale(profile.speed(t)) * lr_static_gas +
              profile.acceleration * lr_static_acceleration;
      f.noalias() -= lr_u * lr_b;
    }
    // Nonlinear shafts: the elastic torque T(Δθ) instead of k·Δθ (virtual work: −T·f_a on a,
    // +T·f_b on b).
    for (const Nonlinear& e : nonlinear) {
      const double d = twist(e, q);
      const double correction = nonlinear_torque(e, d).first - e.k * d;
      f[e.da] -= e.fa * correction;
      if (e.db >= 0) f[e.db] += e.fb * correction;
    }
    solve_mass(f);  // q̈ = M⁻¹(…)
    for (int i = 0; i < n; ++i) {
      ydot[2 * i] = v[i];
      ydot[2 * i + 1] = f[i];
    }
  }

  /// x ← M⁻¹x: diagonal, tree LDLᵀ or Cholesky solves (never an inverse).
  void solve_mass(Eigen::VectorXd& x) const {
    if (lumped && tree) {
      x.array() /= md.array();
    } else if (tree) {
      mass_ldl->solve(x);
    } else {
      mass_llt.matrixL().solveInPlace(x);
      mass_llt.matrixU().solveInPlace(x);
    }
  }

  /// Column j of M⁻¹A for A given by its action (for the dense/band Jacobian).
  void jacobian(const double* y, const integrators::JacobianWriter& set) {
    update_tangent(y);
    for (int i = 0; i < n; ++i) set(2 * i, 2 * i + 1, 1.0);  // d q/dt = q̇
    for (int pass = 0; pass < 2; ++pass) {
      for (int j = 0; j < n; ++j) {
        w.setZero();
        w[j] = 1.0;
        if (tree) {
          tree_multiply(parent, pass == 0 ? kd_t : cd, pass == 0 ? ke_t : ce, w, r);
          attached_multiply(pass == 0 ? kx : cx, w, r);
        } else {
          r.noalias() = (pass == 0 ? k_dense_t : c_dense) * w;
        }
        if (rank() > 0) {  // the loss factors' U K_r Uᵀ, U C_r Uᵀ
          r.noalias() += lr_u * ((pass == 0 ? lr_k : lr_c) * lr_u.row(j).transpose());
        }
        solve_mass(r);
        // ∂q̈/∂q = −M⁻¹K, ∂q̈/∂q̇ = −M⁻¹C
        for (int i = 0; i < n; ++i) {
          if (r[i] != 0) set(2 * i + 1, 2 * j + pass, -r[i]);
        }
      }
    }
  }

  void newton_factor(const double* y, double g) {
    // I − γJ reduces to M + γC + γ²K (docs/time-domain.md, "Newton matrix"), K the tangent
    // stiffness at y for nonlinear shafts.
    update_tangent(y);
    gamma = g;
    w = md + g * cd + (g * g) * kd_t;
    r = me + g * ce + (g * g) * ke_t;
    if (attached.empty()) {
      newton_ldl->factor(w, r);
    } else {
      newton_ldl->factor(w, r, mx + g * cx + (g * g) * kx, 0.0);
    }
    if (newton_ldl->replaced_zero_pivot()) {
      throw NumericalError(fmt::format(
          "time domain: the Newton matrix M + γC + γ²K is singular at γ = {:.6g} s", g));
    }
    if (rank() > 0) {
      // + U(γC_r + γ²K_r)Uᵀ of the loss factors, by Sherman–Morrison–Woodbury (O(n·r)).
      newton_lr.factor(lr_u, g * lr_c + (g * g) * lr_k,
                       [this](Eigen::VectorXd& x) { newton_ldl->solve(x); });
    }
  }

  void newton_solve(double* b) {
    // x_q − γ x_v = b_q;  (M + γC + γ²K) x_v = M b_v − γ K b_q;  x_q = b_q + γ x_v.
    unpack(b);
    // f = M b_v − γ K b_q = −((−M) b_v + K (γ b_q)): w = γ b_q, then one pass.
    w = gamma * q;
    f.setZero();
    tree_subtract_two(parent, kd_t, ke_t, w, negative_md, negative_me, v, f);
    for (int a : attached) {
      const int sc = tree->second(a);
      f[a] -= kx[a] * w[sc] + negative_mx[a] * v[sc];
      f[sc] -= kx[a] * w[a] + negative_mx[a] * v[a];
    }
    if (rank() > 0) {  // − γ U K_r Uᵀ b_q
      lr_a.noalias() = lr_u.transpose() * w;
      lr_b.noalias() = lr_k * lr_a;
      f.noalias() -= lr_u * lr_b;
    }
    newton_ldl->solve(f);
    if (rank() > 0) newton_lr.correct(f);
    for (int i = 0; i < n; ++i) {
      b[2 * i] = q[i] + gamma * f[i];
      b[2 * i + 1] = f[i];
    }
  }
};

ShaftLineSystem::ShaftLineSystem(const Model& model, const TimeDomainOptions& options,
                                 const SpeedProfile& profile, double max_excitation_frequency)
    : impl_(std::make_unique<Impl>(model, options, profile, max_excitation_frequency)) {}

ShaftLineSystem::~ShaftLineSystem() = default;

int ShaftLineSystem::size() const {
  return 2 * impl_->n;
}

void ShaftLineSystem::rhs(double t, const double* y, double* ydot) {
  impl_->rhs(t, y, ydot);
}

void ShaftLineSystem::jacobian(double, const double* y, const integrators::JacobianWriter& set) {
  impl_->jacobian(y, set);
}

bool ShaftLineSystem::jacobian_depends_on_state() const {
  return !impl_->nonlinear.empty();
}

std::string ShaftLineSystem::state_name(int i) const {
  const Model& m = impl_->model;
  int dof = i / 2;
  const char* kind = i % 2 == 0 ? "vibratory angle" : "vibratory speed";
  if (impl_->cb) {
    const CbReduction& cb = *impl_->cb;
    if (dof >= cb.kept) {
      const CbReduction::Modal& mo = cb.modal[static_cast<std::size_t>(dof - cb.kept)];
      return fmt::format("{} of fixed-interface mode {} ({:.5g} Hz) of shaft \"{}\"",
                         i % 2 == 0 ? "modal coordinate" : "modal velocity", mo.number,
                         units::rad_per_s_to_hz(mo.omega),
                         m.shafts[static_cast<std::size_t>(mo.shaft)].id);
    }
    dof = cb.model_dof[static_cast<std::size_t>(dof)];
  }
  // A coordinate may carry several stations (a gear group): name its first disc, else its
  // first FE inner node.
  const models::Station* node = nullptr;
  for (const models::Station& st : m.stations) {
    if (st.dof != dof) continue;
    if (st.disc >= 0) {
      return fmt::format("{} of disc \"{}\"", kind, m.discs[static_cast<std::size_t>(st.disc)].id);
    }
    if (node == nullptr) node = &st;
  }
  if (node != nullptr) {
    return fmt::format("{} of node {} of shaft \"{}\"", kind, node->node,
                       m.shafts[static_cast<std::size_t>(node->shaft)].id);
  }
  return fmt::format("{} of coordinate {}", kind, dof);
}

std::string ShaftLineSystem::describe_time(double t) const {
  return fmt::format("reference disc at {:.6g} rpm",
                     units::rad_per_s_to_rpm(impl_->profile.speed(t)));
}

bool ShaftLineSystem::is_affine() const {
  // (1) is affine in (q, q̇) when the excitation does not depend on the state (prescribed
  // angles: no crank-angle feedback, hence no governor either) and every shaft is linear; the
  // structured solver then solves the exact Newton matrix M + γC + γ²K.
  const Impl& s = *impl_;
  return s.tree && s.nonlinear.empty() && s.governor_stiffness == 0 &&
         s.options.excitation_angle == ExcitationAngle::kPrescribed;
}

std::pair<int, int> ShaftLineSystem::bandwidths() const {
  // Interleaved states: coordinate coupling b gives lower 2b + 1, upper 2b (and ≥ 1 for q̇).
  int b = 0;
  for (const Eigen::SparseMatrix<double>* a :
       {&impl_->model.stiffness, &impl_->model.damping, &impl_->model.hysteretic}) {
    for (int col = 0; col < a->outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
        b = std::max(b, std::abs(static_cast<int>(it.row()) - col));
      }
    }
  }
  return {2 * b + 1, std::max(1, 2 * b)};
}

bool ShaftLineSystem::has_newton_solver() const {
  return impl_->tree.has_value();
}

void ShaftLineSystem::newton_factor(double, const double* y, double gamma) {
  impl_->newton_factor(y, gamma);
}

void ShaftLineSystem::newton_solve(double* b) {
  impl_->newton_solve(b);
}

const Model& ShaftLineSystem::model() const {
  return impl_->model;
}

const std::vector<ReducedShaft>& ShaftLineSystem::reduced_shafts() const {
  static const std::vector<ReducedShaft> none;
  return impl_->cb ? impl_->cb->shafts : none;
}

double ShaftLineSystem::fe_cutoff() const {
  return impl_->cb ? impl_->fe_cutoff : 0.0;
}

double ShaftLineSystem::hysteretic_frequency() const {
  return impl_->omega_eq;
}

const LossFactorModel& ShaftLineSystem::loss_factor_model() const {
  return impl_->loss;
}

integrators::LinearSolverKind ShaftLineSystem::solver_kind(TimeSolver requested) const {
  using K = integrators::LinearSolverKind;
  switch (requested) {
    case TimeSolver::kAuto:
      return impl_->tree ? K::kStructured : K::kDense;
    case TimeSolver::kStructured:
      if (!impl_->tree) {
        throw InputError(
            impl_->model.source_file, "--linear-solver",
            "a model whose couplings form a tree, without modal damping (structured)",
            impl_->model.has_modal_damping() ? "modal_damping_ratio > 0" : "a loop of shafts",
            "use --linear-solver dense");
      }
      return K::kStructured;
    case TimeSolver::kDense:
      return K::kDense;
    case TimeSolver::kBand:
      if (impl_->rank() > 0) {
        throw InputError(impl_->model.source_file, "--linear-solver",
                         "a banded Newton matrix for the band solver",
                         "loss factors (their modal representation couples every coordinate)",
                         "use --linear-solver structured or dense, or --hysteretic-frequency-hz "
                         "for the equivalent viscous model");
      }
      if (!impl_->lumped || !impl_->tree) {
        throw InputError(impl_->model.source_file, "--linear-solver",
                         "lumped (diagonal) masses and a tree for the band solver",
                         "consistent-mass FE shafts or a dense damping matrix",
                         "use --linear-solver structured or dense");
      }
      return K::kBand;
  }
  return K::kDense;
}

void ShaftLineSystem::steady_state(std::vector<double>& y0, std::vector<double>& scale) const {
  const Impl& s = *impl_;
  const int n = s.n;
  const double omega = s.profile.initial_speed;
  y0.assign(static_cast<std::size_t>(2 * n), 0.0);
  std::vector<double> amp_q(static_cast<std::size_t>(n), 0.0),
      amp_v(static_cast<std::size_t>(n), 0.0);

  // Harmonic part: (K − ω²M + iωC) Θ̂ = F̂ per order; q(0) = Re ΣΘ̂, q̇(0) = Re Σ iωΘ̂.
  const std::vector<excitation::OrderLoad> loads =
      s.line->harmonic_loads(omega, s.model.analyses.max_order);
  Eigen::VectorXcd rhs(n), diag(n), off(n), second(n);
  std::optional<models::TreeLdl<Complex>> ldl;
  if (s.tree) ldl.emplace(*s.tree);
  for (const excitation::OrderLoad& load : loads) {
    const double w = load.order * omega;
    rhs.setZero();
    for (std::size_t d = 0; d < load.disc_torque.size(); ++d) {
      const models::Station& st = s.model.stations[d];
      rhs[s.coordinate(st.dof)] += st.dof_factor * load.disc_torque[d];
    }
    bool singular = false;
    if (s.tree) {
      double size = 0;  // of k and ω²m before k − ω²m cancels (near a resonance)
      for (int i = 0; i < n; ++i) {
        diag[i] = Complex(s.kd[i] - w * w * s.md[i], w * s.cd[i]);
        off[i] = Complex(s.ke[i] - w * w * s.me[i], w * s.ce[i]);
        second[i] = Complex(s.kx[i] - w * w * s.mx[i], w * s.cx[i]);
        size = std::max(size, std::abs(s.kd[i]) + w * w * std::abs(s.md[i]));
      }
      ldl->factor(diag, off, second, size);
      // A pivot zero to working precision (as in the forced response): solving on
      // would print an amplitude of 1e18 instead of saying that the resonance is undamped.
      singular = ldl->singular();
      if (!singular) ldl->solve(rhs);
      if (!singular && s.rank() > 0) {  // + U(K_r + iωC_r)Uᵀ of the loss factors
        LowRankSolver<Complex> low_rank;
        low_rank.factor(s.lr_u, s.lr_k.cast<Complex>() + Complex(0.0, w) * s.lr_c.cast<Complex>(),
                        [&](Eigen::VectorXcd& x) { ldl->solve(x); });
        low_rank.correct(rhs);
      }
    } else {
      Eigen::MatrixXcd z = s.k_dense.cast<Complex>() - Complex(w * w) * s.m_dense.cast<Complex>() +
                           Complex(0.0, w) * s.c_dense.cast<Complex>();
      if (s.rank() > 0) {
        z += s.lr_u.cast<Complex>() *
             (s.lr_k.cast<Complex>() + Complex(0.0, w) * s.lr_c.cast<Complex>()) *
             s.lr_u.transpose().cast<Complex>();
      }
      rhs = Eigen::PartialPivLU<Eigen::MatrixXcd>(z).solve(rhs).eval();
    }
    if (singular || !rhs.allFinite()) {
      throw NumericalError(fmt::format(
          "time domain: the steady state at {:.6g} rpm is singular at order {:g} (an undamped "
          "resonance has no steady state, and its amplitude also scales the tolerances); add "
          "damping or choose another speed",
          units::rad_per_s_to_rpm(omega), load.order));
    }
    for (int i = 0; i < n; ++i) {
      y0[static_cast<std::size_t>(2 * i)] += rhs[i].real();
      y0[static_cast<std::size_t>(2 * i + 1)] += (Complex(0.0, w) * rhs[i]).real();
      amp_q[static_cast<std::size_t>(i)] += std::abs(rhs[i]);
      amp_v[static_cast<std::size_t>(i)] += w * std::abs(rhs[i]);
    }
  }

  // Static part: K q = T̄ + e_L T_L − M u α (mean torques and acceleration), with the shift μ on
  // free lines (the load balances the rigid-body mode, (3)).
  Eigen::VectorXd f = -s.profile.acceleration * s.mu;
  for (const Impl::Throw& t : s.throws) {
    f[t.dof] +=
        t.factor * t.sense * s.gas_scale(omega) * (t.misfire ? s.mean_misfire : s.mean_firing);
  }
  f[s.load_dof] += s.load_factor * s.load_torque(omega);
  double shift = 0;
  if (s.model.rigid_body_modes > 0) {
    double top = 0;
    for (int i = 0; i < n; ++i) {
      const double mi = s.tree ? s.md[i] : s.m_dense(i, i);
      const double ki = s.tree ? s.kd[i] : s.k_dense(i, i);
      if (mi > 0) top = std::max(top, ki / mi);
    }
    shift = kStaticShift * top;
  }
  Eigen::VectorXd qs = f;
  if (s.tree) {
    models::TreeLdl<double> st(*s.tree);
    st.factor(s.kd + shift * s.md, s.ke + shift * s.me, s.kx + shift * s.mx, 0.0);
    st.solve(qs);
  } else {
    qs = Eigen::PartialPivLU<Eigen::MatrixXd>(s.k_dense + shift * s.m_dense).solve(f).eval();
  }
  if (!qs.allFinite()) throw NumericalError("time domain: the static twist is singular");
  // Remove the rigid-body part (it carries no twist): q ← q − u·(uᵀMq)/J.
  if (s.model.rigid_body_modes > 0) {
    Eigen::VectorXd mq(n);
    const_cast<Impl&>(s).multiply_mass(qs, mq);
    qs -= s.u * (s.u.dot(mq) / s.total_inertia);
  }
  double top_q = 0, top_v = 0;
  for (int i = 0; i < n; ++i) {
    y0[static_cast<std::size_t>(2 * i)] += qs[i];
    amp_q[static_cast<std::size_t>(i)] += std::abs(qs[i]);
    top_q = std::max(top_q, amp_q[static_cast<std::size_t>(i)]);
    top_v = std::max(top_v, amp_v[static_cast<std::size_t>(i)]);
  }
  if (top_q == 0) top_q = 1e-3;  // nothing excited: 1 mrad
  if (top_v == 0) top_v = top_q * std::max(omega, 1.0);
  scale.assign(static_cast<std::size_t>(2 * n), 0.0);
  for (int i = 0; i < n; ++i) {
    scale[static_cast<std::size_t>(2 * i)] =
        std::max(amp_q[static_cast<std::size_t>(i)], kScaleFloor * top_q);
    scale[static_cast<std::size_t>(2 * i + 1)] =
        std::max(amp_v[static_cast<std::size_t>(i)], kScaleFloor * top_v);
  }
}

void ShaftLineSystem::initial_state(std::vector<double>& y0, std::vector<double>& scale) const {
  const Impl& s = *impl_;
  const Model& m = s.model;
  y0.assign(static_cast<std::size_t>(2 * s.n), 0.0);
  if (!m.initial) return;
  const int nd = m.dof_count;
  for (const bool speeds : {false, true}) {
    const std::map<std::string, double>& given = speeds ? m.initial->speed : m.initial->angle;
    // Model coordinates: q_dof = θ_disc / f_disc for a named disc; the other discs with inertia
    // at rest; the rest (FE inner nodes, unnamed zero-inertia discs) free.
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nd);
    std::vector<int> fixed(static_cast<std::size_t>(nd), 0);  // 2: named, 1: at rest
    for (std::size_t d = 0; d < m.discs.size(); ++d) {
      const models::Station& st = m.stations[d];
      const auto dof = static_cast<std::size_t>(st.dof);
      const auto it = given.find(m.discs[d].id);
      if (it == given.end()) {
        if (m.discs[d].inertia > 0 && fixed[dof] == 0) fixed[dof] = 1;
        continue;
      }
      // Gear-connected discs share the coordinate; build_model() checked that their values agree.
      const double value = it->second / st.dof_factor;
      q[st.dof] = value;
      fixed[dof] = 2;
    }
    std::vector<int> free;
    for (int i = 0; i < nd; ++i) {
      if (fixed[static_cast<std::size_t>(i)] == 0) free.push_back(i);
    }
    if (!free.empty()) {
      // Static completion: K_ff q_f = −K_fc q_c on the sparse K (its pattern is the line's, so
      // the sparse Cholesky factor stays O(n)); K_ff is positive definite, every free coordinate
      // being held elastically to the others (build_model's topology checks).
      std::vector<int> position(static_cast<std::size_t>(nd), -1);
      for (std::size_t a = 0; a < free.size(); ++a)
        position[static_cast<std::size_t>(free[a])] = static_cast<int>(a);
      const auto nf = static_cast<Eigen::Index>(free.size());
      std::vector<Eigen::Triplet<double>> entries;
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nf);
      for (int col = 0; col < nd; ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(m.stiffness, col); it; ++it) {
          const int a = position[static_cast<std::size_t>(it.row())];
          if (a < 0) continue;
          const int b = position[static_cast<std::size_t>(col)];
          if (b >= 0) {
            entries.emplace_back(a, b, it.value());
          } else {
            rhs[a] -= it.value() * q[col];
          }
        }
      }
      Eigen::SparseMatrix<double> kff(nf, nf);
      kff.setFromTriplets(entries.begin(), entries.end());
      const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factor(kff);
      if (factor.info() != Eigen::Success) {
        throw NumericalError("time domain: the static positions of the initial state are singular");
      }
      const Eigen::VectorXd qf = factor.solve(rhs);
      for (Eigen::Index a = 0; a < nf; ++a) q[free[static_cast<std::size_t>(a)]] = qf[a];
    }
    for (int i = 0; i < nd; ++i) {
      // Reduced FE shafts: inner nodes are no coordinates (their modal coordinates stay 0).
      const int c = s.cb ? s.cb->index[static_cast<std::size_t>(i)] : i;
      if (c < 0) continue;
      const auto slot = static_cast<std::size_t>(2 * c + (speeds ? 1 : 0));
      y0[slot] = q[i];
      scale[slot] = std::max(scale[slot], std::abs(q[i]));
    }
  }
}

std::size_t ShaftLineSystem::signal_count() const {
  return impl_->model.elements.size() + 2 * impl_->model.discs.size() + impl_->transmitted.size();
}

bool ShaftLineSystem::outputs_need_rate() const {
  return !impl_->recovered_blocks.empty();
}

void ShaftLineSystem::outputs(double t, const double* y, const double* ydot,
                              std::span<double> signals) const {
  Impl& s = *impl_;
  const Model& m = s.model;
  const std::size_t ne = m.elements.size(), nd = m.discs.size();
  double* torque = signals.data();
  for (const Impl::Twist& o : s.coupled_output) {
    torque[o.out] = o.k * (o.fa * y[o.ya] - o.fb * y[o.yb]);
  }
  for (const Impl::Twist& o : s.grounded_output) torque[o.out] = o.k * (o.fa * y[o.ya]);
  if (!s.recovered_blocks.empty()) {
    // Inner elements of reduced FE shafts: (6) with q̈ from the integrator's interpolated ẏ
    // (or, without one, from the right-hand side at (t, y)).
    if (ydot == nullptr) {
      s.rhs(t, y, s.output_rate.data());
      ydot = s.output_rate.data();
    }
    const int top = 2 * s.n;
    for (Impl::RecoveredBlock& block : s.recovered_blocks) {
      for (std::size_t c = 0; c < block.columns.size(); ++c) {
        const int j = block.columns[c];
        block.input[static_cast<Eigen::Index>(c)] = j < top ? y[j] : ydot[j - top];
      }
      block.output.noalias() = block.map * block.input;
      for (std::size_t r = 0; r < block.elements.size(); ++r) {
        torque[block.elements[r]] = block.output[static_cast<Eigen::Index>(r)];
      }
    }
  }
  for (const Impl::Nonlinear& nl : s.nonlinear) {
    // T(Δθ), not k·Δθ (a nonlinear shaft is never reduced: its ends are coordinates).
    double d = nl.fa * y[2 * nl.da];
    if (nl.db >= 0) d -= nl.fb * y[2 * nl.db];
    torque[nl.element] = Impl::nonlinear_torque(nl, d).first;
  }
  double* angle = torque + ne;
  double* velocity = angle + nd;
  for (std::size_t d = 0; d < nd; ++d) {
    const Impl::DiscOutput& o = s.disc_output[d];
    angle[d] = o.f * y[o.y];
    velocity[d] = o.f * y[o.y + 1];
  }
  if (s.transmitted.empty()) return;
  // T = T_elastic + (c + ηk/ω_c)·Δθ̇ + Σ_r ηk·d_r·(1/ω_r − 1/ω_c)·ṗ_r (docs/time-domain.md).
  double* transmitted = velocity + nd;
  for (const Impl::Twist& o : s.coupled_transmitted) {
    transmitted[o.out] = torque[s.transmitted_element[static_cast<std::size_t>(o.out)]] +
                         o.k * (o.fa * y[o.ya + 1] - o.fb * y[o.yb + 1]);
  }
  for (const Impl::Twist& o : s.grounded_transmitted) {
    transmitted[o.out] =
        torque[s.transmitted_element[static_cast<std::size_t>(o.out)]] + o.k * (o.fa * y[o.ya + 1]);
  }
  if (s.transmitted_modal.size() > 0) {
    s.unpack(y);
    s.modal_velocity.noalias() = s.lr_u.transpose() * s.v;
    for (std::size_t j = 0; j < s.transmitted.size(); ++j) {
      transmitted[j] += s.transmitted_modal.row(static_cast<Eigen::Index>(j)).dot(s.modal_velocity);
    }
  }
}

const std::vector<int>& ShaftLineSystem::transmitted_shafts() const {
  return impl_->transmitted_shafts;
}

// ---------------------------------------------------------------------------------------------
// Analyses

namespace {

/// What both analyses need: excitation orders, working cycle, the highest frequency.
struct RunSetup {
  double revolutions = 1;  // common period of every excited order (simulate's window)
  double max_order = 1;    // highest reference order excited
  // The engine's working cycle in reference revolutions (2 crank revolutions four-stroke, 1
  // two-stroke, over |s| of the crank); one reference revolution without an engine.
  double working_cycle = 1;
};

RunSetup run_setup(const Model& model, double speed, const char* command) {
  const excitation::LineExcitation line(model);
  if (!line.engine() && line.generic().empty()) {
    throw InputError(model.source_file, "/",
                     fmt::format("an \"engine\" or \"excitations\" to drive {}", command),
                     "neither");
  }
  RunSetup r;
  std::vector<double> orders;
  for (const excitation::OrderLoad& l : line.harmonic_loads(speed, model.analyses.max_order)) {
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

/// An upper bound of the highest natural frequency [rad/s]: Gershgorin's bound on M_d⁻¹K over
/// the coordinates with inertia, max_i Σ_j |K_ij| / M_ii (M's diagonal only, which for
/// consistent-mass FE elements is 2/3 of the row sum, so the bound only grows).
double highest_frequency_bound(const Model& model) {
  double top = 0;
  for (int i = 0; i < model.dof_count; ++i) {
    const double mi = model.mass.coeff(i, i);
    if (!(mi > 0)) continue;
    double row = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.stiffness, i); it; ++it)
      row += std::abs(it.value());
    top = std::max(top, row / mi);
  }
  if (!(top > 0)) {
    throw InputError(model.source_file, "/shafts",
                     "an elastic element for an event-only run (its sampling follows the highest "
                     "natural frequency)",
                     "none with stiffness");
  }
  return std::sqrt(top);
}

/// Extreme value of the parabola through three equally spaced samples ym, y0, yp with y0 the
/// extreme sample (vertex offset d = ½(ym − yp)/(ym − 2y0 + yp) samples, |d| ≤ ½): y0 − ¼(ym −
/// yp)·d.
double parabola_vertex(double ym, double y0, double yp) {
  const double den = ym - 2.0 * y0 + yp;
  if (den == 0) return y0;
  return y0 - 0.25 * (ym - yp) * (0.5 * (ym - yp) / den);
}

/// One sample (ym, y0, yp) of a signal into its running extremes: when y0 is a local extremum,
/// the vertex of the parabola through the three (RunningExtremes).
inline void refine_extreme(double ym, double y0, double yp, double& high, double& low) {
  if ((y0 >= ym && y0 >= yp) || (y0 <= ym && y0 <= yp)) {
    const double vertex = parabola_vertex(ym, y0, yp);
    high = std::max(high, vertex);
    low = std::min(low, vertex);
  }
}

/// The state of RunningExtremes per signal, and a block of `count` samples, row k of `stride`
/// signals at rows + k·stride, signals [begin, end): scalar, in sample order.
struct ExtremesState {
  double *high, *low, *before, *last, *sum;
};

void extremes_scalar(const double* rows, int count, std::size_t stride, std::size_t begin,
                     std::size_t end, int first, const ExtremesState& st) {
  for (std::size_t i = begin; i < end; ++i) {
    double hi = st.high[i], lo = st.low[i], ym = st.before[i], y0 = st.last[i], sum = st.sum[i];
    for (int k = 0; k < count; ++k) {
      const double yp = rows[static_cast<std::size_t>(k) * stride + i];
      if (k >= first) refine_extreme(ym, y0, yp, hi, lo);
      hi = std::max(hi, yp);
      lo = std::min(lo, yp);
      sum += yp;
      ym = y0;
      y0 = yp;
    }
    st.high[i] = hi;
    st.low[i] = lo;
    st.before[i] = ym;
    st.last[i] = y0;
    st.sum[i] = sum;
  }
}

/// refine_extreme for the lanes j of `mask` of four samples (a, b, c) of four signals (h, l).
void refine_lanes(int mask, const double* a, const double* b, const double* c, double* h,
                  double* l) {
  for (int j = 0; j < 4; ++j) {
    if ((mask & (1 << j)) != 0) refine_extreme(a[j], b[j], c[j], h[j], l[j]);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
/// The same, four signals at a time (AVX2), for the signals [0, 4⌊end/4⌋); returns where it
/// stopped. Bit for bit the results of extremes_scalar: per lane the same operations in the
/// same order (std::max(hi, y) = hi < y ? y : hi is maxpd(y, hi): hi on ties and NaN), and a
/// sample is refined (refine_extreme, exactly as there) only where its vertex could move hi or
/// lo. The vertex of (ym, y0, yp) lies within ⅛|ym − yp| of y0 (|offset| ≤ ½ sample; a local
/// maximum's vertex ≥ y0 ≥ lo, a minimum's ≤ y0 ≤ hi), so a sample with
/// y0 + ¼|ym − yp| < hi and y0 − ¼|ym − yp| > lo leaves both unchanged: skipping it is exact.
/// hi and lo only grow apart, so testing two samples against the values before them is too.
/// For steady signals that leaves the few samples near each cycle's extremes.
/// Lanes of the samples (p, q, r) whose vertex may move hi or lo: q ± ¼|p − r| reaching them.
__attribute__((target("avx2"), always_inline)) inline __m256d extreme_candidates(
    __m256d p, __m256d q, __m256d r, __m256d hi, __m256d lo) {
  const __m256d t = _mm256_mul_pd(_mm256_andnot_pd(_mm256_set1_pd(-0.0), _mm256_sub_pd(p, r)),
                                  _mm256_set1_pd(0.25));
  return _mm256_or_pd(_mm256_cmp_pd(_mm256_add_pd(q, t), hi, _CMP_GE_OQ),
                      _mm256_cmp_pd(_mm256_sub_pd(q, t), lo, _CMP_LE_OQ));
}

/// refine_lanes on the lanes of `mask` of the samples (p, q, r), updating hi and lo.
__attribute__((target("avx2"))) void refine_avx2(int mask, __m256d p, __m256d q, __m256d r,
                                                 __m256d& hi, __m256d& lo) {
  alignas(32) double a[4], b[4], c[4], h[4], l[4];
  _mm256_store_pd(a, p);
  _mm256_store_pd(b, q);
  _mm256_store_pd(c, r);
  _mm256_store_pd(h, hi);
  _mm256_store_pd(l, lo);
  refine_lanes(mask, a, b, c, h, l);
  hi = _mm256_load_pd(h);
  lo = _mm256_load_pd(l);
}

__attribute__((target("avx2"))) std::size_t extremes_avx2(const double* rows, int count,
                                                          std::size_t stride, std::size_t end,
                                                          int first, const ExtremesState& st) {
  std::size_t i = 0;
  for (; i + 4 <= end; i += 4) {
    __m256d hi = _mm256_loadu_pd(st.high + i), lo = _mm256_loadu_pd(st.low + i),
            ym = _mm256_loadu_pd(st.before + i), y0 = _mm256_loadu_pd(st.last + i),
            sum = _mm256_loadu_pd(st.sum + i);
    const double* x = rows + i;
    int k = 0;
    for (; k < count && k < first; ++k, x += stride) {
      const __m256d yp = _mm256_loadu_pd(x);
      hi = _mm256_max_pd(yp, hi);
      lo = _mm256_min_pd(yp, lo);
      sum = _mm256_add_pd(sum, yp);
      ym = y0;
      y0 = yp;
    }
    for (; k + 2 <= count; k += 2, x += 2 * stride) {
      const __m256d y1 = _mm256_loadu_pd(x), y2 = _mm256_loadu_pd(x + stride);
      const __m256d m1 = extreme_candidates(ym, y0, y1, hi, lo),
                    m2 = extreme_candidates(y0, y1, y2, hi, lo);
      if (_mm256_movemask_pd(_mm256_or_pd(m1, m2)) != 0) {
        const int mask1 = _mm256_movemask_pd(m1), mask2 = _mm256_movemask_pd(m2);
        if (mask1 != 0) refine_avx2(mask1, ym, y0, y1, hi, lo);
        hi = _mm256_max_pd(y1, hi);
        lo = _mm256_min_pd(y1, lo);
        if (mask2 != 0) refine_avx2(mask2, y0, y1, y2, hi, lo);
        hi = _mm256_max_pd(y2, hi);
        lo = _mm256_min_pd(y2, lo);
      } else {
        hi = _mm256_max_pd(y2, _mm256_max_pd(y1, hi));
        lo = _mm256_min_pd(y2, _mm256_min_pd(y1, lo));
      }
      sum = _mm256_add_pd(_mm256_add_pd(sum, y1), y2);
      ym = y1;
      y0 = y2;
    }
    for (; k < count; ++k, x += stride) {
      const __m256d yp = _mm256_loadu_pd(x);
      const int mask = _mm256_movemask_pd(extreme_candidates(ym, y0, yp, hi, lo));
      if (mask != 0) refine_avx2(mask, ym, y0, yp, hi, lo);
      hi = _mm256_max_pd(yp, hi);
      lo = _mm256_min_pd(yp, lo);
      sum = _mm256_add_pd(sum, yp);
      ym = y0;
      y0 = yp;
    }
    _mm256_storeu_pd(st.high + i, hi);
    _mm256_storeu_pd(st.low + i, lo);
    _mm256_storeu_pd(st.before + i, ym);
    _mm256_storeu_pd(st.last + i, y0);
    _mm256_storeu_pd(st.sum + i, sum);
  }
  return i;
}
#endif

/// Max and min of each of n signals sampled at equal steps over a whole run, streamed: an
/// interior extreme is refined by the parabola through it and its two neighbours, as in
/// refined_extremes() (error O(h⁴) for a smooth signal); the end samples count as they are.
/// Fed in blocks of samples (add_block), four signals at a time where the machine has AVX2.
class RunningExtremes {
 public:
  explicit RunningExtremes(std::size_t n)
      : high_(n, -std::numeric_limits<double>::infinity()),
        low_(n, std::numeric_limits<double>::infinity()),
        before_(n),
        last_(n),
        sum_(n, 0.0) {}

  /// The next `count` samples of every signal: row k at rows + k·stride (stride ≥ n).
  void add_block(const double* rows, int count, std::size_t stride) {
    const ExtremesState st{high_.data(), low_.data(), before_.data(), last_.data(), sum_.data()};
    // The first two samples of the run have no neighbour before them.
    const int first = static_cast<int>(std::clamp<long>(2 - count_, 0, count));
    std::size_t done = 0;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) done = extremes_avx2(rows, count, stride, high_.size(), first, st);
#endif
    extremes_scalar(rows, count, stride, done, high_.size(), first, st);
    count_ += count;
  }
  /// (max − min)/2 of signal i over the samples so far.
  double half_range(std::size_t i) const {
    return 0.5 * (high_[i] - low_[i]);
  }
  double high(std::size_t i) const {
    return high_[i];
  }  ///< max of signal i so far
  double low(std::size_t i) const {
    return low_[i];
  }  ///< min of signal i so far
  /// Mean of signal i over the samples so far.
  double mean(std::size_t i) const {
    return count_ > 0 ? sum_[i] / static_cast<double>(count_) : 0.0;
  }

 private:
  std::vector<double> high_, low_, before_, last_, sum_;
  long count_ = 0;
};

/// Max and min of equally spaced samples, each refined by the parabola through the extreme
/// sample and its neighbours (error O(h⁴) for a smooth signal).
std::pair<double, double> refined_extremes(const double* x, int count, int stride) {
  int imax = 0, imin = 0;
  for (int i = 1; i < count; ++i) {
    if (x[i * stride] > x[imax * stride]) imax = i;
    if (x[i * stride] < x[imin * stride]) imin = i;
  }
  auto refine = [&](int i) {
    const double y0 = x[i * stride];
    if (i == 0 || i == count - 1) return y0;
    return parabola_vertex(x[(i - 1) * stride], y0, x[(i + 1) * stride]);
  };
  return {refine(imax), refine(imin)};
}

}  // namespace

SimulateResult run_simulate(const Model& model, const SimulateOptions& options) {
  const double speed = options.speed;
  // A line driven by events only (no engine, no excitations) has no working cycle and may stand
  // still: the duration is sampled at kEventSamplesPerPeriod per period of the highest natural
  // frequency (a bound), and the system's highest frequency is that bound.
  const bool event_only = !model.engine && model.excitations.empty() && !model.events.empty();
  if (event_only && options.duration <= 0) {
    throw InputError("command line", "--duration",
                     "a duration (the scenario is driven by \"events\" only)", "none");
  }
  const RunSetup setup = event_only ? RunSetup{} : run_setup(model, speed, "simulate");
  const double cycle_time = event_only ? 0.0 : 2.0 * units::kPi * setup.revolutions / speed;
  if (options.duration > 0 && options.duration < cycle_time) {
    throw InputError("command line", "--duration",
                     fmt::format("at least one working cycle ({:.6g} s at {:.6g} rpm)", cycle_time,
                                 units::rad_per_s_to_rpm(speed)),
                     fmt::format("{:g} s", options.duration));
  }
  const bool history = !model.events.empty() || !options.csv_path.empty();
  if (!model.events.empty() && options.duration <= 0) {
    throw InputError("command line", "--duration",
                     "a duration (the scenario has \"events\": the response is not periodic)",
                     "none");
  }
  const double max_frequency =
      event_only ? highest_frequency_bound(model) : setup.max_order * speed;
  const SpeedProfile profile{speed, 0.0};
  ShaftLineSystem system(model, options.time_domain, profile, max_frequency);
  std::vector<double> y0, scale;
  system.steady_state(y0, scale);
  if (options.initial == InitialState::kRest) std::fill(y0.begin(), y0.end(), 0.0);
  if (options.initial == InitialState::kScenario) system.initial_state(y0, scale);
  integrators::Integrator integrator(system, 0.0, y0,
                                     integrator_options(system, options.time_domain, scale));

  const std::size_t ne = model.elements.size(), nd = model.discs.size();
  const std::vector<int>& transmitted_shafts = system.transmitted_shafts();
  const std::size_t nt = transmitted_shafts.size();
  const int ns = kSteadySamples;
  // Element torques, disc angles, disc speeds, transmitted torques.
  const std::size_t nsig = ne + 2 * nd + nt;
  Eigen::MatrixXd samples(ns, static_cast<Eigen::Index>(nsig));
  std::vector<double> y(y0.size());
  std::vector<double> previous(ne, -1.0), current(ne);

  std::vector<double> peak(model.shafts.size(), 0.0), peak_transmitted(nt, 0.0);
  std::ofstream csv;
  if (!options.csv_path.empty()) {
    csv.open(options.csv_path);
    if (!csv) throw InputError("command line", "--csv", "a writable file", options.csv_path);
    csv << "time_s";
    for (const models::ShaftData& sd : model.shafts) csv << ",torque_" << sd.id << "_nm";
    for (const models::DiscData& d : model.discs) csv << ",speed_" << d.id << "_rpm";
    for (const int sh : transmitted_shafts) {
      csv << ",transmitted_torque_" << model.shafts[static_cast<std::size_t>(sh)].id << "_nm";
    }
    csv << '\n';
  }
  SimulateResult result;
  result.speed = speed;
  result.revolutions_per_cycle = setup.revolutions;
  const bool fixed = options.duration > 0;
  // One sample at time tk: the signals (ShaftLineSystem::outputs) into a block of rows, which
  // the whole run's extremes take kExtremesBlock at a time (fixed duration), into row `row` of
  // the cycle's samples (row < 0: none), the peaks (without a fixed duration: with one they are
  // the extremes'), and the CSV row. The state comes from Integrator::sample (one call of
  // CVODE's normal mode per sample, not one per internal step); reduced FE shafts need q̈: the
  // integrator's interpolated derivative (no right-hand side per sample).
  const std::size_t stride = (nsig + 3) / 4 * 4;  // rows padded to whole groups of 4 signals
  std::vector<double> block(static_cast<std::size_t>(fixed ? kExtremesBlock : 1) * stride);
  int filled = 0;
  RunningExtremes extremes(fixed ? stride : 0);  // the padding repeats the last signal
  const bool rate = system.outputs_need_rate();
  std::vector<double> ydot(rate ? y0.size() : 0);
  auto sample = [&](double tk, double stop, int row) {
    integrator.sample(tk, stop, y);
    if (rate) integrator.derivative_at(tk, ydot);
    double* signal = block.data() + static_cast<std::size_t>(filled) * stride;
    system.outputs(tk, y.data(), rate ? ydot.data() : nullptr, {signal, nsig});
    std::fill(signal + nsig, signal + stride, signal[nsig - 1]);
    if (!fixed && history) {
      for (std::size_t e = 0; e < ne; ++e) {
        const auto sh = static_cast<std::size_t>(model.elements[e].shaft);
        peak[sh] = std::max(peak[sh], std::abs(signal[e]));
      }
      for (std::size_t j = 0; j < nt; ++j) {
        peak_transmitted[j] = std::max(peak_transmitted[j], std::abs(signal[ne + 2 * nd + j]));
      }
    }
    if (row >= 0) {
      for (std::size_t i = 0; i < nsig; ++i) samples(row, static_cast<Eigen::Index>(i)) = signal[i];
    }
    if (csv.is_open()) {
      csv << fmt::format("{:.9g}", tk);
      for (const models::ShaftData& sd : model.shafts) {
        csv << fmt::format(",{:.6g}", signal[static_cast<std::size_t>(sd.first_element)]);
      }
      for (std::size_t d = 0; d < nd; ++d) {
        const double own = std::abs(model.stations[d].speed_factor) * speed +
                           sign_of(model.stations[d].speed_factor) * signal[ne + nd + d];
        csv << fmt::format(",{:.9g}", units::rad_per_s_to_rpm(own));
      }
      for (std::size_t j = 0; j < nt; ++j) csv << fmt::format(",{:.6g}", signal[ne + 2 * nd + j]);
      csv << '\n';
    }
    if (fixed && ++filled == kExtremesBlock) {
      extremes.add_block(block.data(), filled, stride);
      filled = 0;
    }
  };
  if (fixed) {
    // The whole duration on one uniform grid of ns samples per working cycle that ends at the
    // duration: t_k = D − k·h, k = K … 0, the first sample in [0, h). The leading partial cycle
    // is sampled like the others; the last full cycle [D − T, D) also fills the DFT samples.
    double h =
        event_only ? 2.0 * units::kPi / (kEventSamplesPerPeriod * max_frequency) : cycle_time / ns;
    if (event_only && options.duration / h > kMaxEventSamples)
      h = options.duration / kMaxEventSamples;
    result.sample_interval = h;
    const auto count = static_cast<long>(std::floor(options.duration / h * (1.0 + 1e-12)));
    for (long k = count; k >= 0; --k) {
      const double tk = std::max(0.0, options.duration - static_cast<double>(k) * h);
      const int row = !event_only && k >= 1 && k <= ns ? ns - static_cast<int>(k) : -1;
      sample(tk, options.duration, row);
    }
    if (filled > 0) extremes.add_block(block.data(), filled, stride);
    // Working cycles sampled: the whole ones and a leading partial one (none without a cycle).
    result.cycles =
        event_only ? 0 : static_cast<int>(std::ceil(options.duration / cycle_time * (1.0 - 1e-12)));
  } else {
    for (int c = 0; c < options.max_cycles; ++c) {
      const double cycle_start = c * cycle_time, stop = cycle_start + cycle_time;
      for (int k = 0; k < ns; ++k) sample(cycle_start + cycle_time * k / ns, stop, k);
      if (integrator.time() < stop) integrator.advance_to(stop);
      result.cycles = c + 1;
      result.duration = stop;
      // Convergence: half-ranges of the element torques, relative to the largest.
      double top = 0, change = 0;
      for (std::size_t e = 0; e < ne; ++e) {
        const auto col = samples.col(static_cast<Eigen::Index>(e));
        current[e] = 0.5 * (col.maxCoeff() - col.minCoeff());
        top = std::max(top, current[e]);
      }
      for (std::size_t e = 0; e < ne; ++e) {
        change = std::max(change, previous[e] < 0 ? 1.0 : std::abs(current[e] - previous[e]));
      }
      result.cycle_change = top > 0 ? change / top : 0.0;
      if (c > 0 && result.cycle_change < options.cycle_tolerance) break;
      previous = current;
      if (c == options.max_cycles - 1) result.converged = false;
    }
  }
  if (fixed) result.duration = options.duration;

  Eigen::VectorXd half_range(static_cast<Eigen::Index>(nsig)), means(half_range.size());
  if (fixed) {
    // Peaks of the whole run from the refined extremes (the samples alone miss up to
    // 1 − cos(π/16) of a fast mode's peak at 32 samples per period).
    for (std::size_t e = 0; e < ne; ++e) {
      double& p = peak[static_cast<std::size_t>(model.elements[e].shaft)];
      p = std::max({p, extremes.high(e), -extremes.low(e)});
    }
    for (std::size_t j = 0; j < nt; ++j) {
      const std::size_t i = ne + 2 * nd + j;
      peak_transmitted[j] = std::max({peak_transmitted[j], extremes.high(i), -extremes.low(i)});
    }
    // A fixed duration (events, a start from rest): the half-ranges of the whole run; the means
    // of the last whole working cycle (without a cycle: of the whole run).
    for (std::size_t i = 0; i < nsig; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      half_range[ii] = extremes.half_range(i);
      means[ii] = event_only ? extremes.mean(i) : samples.col(ii).mean();
    }
  } else {
    // Harmonics of the last cycle (DFT), then the phase-correct synthesis of their extremes.
    const int top_harmonic = ns / 2 - 1;
    std::vector<double> orders;
    for (int h = 1; h <= top_harmonic; ++h) orders.push_back(h / setup.revolutions);
    // X̂_h = (2/N) Σ_k x_k e^{−2πihk/N}, real and imaginary parts by two real products (the
    // samples are real: a complex product would cost twice as much).
    Eigen::MatrixXd cosine(top_harmonic, ns), sine(top_harmonic, ns);
    for (int h = 1; h <= top_harmonic; ++h) {
      for (int k = 0; k < ns; ++k) {
        const Complex b = std::polar(2.0 / ns, -2.0 * units::kPi * h * k / ns);
        cosine(h - 1, k) = b.real();
        sine(h - 1, k) = b.imag();
      }
    }
    Eigen::MatrixXcd amplitudes(top_harmonic, static_cast<Eigen::Index>(nsig));
    amplitudes.real().noalias() = cosine * samples;
    amplitudes.imag().noalias() = sine * samples;
    means = samples.colwise().mean();
    const Synthesis synthesis(orders, setup.revolutions);
    Eigen::MatrixXd work;
    synthesis.half_ranges(amplitudes, half_range, work);
  }

  const std::vector<double> inverse_modulus = element_stress_factors(model);
  result.shafts.resize(model.shafts.size());
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    if (model.shafts[i].has_geometry()) result.shafts[i].stress = 0;
  }
  std::vector<double> best(model.shafts.size(), -1.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const models::Element& el = model.elements[e];
    ShaftSteady& s = result.shafts[static_cast<std::size_t>(el.shaft)];
    const double hr = half_range[static_cast<Eigen::Index>(e)];
    if (hr > best[static_cast<std::size_t>(el.shaft)]) {
      best[static_cast<std::size_t>(el.shaft)] = hr;
      s.vibratory_torque = hr;
      s.mean_torque = means[static_cast<Eigen::Index>(e)];
    }
    if (s.stress >= 0) s.stress = std::max(s.stress, hr * inverse_modulus[e]);
  }
  result.discs.resize(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    const double mean_speed = std::abs(model.stations[d].speed_factor) * speed;
    result.discs[d].amplitude = half_range[static_cast<Eigen::Index>(ne + d)];
    // (ω_max − ω_min)/ω_mean: undefined without rotation (an event-only run at rest).
    result.discs[d].cyclic_irregularity =
        mean_speed > 0 ? 2.0 * half_range[static_cast<Eigen::Index>(ne + nd + d)] / mean_speed
                       : std::numeric_limits<double>::quiet_NaN();
  }
  for (std::size_t j = 0; j < nt; ++j) {
    ShaftSteady& s = result.shafts[static_cast<std::size_t>(transmitted_shafts[j])];
    s.transmitted_torque = half_range[static_cast<Eigen::Index>(ne + 2 * nd + j)];
    if (fixed || history) s.peak_transmitted_torque = peak_transmitted[j];
  }
  if (fixed || history) {
    for (std::size_t i = 0; i < model.shafts.size(); ++i) result.shafts[i].peak_torque = peak[i];
  }
  result.solver = statistics(integrator, system, options.time_domain);
  return result;
}

RunupResult run_runup(const Model& model, const RunupOptions& options) {
  const std::string cli = "command line";
  if (!(options.from > 0))
    throw InputError(cli, "--from", "a speed > 0 rpm",
                     fmt::format("{:g}", units::rad_per_s_to_rpm(options.from)));
  if (!(options.to > 0) || options.to == options.from) {
    throw InputError(cli, "--to", "a speed > 0 rpm other than --from",
                     fmt::format("{:g}", units::rad_per_s_to_rpm(options.to)));
  }
  if (!(options.rate > 0))
    throw InputError(cli, "--rate", "a rate > 0 rpm/s",
                     fmt::format("{:g}", units::rad_per_s_to_rpm(options.rate)));
  const double top_speed = std::max(options.from, options.to);
  const RunSetup setup = run_setup(model, top_speed, "runup");
  const double alpha = options.to > options.from ? options.rate : -options.rate;
  const SpeedProfile profile{options.from, alpha};
  const double end_time = (options.to - options.from) / alpha;
  // The window of the per-window results: the engine's working cycle (or one reference
  // revolution without an engine), or the stated one. Not the common period of every order
  // (setup.revolutions, simulate's window): for orders that are not commensurate with the
  // engine's (a propeller's blade order behind a gear) it reaches tens of revolutions, over
  // which a run-up changes speed so much that the half-ranges mix speeds.
  const double window =
      options.window_revolutions > 0 ? options.window_revolutions : setup.working_cycle;
  const std::string window_text =
      options.window_revolutions > 0
          ? fmt::format("the stated window of {:g} revolutions", window)
          : fmt::format("{} of {:g} revolutions", model.engine ? "the working cycle" : "a window",
                        window);
  const double cycle_angle = 2.0 * units::kPi * window;
  const double total_angle = profile.angle(end_time);
  const auto cycles = static_cast<int>(std::floor(total_angle / cycle_angle * (1.0 + 1e-12)));
  // The results are per window: a ramp shorter than one has none (found by fuzz_cli).
  if (cycles < 1) {
    throw InputError(
        cli, "--rate",
        "a ramp of at least one window of the results (lower --rate, widen "
        "--from/--to or state a shorter --window-revolutions)",
        fmt::format("{:g} → {:g} rpm at {:g} rpm/s: {:.3g} s, {:.3g} of {}",
                    units::rad_per_s_to_rpm(options.from), units::rad_per_s_to_rpm(options.to),
                    units::rad_per_s_to_rpm(options.rate), end_time, total_angle / cycle_angle,
                    window_text));
  }
  ShaftLineSystem system(model, options.time_domain, profile, setup.max_order * top_speed);
  std::vector<double> y0, scale;
  system.steady_state(y0, scale);
  if (options.initial == InitialState::kRest) std::fill(y0.begin(), y0.end(), 0.0);
  if (options.initial == InitialState::kScenario) system.initial_state(y0, scale);
  integrators::Integrator integrator(system, 0.0, y0,
                                     integrator_options(system, options.time_domain, scale));

  const std::size_t ne = model.elements.size(), nd = model.discs.size();
  const int ns = options.samples_per_cycle;
  const std::vector<double> inverse_modulus = element_stress_factors(model);

  RunupResult result;
  result.revolutions_per_cycle = window;
  if (cycles < kMinRunupWindows) {
    result.warnings.push_back(fmt::format(
        "run-up {:g} → {:g} rpm at {:g} rpm/s: only {} windows ({}), fewer than {}: each "
        "window spans about {:.3g} rpm, so its half-range mixes speeds and a resonance passage "
        "is smeared (lower the rate or state a shorter window)",
        units::rad_per_s_to_rpm(options.from), units::rad_per_s_to_rpm(options.to),
        units::rad_per_s_to_rpm(options.rate), cycles, window_text, kMinRunupWindows,
        std::abs(units::rad_per_s_to_rpm(options.to - options.from)) / cycles));
  }
  result.duration = end_time;
  result.shafts.resize(model.shafts.size());
  result.cyclic_irregularity.assign(nd, {});
  const std::vector<int>& transmitted_shafts = system.transmitted_shafts();
  const std::size_t nt = transmitted_shafts.size();
  for (const int sh : transmitted_shafts) {
    result.shafts[static_cast<std::size_t>(sh)].transmitted_torque.reserve(
        static_cast<std::size_t>(cycles));
  }
  // ns + 1 samples per cycle: both ends included, so that an extreme at a cycle boundary (a
  // growing envelope) is not missed. Per sample: element torques, disc speeds, transmitted.
  const std::size_t width = ne + nd + nt;
  std::vector<double> buffer(static_cast<std::size_t>(ns + 1) * width);
  std::vector<double> y(y0.size()), signal(system.signal_count());
  const bool rate = system.outputs_need_rate();
  std::vector<double> ydot(rate ? y0.size() : 0);
  std::ofstream csv;
  if (!options.csv_path.empty()) {
    csv.open(options.csv_path);
    if (!csv) throw InputError(cli, "--csv", "a writable file", options.csv_path);
    csv << "time_s,speed_rpm";
    for (const models::ShaftData& s : model.shafts) csv << ",torque_" << s.id << "_nm";
    for (const models::DiscData& d : model.discs) csv << ",speed_" << d.id << "_rpm";
    for (const int sh : transmitted_shafts) {
      csv << ",transmitted_torque_" << model.shafts[static_cast<std::size_t>(sh)].id << "_nm";
    }
    csv << '\n';
  }
  for (int c = 0; c < cycles; ++c) {
    const double t0 = profile.time_at_angle(c * cycle_angle);
    const double t1 = std::min(end_time, profile.time_at_angle((c + 1) * cycle_angle));
    for (int k = 0; k <= ns; ++k) {
      // Clamped: the last cycle may end a rounding error after the end of the ramp.
      const double tk = std::min(
          end_time, profile.time_at_angle((c + static_cast<double>(k) / ns) * cycle_angle));
      while (integrator.time() < tk) integrator.step(end_time);
      integrator.state_at(tk, y);
      if (rate) integrator.derivative_at(tk, ydot);
      system.outputs(tk, y.data(), rate ? ydot.data() : nullptr, signal);
      // Row: element torques, disc speeds, transmitted torques (no angles).
      const double* torque = signal.data();
      const double* velocity = torque + ne + nd;
      const double* transmitted = velocity + nd;
      double* row = buffer.data() + static_cast<std::size_t>(k) * width;
      std::copy(torque, torque + ne, row);
      std::copy(velocity, velocity + nd, row + ne);
      std::copy(transmitted, transmitted + nt, row + ne + nd);
      if (csv.is_open() && k % kCsvDecimation == 0 && k < ns) {
        csv << fmt::format("{:.9g},{:.6g}", tk, units::rad_per_s_to_rpm(profile.speed(tk)));
        for (const models::ShaftData& s : model.shafts) {
          csv << fmt::format(",{:.6g}", torque[static_cast<std::size_t>(s.first_element)]);
        }
        for (std::size_t d = 0; d < nd; ++d) {
          const double own = std::abs(model.stations[d].speed_factor) * profile.speed(tk) +
                             sign_of(model.stations[d].speed_factor) * velocity[d];
          csv << fmt::format(",{:.9g}", units::rad_per_s_to_rpm(own));
        }
        for (std::size_t j = 0; j < nt; ++j) csv << fmt::format(",{:.6g}", transmitted[j]);
        csv << '\n';
      }
    }
    const double mean_speed = cycle_angle / (t1 - t0);
    result.speeds.push_back(mean_speed);
    const auto stride = static_cast<int>(width);
    std::vector<double> shaft_hr(model.shafts.size(), 0.0), shaft_stress(model.shafts.size(), 0.0);
    for (std::size_t e = 0; e < ne; ++e) {
      const auto [hi, lo] = refined_extremes(buffer.data() + e, ns + 1, stride);
      const double hr = 0.5 * (hi - lo);
      const auto s = static_cast<std::size_t>(model.elements[e].shaft);
      shaft_hr[s] = std::max(shaft_hr[s], hr);
      shaft_stress[s] = std::max(shaft_stress[s], hr * inverse_modulus[e]);
    }
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      RunupResult::Shaft& sh = result.shafts[s];
      sh.vibratory_torque.push_back(shaft_hr[s]);
      if (model.shafts[s].has_geometry()) sh.stress.push_back(shaft_stress[s]);
      if (shaft_hr[s] > sh.peak) {
        sh.peak = shaft_hr[s];
        sh.peak_speed = mean_speed;
      }
    }
    for (std::size_t d = 0; d < nd; ++d) {
      const auto [hi, lo] = refined_extremes(buffer.data() + ne + d, ns + 1, stride);
      result.cyclic_irregularity[d].push_back(
          (hi - lo) / (std::abs(model.stations[d].speed_factor) * mean_speed));
    }
    for (std::size_t j = 0; j < nt; ++j) {
      const auto [hi, lo] = refined_extremes(buffer.data() + ne + nd + j, ns + 1, stride);
      RunupResult::Shaft& sh = result.shafts[static_cast<std::size_t>(transmitted_shafts[j])];
      sh.transmitted_torque.push_back(0.5 * (hi - lo));
      if (0.5 * (hi - lo) > sh.peak_transmitted) {
        sh.peak_transmitted = 0.5 * (hi - lo);
        sh.peak_transmitted_speed = mean_speed;
      }
    }
    if (options.progress) options.progress(static_cast<double>(c + 1) / cycles, mean_speed);
  }
  result.solver = statistics(integrator, system, options.time_domain);
  return result;
}

}  // namespace torsim::engine
