/// \file
/// Initial states of the shaft line system (shaft_line_system.hpp): the frequency-domain steady
/// state at the initial speed (harmonics and static twist, with the tolerance scales), and the
/// scenario's `initial` completed statically.

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>

#include "engine/analysis/time/shaft_line_system_impl.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

using Complex = std::complex<double>;
using models::Model;

namespace {

/// Floor of the absolute-tolerance scale, relative to the largest scale of the same kind
/// (angles or speeds), so that states with no steady-state motion still get a tolerance.
constexpr double kScaleFloor = 1e-3;

}  // namespace

void ShaftLineSystem::steady_state(std::vector<double>& y0, std::vector<double>& scale) const {
  const Impl& s = *impl_;
  const int n = s.n;
  const double omega = s.profile.initial_speed;
  y0.assign(static_cast<std::size_t>(2 * n), 0.0);
  std::vector<double> amp_q(static_cast<std::size_t>(n), 0.0),
      amp_v(static_cast<std::size_t>(n), 0.0);

  // Harmonic part: (K − ω²M + iωC) Θ̂ = F̂ per order; q(0) = Re ΣΘ̂, q̇(0) = Re Σ iωΘ̂.
  const std::vector<excitation::OrderLoad> loads =
      s.line->harmonic_loads(omega, s.options.max_engine_order);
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
        t.factor * t.sense * s.mean_scale(omega) * (t.misfire ? s.mean_misfire : s.mean_firing);
  }
  f[s.load_dof] += s.load_factor * s.load_torque(omega);
  const double shift = s.static_shift();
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
    s.multiply_mass(qs, mq);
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
  transient_initial_state(y0, scale);
}

void ShaftLineSystem::initial_state(std::vector<double>& y0, std::vector<double>& scale) const {
  const Impl& s = *impl_;
  const Model& m = s.model;
  y0.assign(static_cast<std::size_t>(2 * s.n), 0.0);
  scale.resize(static_cast<std::size_t>(2 * s.n));
  if (!m.initial) {
    transient_initial_state(y0, scale);
    return;
  }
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
  // After the mechanical state: an engaged clutch's extension starts at its shaft's twist.
  transient_initial_state(y0, scale);
}

}  // namespace torsim::engine
