#pragma once
/// \file
/// Damping matrices that are not element-local: the modal damping of `modal_damping_ratio`
/// (frequency and time domain) and the time-domain representation of hysteretic loss factors
/// (docs/time-domain.md, "Loss factors").
///
/// Loss factors. The frequency domain has the hysteretic stiffness K + iH, H = Σ η_e·K_e, which
/// no causal time-domain model reproduces at all frequencies (Kramers–Kronig: a passive model
/// whose Im K is constant over a band has a Re K that rises by ≈ (2/π)·η·k·ln(ω_b/ω_a) across
/// it). torsim uses the modal strain energy method (Johnson & Kienholz, AIAA J. 20 (1982) 1284)
/// with the non-proportional couplings kept and a stiffness correction. On the elastic modes
/// Φ (mass-normalised, ΦᵀMΦ = I, ΦᵀKΦ = Λ = diag ω_r²) below the cutoff ω_c, with
/// H̃ = ΦᵀHΦ (its diagonal η_r·ω_r² gives the modal loss factors η_r = φ_rᵀHφ_r/φ_rᵀKφ_r):
///
///   C̃ = Ω^{-1/2} H̃ Ω^{-1/2}, Ω = Λ^{1/2} = diag ω_r   (viscous: iωC̃_rr = iH̃_rr at ω = ω_r)  (L1)
///   K̃' = ½ H̃ Λ⁻¹ H̃                 (stiffness: |ω_r²(1 + η_r²/2) − ω² + iωη_rω_r|
///                                     = |ω_r² − ω² + iη_rω_r²|·(1 + O(η⁴)) at every ω)    (L2)
///
/// both symmetric positive semi-definite (congruences of H̃ ≥ 0), so the model is passive. In
/// the model's coordinates C_η = H/ω_c + V(C̃ − H̃/ω_c)Vᵀ and K_η = V K̃' Vᵀ with V = MΦ (n × r):
/// an element-local viscous part H/ω_c (tree pattern; it is what the modes above ω_c and the
/// regularised zero-inertia coordinates see) and a rank-r term, so that the kept modes see exactly
/// C̃. The rank-r terms keep the Newton solve O(n·r) by Sherman–Morrison–Woodbury
/// (LowRankSolver). The stiffness term acts on the vibration about the static twist only (the
/// time domain subtracts K_η q̄ of the static solution q̄ = K⁺T̄), so mean torques are those of K.

#include <string>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include "engine/analysis/modes/modes.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// Modes up to kLossFactorCutoffRatio × the highest excitation frequency of a run get the modal
/// representation (L1, L2) of their loss factors; the modes above respond quasi-statically to
/// everything excited (dynamic amplification ≤ 1/(1 − 1/16²)) and keep the element-local H/ω_c.
/// 16 keeps every mode of the three shipped scenarios. With 4 (7 of the marine scenario's 11
/// modes) the frequency-domain deviation was the same (3.557 %, bench/bench_hysteretic_design),
/// but `simulate` at 350 rpm never passed the cycle test (10⁷ steps): the cut form
/// H/ω_c + V(C̃ − H̃/ω_c)Vᵀ is not positive semi-definite by construction. Left to check.
inline constexpr double kLossFactorCutoffRatio = 16.0;

/// C_modal = MΦ diag(2ζω_i) ΦᵀM over the elastic modes of `basis` (mass-normalised; the first
/// model.rigid_body_modes columns are rigid-body modes and get none), ζ = model.modal_damping_ratio
/// (docs/scenario-format.md): the modal damping of the frequency and the time domain. dof_count ×
/// dof_count.
Eigen::MatrixXd compute_modal_damping_matrix(const models::Model& model, const ModalBasis& basis);

