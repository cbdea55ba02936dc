#include "engine/analysis/modes/damping_representation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "engine/analysis/modes/holzer.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

Eigen::MatrixXd compute_modal_damping_matrix(const models::Model& model, const ModalBasis& basis) {
  // C_modal = MΦ diag(2ζω_i) ΦᵀM over the elastic modes, Φ mass-normalised
  // (docs/scenario-format.md, modal_damping_ratio).
  const Eigen::MatrixXd mphi = model.mass * basis.vectors;
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(basis.omega_squared.size());
  for (Eigen::Index i = model.rigid_body_modes; i < weights.size(); ++i) {
    const auto elastic = static_cast<std::size_t>(i - model.rigid_body_modes);
    weights[i] =
        2.0 * model.modal_damping_ratio(elastic) * std::sqrt(std::max(0.0, basis.omega_squared[i]));
  }
  return mphi * weights.asDiagonal() * mphi.transpose();
}

std::string LossFactorModel::describe() const {
  switch (kind) {
    case Kind::kNone:
      return {};
    case Kind::kEquivalentViscous:
      return fmt::format(
          "equivalent viscous damping c = η·k/ω_eq at {:.6g} Hz (--hysteretic-frequency-hz)",
          units::rad_per_s_to_hz(equivalent_frequency));
    case Kind::kModal: {
      const double top = omega.size() > 0 ? loss_factor.maxCoeff() : 0.0;
      return fmt::format(
          "modal strain energy with couplings and stiffness term on {} of {} elastic modes (up to "
          "{:.5g} Hz, cutoff {:.5g} Hz; modal loss factors up to {:.3g}; element-local H/ω_c "
          "for the modes above)",
          omega.size(), elastic_modes,
          omega.size() > 0 ? units::rad_per_s_to_hz(omega[omega.size() - 1]) : 0.0,
          units::rad_per_s_to_hz(cutoff), top);
    }
  }
  return {};
}

LossFactorModel compute_loss_factor_model(const models::Model& model,
                                          double max_excitation_frequency,
                                          double equivalent_frequency) {
  LossFactorModel r;
  const bool any = std::any_of(model.elements.begin(), model.elements.end(),
                               [](const models::Element& e) { return e.eta > 0; });
  if (!any) return r;
  if (equivalent_frequency > 0) {
    r.kind = LossFactorModel::Kind::kEquivalentViscous;
    r.equivalent_frequency = equivalent_frequency;
    r.local_damping = model.hysteretic * (1.0 / equivalent_frequency);  // c_eq = η·k/ω_eq
    return r;
  }
  r.kind = LossFactorModel::Kind::kModal;
  r.cutoff = kLossFactorCutoffRatio * max_excitation_frequency;
  const ModalBasis basis =
      model.dof_count <= kDenseEigenLimit
          ? compute_modal_basis(model)
          : compute_lowest_modal_basis(
                model, std::min(static_cast<int>(model.dynamic_dofs.size()),
                                count_frequencies_below(model, r.cutoff * r.cutoff) + 1));
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = model.rigid_body_modes; i < basis.omega_squared.size(); ++i) {
    if (!(basis.omega_squared[i] > 0)) continue;
    ++r.elastic_modes;
    if (std::sqrt(basis.omega_squared[i]) <= r.cutoff) kept.push_back(i);
  }
  if (r.elastic_modes == 0) {
    throw NumericalError(
        "time domain: the model has loss factors but no elastic natural frequency for their modal "
        "representation; give --hysteretic-frequency-hz for the equivalent viscous model");
  }
  const auto n = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd phi(model.dof_count, n);
  r.omega.resize(n);
  for (Eigen::Index c = 0; c < n; ++c) {
    phi.col(c) = basis.vectors.col(kept[static_cast<std::size_t>(c)]);
    r.omega[c] = std::sqrt(basis.omega_squared[kept[static_cast<std::size_t>(c)]]);
  }
  // H̃ = ΦᵀHΦ; its diagonal is η_r·ω_r² (modal strain energy: φᵀHφ/φᵀKφ = η_r, φᵀKφ = ω_r²).
  const Eigen::MatrixXd ht = phi.transpose() * (model.hysteretic * phi);
  r.loss_factor = ht.diagonal().array() / r.omega.array().square();
  const Eigen::VectorXd root = r.omega.array().sqrt().inverse();  // Ω^{-1/2} = Λ^{-1/4}
  // (L1) C̃ = Ω^{-1/2} H̃ Ω^{-1/2}, less the kept modes' share of the local part H/ω_c.
  r.damping = root.asDiagonal() * ht * root.asDiagonal();
  r.damping -= ht / r.cutoff;
  // (L2) K̃' = ½ H̃ Λ⁻¹ H̃.
  r.stiffness = 0.5 * ht * r.omega.array().square().inverse().matrix().asDiagonal() * ht;
  r.stiffness = 0.5 * (r.stiffness + r.stiffness.transpose()).eval();
  r.damping = 0.5 * (r.damping + r.damping.transpose()).eval();
  r.basis = model.mass * phi;
  r.shapes = phi;
  r.local_damping = model.hysteretic * (1.0 / r.cutoff);
  return r;
}

}  // namespace torsim::engine
