/// \file
/// Craig–Bampton reduction of FE shafts (craig_bampton.hpp, docs/time-domain.md "Reduced FE
/// shafts").

#include "engine/analysis/time/craig_bampton.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "models/core/errors.hpp"

namespace torsim::engine {

using models::Model;

namespace {

/// One shaft's reduction: its inner nodes between the end dofs a, b, the constraint modes Ψ, the
/// kept fixed-interface modes Φ (ω) and the residual-flexibility recovery R_a, R_v.
struct Part {
  int shaft = 0;
  std::vector<int> inner;  // model dofs, node order
  int a = -1, b = -1;      // end dofs (b −1: ground)
  Eigen::MatrixXd psi, phi, ra, rv;
  Eigen::VectorXd omega;  // kept
  double first_omitted = 0;
};

/// Shaft s's inner nodes and ends, or nullopt when it cannot be reduced (lumped, without inertia,
/// nonlinear, an inner node shared with another station or without inertia, no inner node).
std::optional<Part> shaft_part(const Model& m, std::size_t s, const std::vector<int>& stations_on,
                               const std::vector<bool>& massless) {
  const models::ShaftData& sh = m.shafts[s];
  if (sh.element_count < 2 || sh.inertia <= 0 || sh.backlash > 0 || sh.characteristic) {
    return std::nullopt;
  }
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
  if (!ok || p.inner.empty() || p.a == p.b) return std::nullopt;
  return p;
}

/// Ψ, Φ, ω and R_a, R_v of part p (modes up to `cutoff` kept); false when the shaft stays full
/// (coupled to more than its ends, singular K_II, damping not stiffness-proportional). `local`
/// (model dof → inner index, −1 elsewhere) is scratch, left all −1.
bool reduce_part(Part& p, const Eigen::SparseMatrix<double>& mass,
                 const Eigen::SparseMatrix<double>& damping,
                 const Eigen::SparseMatrix<double>& stiffness, double cutoff,
                 std::vector<int>& local) {
  bool ok = true;
  const auto ni = static_cast<Eigen::Index>(p.inner.size());
  for (Eigen::Index i = 0; i < ni; ++i)
    local[static_cast<std::size_t>(p.inner[static_cast<std::size_t>(i)])] = static_cast<int>(i);
  const Eigen::Index nb = p.b >= 0 ? 2 : 1;
  // Dense blocks of the inner nodes (ii) and their couplings to the ends (ib).
  Eigen::MatrixXd kii = Eigen::MatrixXd::Zero(ni, ni), mii = kii, cii = kii;
  Eigen::MatrixXd kib = Eigen::MatrixXd::Zero(ni, nb), mib = kib, cib = kib;
  for (const auto& [a, ii, ib] : {std::tuple{&stiffness, &kii, &kib}, std::tuple{&mass, &mii, &mib},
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
  if (!ok) return false;
  const Eigen::LLT<Eigen::MatrixXd> kii_llt(kii);
  if (kii_llt.info() != Eigen::Success) return false;
  p.psi = -kii_llt.solve(kib);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kii, mii);
  if (eig.info() != Eigen::Success) return false;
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
  return ok;
}

/// The reduction of the parts: coordinates (kept model dofs, then every part's modes), T, R_a,
/// R_v and the reported shafts.
CbReduction assemble(const Model& m, const std::vector<Part>& parts) {
  const int n = m.dof_count;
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

std::optional<CbReduction> craig_bampton(const Model& m, const Eigen::SparseMatrix<double>& mass,
                                         const Eigen::SparseMatrix<double>& damping,
                                         const Eigen::SparseMatrix<double>& stiffness,
                                         double cutoff) {
  const int n = m.dof_count;
  std::vector<int> stations_on(static_cast<std::size_t>(n), 0);
  for (const models::Station& st : m.stations) ++stations_on[static_cast<std::size_t>(st.dof)];
  std::vector<bool> massless(static_cast<std::size_t>(n), false);
  for (int d : m.massless_dofs) massless[static_cast<std::size_t>(d)] = true;
  std::vector<Part> parts;
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    std::optional<Part> p = shaft_part(m, s, stations_on, massless);
    if (p && reduce_part(*p, mass, damping, stiffness, cutoff, local)) {
      parts.push_back(std::move(*p));
    }
  }
  if (parts.empty()) return std::nullopt;
  return assemble(m, parts);
}

std::optional<CbReducedMatrices> reduce_matrices(const CbReduction& cb, const Model& model,
                                                 const Eigen::SparseMatrix<double>& mass,
                                                 const Eigen::SparseMatrix<double>& damping,
                                                 const Eigen::SparseMatrix<double>& stiffness) {
  // Coordinate of model dof d (a disc's: never condensed).
  auto coordinate = [&cb](int d) {
    const int c = cb.index[static_cast<std::size_t>(d)];
    TORSIM_ASSERT(c >= 0);
    return c;
  };
  const Eigen::SparseMatrix<double>& t = cb.transform;
  const Eigen::SparseMatrix<double> tt = t.transpose();
  Eigen::SparseMatrix<double> mr = tt * mass * t, cr = tt * damping * t, kr = tt * stiffness * t;
  const int nr = static_cast<int>(t.cols());
  // Forest of the kept coordinates (their couplings), modes attached to the shaft's ends.
  std::vector<std::pair<int, int>> edges;
  for (const Eigen::SparseMatrix<double>* a : {&mr, &cr, &kr}) {
    for (int col = 0; col < cb.kept; ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
        if (it.row() < col && it.value() != 0) edges.emplace_back(static_cast<int>(it.row()), col);
      }
    }
  }
  std::vector<models::TreeStructure::Attached> leaves;
  for (std::size_t i = 0; i < cb.modal.size(); ++i) {
    const CbReduction::Modal& mo = cb.modal[i];
    leaves.push_back(
        {cb.kept + static_cast<int>(i), coordinate(mo.a), mo.b >= 0 ? coordinate(mo.b) : -1});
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
  if (!ok) return std::nullopt;
  return CbReducedMatrices{std::move(*reduced), std::move(mr), std::move(cr), std::move(kr)};
}

}  // namespace torsim::engine