/// How the time domain represents the loss factors (header doc).
struct LossFactorModel {
  enum class Kind {
    kNone,               ///< no loss factor in the model.
    kModal,              ///< (L1, L2): modal strain energy with couplings and stiffness term.
    kEquivalentViscous,  ///< c = η·k/ω_eq on every element (--hysteretic-frequency-hz).
  };
  Kind kind = Kind::kNone;
  double equivalent_frequency = 0;  ///< ω_eq [rad/s] (kEquivalentViscous).
  double cutoff = 0;                ///< ω_c [rad/s] (kModal).
  int elastic_modes = 0;            ///< elastic modes of the model (kModal; of the lowest ones
                                    ///< computed for large models).
  Eigen::VectorXd omega;            ///< ω_r of the kept modes [rad/s], size r.
  Eigen::VectorXd loss_factor;      ///< η_r = H̃_rr/ω_r² of the kept modes [-], size r.
  /// Element-local viscous part [N·m·s/rad], dof_count × dof_count, the pattern of H: H/ω_c
  /// (kModal) or H/ω_eq (kEquivalentViscous).
  Eigen::SparseMatrix<double> local_damping;
  Eigen::MatrixXd basis;      ///< V = MΦ_r [kg·m²/√(kg·m²)], dof_count × r.
  Eigen::MatrixXd shapes;     ///< Φ_r, mass-normalised [1/√(kg·m²)], dof_count × r.
  Eigen::MatrixXd damping;    ///< C̃ − H̃/ω_c, r × r [1/s] (V·damping·Vᵀ in N·m·s/rad).
  Eigen::MatrixXd stiffness;  ///< K̃' of (L2), r × r [1/s²].

  int rank() const { return static_cast<int>(basis.cols()); }
  /// One line for outputs and the report: the model and its parameters.
  std::string describe() const;
};

/// The representation of model's loss factors for a run whose highest excitation frequency is
/// `max_excitation_frequency` [rad/s]. `equivalent_frequency` > 0 [rad/s] selects the equivalent
/// viscous model at that frequency instead. Modes from compute_modal_basis (dense, up to
/// kDenseEigenLimit coordinates) or compute_lowest_modal_basis (the modes below ω_c).
/// \throws NumericalError when the modal model is asked for and the model has no elastic mode.
LossFactorModel compute_loss_factor_model(const models::Model& model,
                                          double max_excitation_frequency,
                                          double equivalent_frequency);

/// Solves (A + U W Uᵀ) x = b for a matrix A with a fast solver (the tree LDLᵀ) and a rank-r
/// update, U n × r real, W r × r, by the Sherman–Morrison–Woodbury identity in the form that
/// needs no W⁻¹ (W may be singular; Golub & Van Loan, Matrix Computations, 4th ed., §2.1.4):
///
///   x = y − Y S⁻¹ W Uᵀ y,   y = A⁻¹b,  Y = A⁻¹U,  S = I + W UᵀY   (r × r, LU with pivoting).
///
/// factor() costs r solves with A and O(n·r² + r³); solve() O(n·r) without allocation.
template <class Scalar>
class LowRankSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// \param u U (n × r); \param w W (r × r); \param solve_a x ← A⁻¹x in place (Vector&).
  template <class SolveA>
  void factor(const Eigen::MatrixXd& u, const Matrix& w, SolveA&& solve_a) {
    u_ = &u;
    w_ = w;
    y_ = u.cast<Scalar>();
    column_.resize(u.rows());
    for (Eigen::Index c = 0; c < u.cols(); ++c) {
      column_ = y_.col(c);
      solve_a(column_);
      y_.col(c) = column_;
    }
    Matrix s = w_ * (u.transpose().cast<Scalar>() * y_);
    s.diagonal().array() += Scalar(1);
    lu_.compute(s);
    t_.resize(u.cols());
    t2_.resize(u.cols());
  }

  /// x ← (A + UWUᵀ)⁻¹b given x = A⁻¹b on entry (the caller's solve with A).
  void correct(Vector& x) {
    t2_.noalias() = u_->transpose().cast<Scalar>() * x;
    t_.noalias() = w_ * t2_;
    t2_ = lu_.solve(t_);
    x.noalias() -= y_ * t2_;
  }

 private:
  const Eigen::MatrixXd* u_ = nullptr;
  Matrix w_, y_;
  Vector column_, t_, t2_;
  Eigen::PartialPivLU<Matrix> lu_;
};

}  // namespace torsim::engine
