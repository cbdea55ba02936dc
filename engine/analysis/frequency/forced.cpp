#include "engine/analysis/frequency/forced.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <tuple>

#include <fmt/format.h>
#include <Eigen/LU>
#include <Eigen/SparseLU>

#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/modes/damping_representation.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/model_tree.hpp"
#include "models/numerics/simd.hpp"
#include "models/numerics/tree_solver.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

using models::Model;
using Complex = std::complex<double>;

namespace {

/// Below this many speeds per thread, starting a thread costs more than it saves.
constexpr Eigen::Index kMinSpeedsPerThread = 32;
/// Speeds handed to a scan thread at a time (compute_forced).
constexpr Eigen::Index kSpeedBlock = 8;
/// Shafts of many elements: every kPivotStride-th element is sampled, the others are bounded
/// from these (compute_forced, scan loop).
constexpr std::size_t kPivotStride = 8;

/// Solves (K + iH + iωC − ω²M) x = b for many ω at once on a tree (TreeStructure): lane l of
/// every array is the system at ω_l, so the same LDLᵀ recursion as models::TreeLdl (leaves
/// first, d_p −= e_v²/d_v and b_p −= (e_v/d_v)·b_v; then x_v = (b_v − e_v·x_p)/d_v) runs
/// element-wise over the lanes, in real arithmetic on split real and imaginary parts (no
/// complex NaN recovery in every product; the caller checks the result is finite).
/// coef: 8 × n, per coordinate (k, m, h, c) of the diagonal then of the coupling to the
/// parent. b_re, b_im: lanes × n (column v = coordinate v), overwritten by x. work: 6·n·lanes.
/// singular[l] = 1 when a pivot of lane l is zero to working precision, |d_v| ≤
/// n·ε·max(max|a_ij|, max_v(|k_v| + ω²|m_v|)) (as TreeLdl::singular()); the lane's
/// result is then meaningless. lanes ≤ kMaxLanes.
constexpr int kMaxLanes = 64;
TORSIM_CLONES void tree_solve_lanes(int n, const int* __restrict order,
                                    const int* __restrict parent, const double* __restrict coef,
                                    const double* __restrict omega, int lanes,
                                    double* __restrict b_re, double* __restrict b_im,
                                    double* __restrict work, double* __restrict singular) {
  const auto at = [lanes](int v) { return static_cast<std::ptrdiff_t>(v) * lanes; };
  double* dr = work;
  double* di = dr + at(n);
  double* er = di + at(n);
  double* ei = er + at(n);
  double* ir = ei + at(n);  // 1/d_v
  double* ii = ir + at(n);
  double scale[kMaxLanes];  // max_v |k_v| + ω²|m_v|
  double size2[kMaxLanes];  // max |a_ij|²
  for (int l = 0; l < lanes; ++l) {
    scale[l] = 0.0;
    size2[l] = 0.0;
  }
  for (int v = 0; v < n; ++v) {
    const double* c = coef + 8 * static_cast<std::ptrdiff_t>(v);
    double* pdr = dr + at(v);
    double* pdi = di + at(v);
    double* per = er + at(v);
    double* pei = ei + at(v);
    for (int l = 0; l < lanes; ++l) {
      const double w = omega[l];
      const double w2 = w * w;
      pdr[l] = c[0] - w2 * c[1];
      pdi[l] = c[2] + w * c[3];
      per[l] = c[4] - w2 * c[5];
      pei[l] = c[6] + w * c[7];
      const double s = std::abs(c[0]) + w2 * std::abs(c[1]);
      scale[l] = scale[l] < s ? s : scale[l];
      const double a = pdr[l] * pdr[l] + pdi[l] * pdi[l];
      const double e = per[l] * per[l] + pei[l] * pei[l];
      const double m = a < e ? e : a;
      size2[l] = size2[l] < m ? m : size2[l];
    }
  }
  const double rounding = static_cast<double>(n) * std::numeric_limits<double>::epsilon();
  double threshold[kMaxLanes];  // on |d|²
  for (int l = 0; l < lanes; ++l) {
    const double size = std::sqrt(size2[l]);
    const double negligible = rounding * (size < scale[l] ? scale[l] : size);
    threshold[l] = negligible * negligible;
    singular[l] = 0.0;
  }
  for (int i = 0; i < n; ++i) {
    const int v = order[i];
    const int p = parent[v];
    double* pdr = dr + at(v);
    double* pdi = di + at(v);
    double* pir = ir + at(v);
    double* pii = ii + at(v);
    for (int l = 0; l < lanes; ++l) {
      const double d2 = pdr[l] * pdr[l] + pdi[l] * pdi[l];
      singular[l] = d2 <= threshold[l] ? 1.0 : singular[l];
      const double inv = 1.0 / d2;  // 1/d = conj(d)/|d|²
      pir[l] = pdr[l] * inv;
      pii[l] = -pdi[l] * inv;
    }
    if (p < 0) continue;
    const double* per = er + at(v);
    const double* pei = ei + at(v);
    double* qdr = dr + at(p);
    double* qdi = di + at(p);
    const double* xr = b_re + at(v);
    const double* xi = b_im + at(v);
    double* yr = b_re + at(p);
    double* yi = b_im + at(p);
    for (int l = 0; l < lanes; ++l) {
      const double mr = per[l] * pir[l] - pei[l] * pii[l];  // l_v = e_v/d_v
      const double mi = per[l] * pii[l] + pei[l] * pir[l];
      qdr[l] -= per[l] * mr - pei[l] * mi;
      qdi[l] -= per[l] * mi + pei[l] * mr;
      yr[l] -= mr * xr[l] - mi * xi[l];
      yi[l] -= mr * xi[l] + mi * xr[l];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    const int v = order[i];
    const int p = parent[v];
    double* xr = b_re + at(v);
    double* xi = b_im + at(v);
    const double* pir = ir + at(v);
    const double* pii = ii + at(v);
    if (p >= 0) {
      const double* per = er + at(v);
      const double* pei = ei + at(v);
      const double* yr = b_re + at(p);
      const double* yi = b_im + at(p);
      for (int l = 0; l < lanes; ++l) {
        xr[l] -= per[l] * yr[l] - pei[l] * yi[l];
        xi[l] -= per[l] * yi[l] + pei[l] * yr[l];
      }
    }
    for (int l = 0; l < lanes; ++l) {
      const double r = xr[l];
      xr[l] = r * pir[l] - xi[l] * pii[l];
      xi[l] = r * pii[l] + xi[l] * pir[l];
    }
  }
}

}  // namespace

bool reports_transmitted_torque(const Model& model, std::size_t shaft) {
  const models::ShaftData& sd = model.shafts[shaft];
  if (sd.element_count != 1) return false;
  const models::Element& el = model.elements[static_cast<std::size_t>(sd.first_element)];
  return (el.c > 0 || el.eta > 0) && (el.k == 0 || model.limits.couplings.count(sd.id) > 0);
}

namespace {

/// Solves Z(ω) Θ = F for the reduced model, with the fastest method the structure allows.
class DynamicSolver {
 public:
  explicit DynamicSolver(const Model& model) : model_(model) {
    if (model.has_modal_damping() && model.dof_count > kDenseEigenLimit) {
      // Large models: modal damping of the lowest kLargeModelModes modes as a low-rank term,
      // C_modal = V Vᵀ with V = MΦ diag(2ζω)^{1/2} (n × r), solved by the Sherman-Morrison-
      // Woodbury identity around the tree factorization: O(n·r) per solve, never n × n.
      tree_ = models::tree_structure(model, models::TreePattern::kDamped);
      if (!tree_) {
        throw NumericalError(fmt::format(
            "forced: {} coordinates with modal damping exceed the dense solver's limit of {} "
            "and the model is not a tree (a closed loop of shafts)",
            model.dof_count, kDenseEigenLimit));
      }
      const ModalBasis basis = compute_lowest_modal_basis(model, kLargeModelModes);
      std::vector<Eigen::Index> elastic;
      for (Eigen::Index i = model.rigid_body_modes; i < basis.omega_squared.size(); ++i)
        if (basis.omega_squared[i] > 0) elastic.push_back(i);
      low_rank_.resize(model.dof_count, static_cast<Eigen::Index>(elastic.size()));
      for (std::size_t c = 0; c < elastic.size(); ++c) {
        const double w = std::sqrt(basis.omega_squared[elastic[c]]);
        low_rank_.col(static_cast<Eigen::Index>(c)) =
            std::sqrt(2.0 * model.modal_damping_ratio(c) * w) *
            (model.mass * basis.vectors.col(elastic[c]));
      }
      init_tree(model);
      return;
    }
    if (model.has_modal_damping()) {
      modal_ = compute_modal_damping_matrix(model, compute_modal_basis(model));
      k_ = Eigen::MatrixXd(model.stiffness);
      h_ = Eigen::MatrixXd(model.hysteretic);
      c_ = Eigen::MatrixXd(model.damping) + *modal_;
      m_ = Eigen::MatrixXd(model.mass);
      return;
    }
    tree_ = models::tree_structure(model, models::TreePattern::kDamped);
    if (tree_) {
      init_tree(model);
    } else {
      pattern_ = Eigen::SparseMatrix<Complex>(
          model.stiffness.cast<Complex>() + model.mass.cast<Complex>() +
          model.damping.cast<Complex>() + model.hysteretic.cast<Complex>());
      sparse_.analyzePattern(pattern_);
    }
  }

  void init_tree(const Model& model) {
    ldl_ = std::make_unique<models::TreeLdl<Complex>>(*tree_);
    kd_ = tree_->diagonal(model.stiffness);
    hd_ = tree_->diagonal(model.hysteretic);
    cd_ = tree_->diagonal(model.damping);
    md_ = tree_->diagonal(model.mass);
    ke_ = tree_->to_parent(model.stiffness);
    he_ = tree_->to_parent(model.hysteretic);
    ce_ = tree_->to_parent(model.damping);
    me_ = tree_->to_parent(model.mass);
    diag_.resize(model.dof_count);
    off_.resize(model.dof_count);
    // solve_orders(): per coordinate k, m, h, c on the diagonal and to the parent, and the
    // parent index (the kernel's layout).
    const Eigen::Index n = model.dof_count;
    coefficients_.resize(8, n);
    coefficients_ << kd_.transpose(), md_.transpose(), hd_.transpose(), cd_.transpose(),
        ke_.transpose(), me_.transpose(), he_.transpose(), ce_.transpose();
    parent_.resize(static_cast<std::size_t>(n));
    for (int v = 0; v < static_cast<int>(n); ++v)
      parent_[static_cast<std::size_t>(v)] = tree_->parent(v);
  }

  /// Solves in place; returns false when Z(ω) is singular.
  bool solve(double omega, Eigen::VectorXcd& rhs) {
    const Complex i(0.0, 1.0);
    if (modal_) {
      const Eigen::MatrixXcd z = k_.cast<Complex>() + i * h_.cast<Complex>() +
                                 (i * omega) * c_.cast<Complex>() -
                                 Complex(omega * omega) * m_.cast<Complex>();
      const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(z);
      rhs = lu.solve(rhs).eval();
      return rhs.allFinite();
    }
    if (tree_) {
      const double w2 = omega * omega;
      double scale = 0;  // of k and ω²m before k − ω²m cancels (near a resonance)
      for (Eigen::Index v = 0; v < diag_.size(); ++v) {
        diag_[v] = Complex(kd_[v] - w2 * md_[v], hd_[v] + omega * cd_[v]);
        off_[v] = Complex(ke_[v] - w2 * me_[v], he_[v] + omega * ce_[v]);
        scale = std::max(scale, std::abs(kd_[v]) + w2 * std::abs(md_[v]));
      }
      ldl_->factor(diag_, off_, scale);
      if (ldl_->singular()) return false;  // zero to working precision
      ldl_->solve(rhs);
      if (low_rank_.cols() > 0) {
        // (Z₀ + iω V Vᵀ)⁻¹F = y − Y·S⁻¹·(iω Vᵀy), y = Z₀⁻¹F, Y = Z₀⁻¹V, S = I + iω VᵀY
        // (Sherman-Morrison-Woodbury; S is r × r, solved by LU, no inverse formed).
        const Eigen::Index r = low_rank_.cols();
        y_.resize(low_rank_.rows(), r);
        for (Eigen::Index c = 0; c < r; ++c) {
          column_ = low_rank_.col(c).cast<Complex>();
          ldl_->solve(column_);
          y_.col(c) = column_;
        }
        const Complex iw(0.0, omega);
        capacitance_ = iw * (low_rank_.transpose().cast<Complex>() * y_);
        capacitance_.diagonal().array() += 1.0;
        const Eigen::VectorXcd t = iw * (low_rank_.transpose().cast<Complex>() * rhs);
        rhs -= y_ * Eigen::PartialPivLU<Eigen::MatrixXcd>(capacitance_).solve(t);
      }
      return rhs.allFinite();
    }
    Eigen::SparseMatrix<Complex> z = model_.stiffness.cast<Complex>() +
                                     i * model_.hysteretic.cast<Complex>() +
                                     (i * omega) * model_.damping.cast<Complex>() -
                                     Complex(omega * omega) * model_.mass.cast<Complex>();
    z.makeCompressed();
    sparse_.factorize(z);
    if (sparse_.info() != Eigen::Success) return false;
    rhs = sparse_.solve(rhs).eval();
    return rhs.allFinite();
  }

  /// True when solve_orders() applies (a tree without the large-model modal term).
  bool batched() const { return tree_.has_value() && low_rank_.cols() == 0; }

  /// All orders of one speed at once (batched()): row k of (re, im), lanes × dof (column-major,
  /// so one coordinate's lanes are contiguous), holds the right-hand side at ω = omegas[k]
  /// and receives the solution. Returns the first k whose
  /// matrix is singular to working precision, or −1.
  Eigen::Index solve_orders(const Eigen::VectorXd& omegas, Eigen::MatrixXd& re,
                            Eigen::MatrixXd& im) {
    const Eigen::Index lanes = omegas.size();
    const Eigen::Index n = kd_.size();
    TORSIM_ASSERT(re.rows() == lanes && im.rows() == lanes && re.cols() == n && im.cols() == n);
    work_.resize(6 * n * std::min<Eigen::Index>(lanes, kMaxLanes));
    singular_.resize(lanes);
    chunk_re_.resize(n * kMaxLanes);
    chunk_im_.resize(n * kMaxLanes);
    for (Eigen::Index first = 0; first < lanes; first += kMaxLanes) {
      const Eigen::Index count = std::min<Eigen::Index>(kMaxLanes, lanes - first);
      double* br = re.data();
      double* bi = im.data();
      if (count != lanes) {  // a block of lanes: gather it contiguous per coordinate
        for (Eigen::Index v = 0; v < n; ++v) {
          for (Eigen::Index l = 0; l < count; ++l) {
            chunk_re_[v * count + l] = re(first + l, v);
            chunk_im_[v * count + l] = im(first + l, v);
          }
        }
        br = chunk_re_.data();
        bi = chunk_im_.data();
      }
      tree_solve_lanes(static_cast<int>(n), tree_->order().data(), parent_.data(),
                       coefficients_.data(), omegas.data() + first, static_cast<int>(count), br, bi,
                       work_.data(), singular_.data() + first);
      if (count != lanes) {
        for (Eigen::Index v = 0; v < n; ++v) {
          for (Eigen::Index l = 0; l < count; ++l) {
            re(first + l, v) = chunk_re_[v * count + l];
            im(first + l, v) = chunk_im_[v * count + l];
          }
        }
      }
    }
    for (Eigen::Index k = 0; k < lanes; ++k) {
      if (singular_[k] != 0.0) return k;
    }
    return -1;
  }

  /// ½·ω²·Θᴴ C_modal Θ: power dissipated by the modal damping [W].
  double modal_power(double omega, const Eigen::VectorXcd& theta) const {
    if (low_rank_.cols() > 0)
      return 0.5 * omega * omega * (low_rank_.transpose().cast<Complex>() * theta).squaredNorm();
    if (!modal_) return 0.0;
    return 0.5 * omega * omega * (theta.adjoint() * (*modal_) * theta)(0, 0).real();
  }

 private:
  const Model& model_;
  std::optional<Eigen::MatrixXd> modal_;
  Eigen::MatrixXd k_, h_, c_, m_;
  std::optional<models::TreeStructure> tree_;
  std::unique_ptr<models::TreeLdl<Complex>> ldl_;
  Eigen::VectorXd kd_, hd_, cd_, md_, ke_, he_, ce_, me_;
  Eigen::VectorXcd diag_, off_;
  Eigen::MatrixXd coefficients_;  // solve_orders(): 8 × n (tree_solve_lanes)
  std::vector<int> parent_;
  Eigen::VectorXd work_, singular_, chunk_re_, chunk_im_;
  Eigen::MatrixXd low_rank_;  // V (n × r) of the large-model modal damping V Vᵀ
  Eigen::MatrixXcd y_, capacitance_;
  Eigen::VectorXcd column_;
  Eigen::SparseMatrix<Complex> pattern_;
  Eigen::SparseLU<Eigen::SparseMatrix<Complex>> sparse_;
};

}  // namespace

ForcedResult compute_forced(const Model& model, const ForcedOptions& options,
                            const LoadFunction& loads) {
  TORSIM_ASSERT(!options.orders.empty());
  const auto ns = static_cast<Eigen::Index>(model.stations.size());
  const auto ne = static_cast<Eigen::Index>(model.elements.size());
  const auto nd = static_cast<Eigen::Index>(model.discs.size());
  const auto no = static_cast<Eigen::Index>(options.orders.size());
  const auto nv = static_cast<Eigen::Index>(options.speeds.size());

  ForcedResult r;
  r.speeds = options.speeds;
  r.orders = options.orders;
  r.revolutions_per_cycle = options.revolutions_per_cycle;
  const Synthesis synthesis(options.orders, options.revolutions_per_cycle);
  r.periodic = synthesis.is_periodic();

  // Stress factor per element: max 1/W_p over the sections it spans (models/section_stress.hpp).
  const std::vector<double> inverse_modulus = element_stress_factors(model);

  // The elements of each shaft, FE shafts of several sections one group per section: a group's
  // result is the largest of its elements' (a shaft's the largest of its groups', a section's
  // torque that of its group), so an element that provably cannot be its group's largest one
  // (an upper bound, Σ|T̂_q| or from its samples, below a value already found) is not refined,
  // nor even sampled (scan loop).
  std::vector<std::vector<Eigen::Index>> shaft_elements;
  {
    std::vector<std::vector<int>> group(model.shafts.size());
    for (Eigen::Index e = 0; e < ne; ++e) {
      const models::Element& el = model.elements[static_cast<std::size_t>(e)];
      std::vector<int>& g = group[static_cast<std::size_t>(el.shaft)];
      const auto key = static_cast<std::size_t>(std::max(0, el.section));
      if (g.size() <= key) g.resize(key + 1, -1);
      if (g[key] < 0) {
        g[key] = static_cast<int>(shaft_elements.size());
        shaft_elements.emplace_back();
      }
      shaft_elements[static_cast<std::size_t>(g[key])].push_back(e);
    }
  }

  // The lumped shafts whose transmitted torque differs from the elastic one and is what a limit
  // or a reader means (ShaftResponse::transmitted_torque): damped couplings with coupling limits,
  // and viscous dampers and couplings (stiffness 0, whose elastic torque is 0). Their element.
  std::vector<Eigen::Index> damped;
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    if (reports_transmitted_torque(model, s)) damped.push_back(model.shafts[s].first_element);
  }
  const auto n_damped = static_cast<Eigen::Index>(damped.size());

  r.shafts.resize(model.shafts.size());
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    ShaftResponse& s = r.shafts[i];
    s.vibratory_torque.setZero(nv);
    s.amplitude_sum.setZero(nv);
    if (model.shafts[i].has_geometry()) {
      s.stress.setZero(nv);
      s.section_torque.setZero(nv, static_cast<Eigen::Index>(model.shafts[i].sections.size()));
    }
    s.dissipated_power.setZero(nv);
    if (options.keep_orders) {
      s.order_torque.setZero(nv, no);
      s.order_power.setZero(nv, no);
    }
    if (options.keep_phasors) s.order_phasor.setZero(nv, no);
  }
  for (Eigen::Index e : damped) {
    ShaftResponse& s =
        r.shafts[static_cast<std::size_t>(model.elements[static_cast<std::size_t>(e)].shaft)];
    s.transmitted_torque.setZero(nv);
    if (options.keep_orders) s.transmitted_order_torque.setZero(nv, no);
  }
  r.discs.resize(model.discs.size());
  for (DiscResponse& d : r.discs) {
    d.amplitude.setZero(nv);
    d.cyclic_irregularity.setZero(nv);
    d.dissipated_power.setZero(nv);
    if (options.keep_orders) d.order_amplitude.setZero(nv, no);
  }
  const auto ng = static_cast<Eigen::Index>(model.gears.size());
  r.gears.resize(model.gears.size());
  for (GearResponse& g : r.gears) {
    g.vibratory_torque.setZero(nv);
    if (options.keep_orders) g.order_torque.setZero(nv, no);
  }
  // Per gear, the wheels on its "from" side (reached without crossing this mesh) with their
  // speed factors relative to the "from" wheel; per wheel, its elements.
  std::vector<std::vector<std::pair<int, double>>> mesh_side(model.gears.size());
  std::vector<int> wheels;
  for (const models::GearData& g : model.gears) {
    for (int w : {g.from, g.to})
      if (std::find(wheels.begin(), wheels.end(), w) == wheels.end()) wheels.push_back(w);
  }
  // The elements with an end on a wheel, and which ends (fixed: found once, not per order).
  struct WheelElement {
    const models::Element* element;
    bool at_a, at_b;
  };
  std::vector<WheelElement> wheel_elements;
  const auto is_wheel = [&](int station) {
    return std::find(wheels.begin(), wheels.end(), station) != wheels.end();
  };
  for (const models::Element& el : model.elements) {
    const bool at_a = is_wheel(el.a);
    const bool at_b = el.b != models::kGround && is_wheel(el.b);
    if (at_a || at_b) wheel_elements.push_back({&el, at_a, at_b});
  }
  for (std::size_t gi = 0; gi < model.gears.size(); ++gi) {
    const int from = model.gears[gi].from;
    std::vector<int> side = {from};
    for (std::size_t i = 0; i < side.size(); ++i) {
      for (std::size_t o = 0; o < model.gears.size(); ++o) {
        if (o == gi) continue;
        const models::GearData& g = model.gears[o];
        const int next = g.from == side[i] ? g.to : (g.to == side[i] ? g.from : -1);
        if (next >= 0 && std::find(side.begin(), side.end(), next) == side.end())
          side.push_back(next);
      }
    }
    const double f_from = model.stations[static_cast<std::size_t>(from)].speed_factor;
    for (int w : side) {
      mesh_side[gi].emplace_back(w,
                                 model.stations[static_cast<std::size_t>(w)].speed_factor / f_from);
    }
  }
  r.input_power.setZero(nv, no);
  r.dissipated_power.setZero(nv, no);

  // Speeds are independent: blocks of kSpeedBlock speeds are handed out in increasing order to
  // `threads` workers as they become free (so a core shared with other work slows only its own
  // blocks), each with its own solver and synthesis scratch, writing only its own speeds'
  // entries of r. The result does not depend on the number of threads; an error is the one at
  // the lowest speed (every block below it was handed out earlier and ran, or failed lower).
  // `next` gives the next block [first, last) (empty when none is left); `current` is the speed
  // being computed, for the error.
  auto scan = [&](const auto& next, Eigen::Index& current) {
    const Synthesis local_synthesis = synthesis;  // its scratch buffers are per thread
    DynamicSolver solver(model);
    Eigen::MatrixXcd torque(ns, no);
    Eigen::VectorXcd rhs(model.dof_count);
    Eigen::VectorXd omegas(no), half_omega(no), half_omega2(no), order_dissipation(no);
    Eigen::VectorXd amplitude_sum(ne);
    const Eigen::VectorXd ground = Eigen::VectorXd::Zero(2 * no);  // θ̂ of the ground
    Eigen::MatrixXd lanes_re(no, model.dof_count), lanes_im(no, model.dof_count);
    // Every amplitude is split into [Re; Im] over the orders (a column of 2·no): the station
    // angles θ̂ (`stacked`) and the synthesised signals (`signals`: disc angles, disc speeds,
    // mesh torques, element torques, in that order, so that the first three, which are always
    // sampled, are contiguous). The loops over orders are then real and contiguous.
    const Eigen::Index kAngle = 0, kSpeed = nd, kMesh = 2 * nd, kElement = 2 * nd + ng;
    const Eigen::Index n_signals = kElement + ne;
    Eigen::MatrixXd stacked(2 * no, ns);
    Eigen::MatrixXd signals(2 * no, n_signals);
    Eigen::VectorXcd wheel_torque(nd);
    Eigen::VectorXd half_range(n_signals);
    // The element torques that are not differences of disc angles (FE shaft elements) are
    // sampled directly from `direct`, a copy of the wanted ones.
    Eigen::MatrixXd direct(2 * no, ne);
    Eigen::MatrixXd samples, direct_samples;
    Eigen::MatrixXd element_samples(local_synthesis.samples(), ne);
    std::vector<Eigen::Index> wanted, direct_elements;
    Eigen::VectorXd upper_bound(ne);  // FE shafts: an upper bound of each element's half-range
    // [Re T̂; Im T̂] of the transmitted torques of `damped`, and their samples.
    Eigen::MatrixXd transmitted(2 * no, n_damped), transmitted_samples;
    const auto angle = [&](Eigen::Index s, Eigen::Index k) {
      return Complex(stacked(k, s), stacked(no + k, s));
    };
    for (auto [first, last] = next(); first < last; std::tie(first, last) = next()) {
      for (Eigen::Index v = first; v < last; ++v) {
        current = v;
        const double speed = options.speeds[static_cast<std::size_t>(v)];
        torque.setZero();
        loads(speed, torque);
        const auto singular = [&](Eigen::Index k) {
          const double omega = options.orders[static_cast<std::size_t>(k)] * speed;
          return NumericalError(fmt::format(
              "forced: the dynamic stiffness is singular at {:.6g} rpm, order {:g} ({:.6g} Hz): an "
              "undamped natural frequency (or, near 0 Hz, the rigid-body mode of a free line) lies "
              "exactly on this scan point; add damping or shift the speed grid",
              units::rad_per_s_to_rpm(speed), options.orders[static_cast<std::size_t>(k)],
              units::rad_per_s_to_hz(omega)));
        };
        for (Eigen::Index k = 0; k < no; ++k) {
          omegas[k] = options.orders[static_cast<std::size_t>(k)] * speed;
          half_omega[k] = 0.5 * omegas[k];
          half_omega2[k] = half_omega[k] * omegas[k];
        }
        if (solver.batched()) {
          // All orders in one pass over the tree (lanes = orders); generalized forces by virtual
          // work f_s·T_s, angles θ_s = f_s·q_dof.
          lanes_re.setZero();
          lanes_im.setZero();
          for (Eigen::Index s = 0; s < ns; ++s) {
            const models::Station& st = model.stations[static_cast<std::size_t>(s)];
            for (Eigen::Index k = 0; k < no; ++k) {
              lanes_re(k, st.dof) += st.dof_factor * torque(s, k).real();
              lanes_im(k, st.dof) += st.dof_factor * torque(s, k).imag();
            }
          }
          const Eigen::Index bad = solver.solve_orders(omegas, lanes_re, lanes_im);
          if (bad >= 0) throw singular(bad);
          // x·0 is 0 for every finite x and NaN otherwise: one vectorized sum finds a non-finite
          // result, and only then is the order looked for.
          if (!std::isfinite((lanes_re.array() * 0.0).sum() + (lanes_im.array() * 0.0).sum())) {
            for (Eigen::Index k = 0; k < no; ++k) {
              if (!lanes_re.row(k).allFinite() || !lanes_im.row(k).allFinite()) throw singular(k);
            }
          }
          for (Eigen::Index s = 0; s < ns; ++s) {
            const models::Station& st = model.stations[static_cast<std::size_t>(s)];
            stacked.col(s).head(no) = st.dof_factor * lanes_re.col(st.dof);
            stacked.col(s).tail(no) = st.dof_factor * lanes_im.col(st.dof);
          }
          r.dissipated_power.row(v).setZero();  // no modal damping on this path
        } else {
          for (Eigen::Index k = 0; k < no; ++k) {
            rhs.setZero();
            for (Eigen::Index s = 0; s < ns; ++s) {
              const models::Station& st = model.stations[static_cast<std::size_t>(s)];
              rhs[st.dof] += st.dof_factor * torque(s, k);
            }
            Eigen::VectorXcd& dofs = rhs;
            if (!solver.solve(omegas[k], dofs)) throw singular(k);
            for (Eigen::Index s = 0; s < ns; ++s) {
              const models::Station& st = model.stations[static_cast<std::size_t>(s)];
              const Complex theta = st.dof_factor * dofs[st.dof];
              stacked(k, s) = theta.real();
              stacked(no + k, s) = theta.imag();
            }
            r.dissipated_power(v, k) = solver.modal_power(omegas[k], dofs);
          }
        }
        // Mean power of T cos(ωt+α) on θ̇: ½·Re(T̂·conj(iωθ̂)) = ½ω·(Im T̂·Re θ̂ − Re T̂·Im θ̂),
        // summed over the stations.
        for (Eigen::Index k = 0; k < no; ++k) {
          double input = 0.0;
          for (Eigen::Index s = 0; s < ns; ++s)
            input += torque(s, k).imag() * stacked(k, s) - torque(s, k).real() * stacked(no + k, s);
          r.input_power(v, k) = half_omega[k] * input;
        }

        // Element torques k·(θ̂_a − θ̂_b), their Σ|T̂_q| and their dissipation ½ω(cω + ηk)|Δθ̂|².
        order_dissipation.setZero();
        for (Eigen::Index e = 0; e < ne; ++e) {
          const models::Element& el = model.elements[static_cast<std::size_t>(e)];
          ShaftResponse& shaft = r.shafts[static_cast<std::size_t>(el.shaft)];
          const double* a = stacked.col(el.a).data();
          const double* b = el.b == models::kGround ? ground.data() : stacked.col(el.b).data();
          double* out = signals.col(kElement + e).data();
          const double eta_k = el.eta * el.k;
          double power = 0.0;
          double sum = 0.0;
          for (Eigen::Index k = 0; k < no; ++k) {
            const double tr = a[k] - b[k];
            const double ti = a[no + k] - b[no + k];
            out[k] = el.k * tr;
            out[no + k] = el.k * ti;
            const double twist2 = tr * tr + ti * ti;
            sum += std::sqrt(twist2);
            const double p = (el.c * half_omega2[k] + eta_k * half_omega[k]) * twist2;
            power += p;
            order_dissipation[k] += p;
            if (options.keep_orders) shaft.order_power(v, k) += p;
          }
          amplitude_sum[e] = std::abs(el.k) * sum;
          shaft.dissipated_power[v] += power;
        }
        for (Eigen::Index k = 0; k < no; ++k) r.dissipated_power(v, k) += order_dissipation[k];
        // Disc angles as they are; speeds iωθ̂ = −ω·Im θ̂ + iω·Re θ̂; absolute dampers ½cω²|θ̂|².
        for (Eigen::Index d = 0; d < nd; ++d) {
          const double c = model.discs[static_cast<std::size_t>(d)].damping;
          const double* theta = stacked.col(d).data();
          double* angle_out = signals.col(kAngle + d).data();
          double* speed_out = signals.col(kSpeed + d).data();
          double power = 0.0;
          for (Eigen::Index k = 0; k < no; ++k) {
            angle_out[k] = theta[k];
            angle_out[no + k] = theta[no + k];
            speed_out[k] = -omegas[k] * theta[no + k];
            speed_out[no + k] = omegas[k] * theta[k];
            const double p =
                c * half_omega2[k] * (theta[k] * theta[k] + theta[no + k] * theta[no + k]);
            power += p;
            r.dissipated_power(v, k) += p;
          }
          r.discs[static_cast<std::size_t>(d)].dissipated_power[v] += power;
          if (options.keep_orders) {
            for (Eigen::Index k = 0; k < no; ++k)
              r.discs[static_cast<std::size_t>(d)].order_amplitude(v, k) =
                  std::sqrt(theta[k] * theta[k] + theta[no + k] * theta[no + k]);
          }
        }

        // Mesh torques (GearResponse): the residual M_w of every wheel's equilibrium, per order.
        for (Eigen::Index k = 0; k < no && ng > 0; ++k) {
          const double omega = omegas[k];
          const double w2 = omega * omega;
          for (int w : wheels) {
            const auto wi = static_cast<Eigen::Index>(w);
            const models::DiscData& disc = model.discs[static_cast<std::size_t>(w)];
            wheel_torque[wi] = -w2 * disc.inertia * angle(wi, k) +
                               Complex(0.0, omega * disc.damping) * angle(wi, k) - torque(wi, k);
          }
          for (const auto& [element, at_a, at_b] : wheel_elements) {
            const models::Element& el = *element;
            const Complex ta = angle(el.a, k);
            const Complex tb = el.b == models::kGround ? Complex(0.0) : angle(el.b, k);
            const Complex z(el.k, el.eta * el.k + omega * el.c);
            // Element forces on its ends (Tiwari eqs. 106, 108): −Z(θa − θb) + ω²m(2θa + θb) on a,
            // +Z(θa − θb) + ω²m(θa + 2θb) on b; M_w subtracts them.
            if (at_a) wheel_torque[el.a] -= -z * (ta - tb) + w2 * el.m * (2.0 * ta + tb);
            if (at_b) wheel_torque[el.b] -= z * (ta - tb) + w2 * el.m * (ta + 2.0 * tb);
          }
          for (Eigen::Index gi = 0; gi < ng; ++gi) {
            Complex t = 0.0;
            for (const auto& [w, ratio] : mesh_side[static_cast<std::size_t>(gi)])
              t += ratio * wheel_torque[w];
            signals(k, kMesh + gi) = t.real();
            signals(no + k, kMesh + gi) = t.imag();
            if (options.keep_orders)
              r.gears[static_cast<std::size_t>(gi)].order_torque(v, k) = std::sqrt(std::norm(t));
          }
        }

        // Samples of the disc angles, disc speeds and mesh torques in one product. An element
        // between discs (or a disc and the ground) needs no samples of its own: its torque
        // k·(θ̂_a − θ̂_b) is linear in the angles, so its samples are k·(x_a − x_b) of theirs
        // (synthesis.hpp: sampling is linear). The elements of FE shafts are sampled directly,
        // and only those that can hold their shaft's largest value (below).
        local_synthesis.sample(signals.leftCols(kElement), samples);
        const auto element_signal = [&](Eigen::Index e) { return signals.col(kElement + e); };
        // Samples of the elements in `wanted` into element_samples.
        const auto sample_elements = [&]() {
          direct_elements.clear();
          for (Eigen::Index e : wanted) {
            const models::Element& el = model.elements[static_cast<std::size_t>(e)];
            const bool disc_b = el.b == models::kGround || el.b < nd;
            if (el.a < nd && disc_b) {
              if (el.b == models::kGround) {
                element_samples.col(e) = el.k * samples.col(kAngle + el.a);
              } else {
                element_samples.col(e) =
                    el.k * (samples.col(kAngle + el.a) - samples.col(kAngle + el.b));
              }
              continue;
            }
            direct.col(static_cast<Eigen::Index>(direct_elements.size())) = element_signal(e);
            direct_elements.push_back(e);
          }
          if (direct_elements.empty()) return;
          const auto count = static_cast<Eigen::Index>(direct_elements.size());
          local_synthesis.sample(direct.leftCols(count), direct_samples);
          for (Eigen::Index c = 0; c < count; ++c)
            element_samples.col(direct_elements[static_cast<std::size_t>(c)]) =
                direct_samples.col(c);
        };
        for (Eigen::Index c = 0; c < kElement; ++c)
          half_range[c] = local_synthesis.half_range(samples.col(c), signals.col(c));
        // Per shaft, only the elements that can hold its largest half-range or stress are sampled
        // and refined. The half-range never exceeds Σ_q|T̂_q| (amplitude_sum): the elements of
        // largest Σ|T̂| and Σ|T̂|/W_p are refined first; then the pivots are sampled (below), and
        // the other elements only when their bound from Σ|T̂| and the pivots reaches a refined
        // value. A sampled element's half-range lies in [lower_e, upper_e], and it is refined only
        // when upper_e (or upper_e/W_p) reaches a refined value. Every other element keeps a value
        // below a refined one (its lower bound, or 0 when not even sampled), which the maxima
        // below never pick.
        double* element_half_range = half_range.data() + kElement;
        for (const std::vector<Eigen::Index>& elements : shaft_elements) {
          if (elements.size() == 1) {
            const Eigen::Index e = elements.front();
            wanted.assign(1, e);
            sample_elements();
            element_half_range[e] =
                local_synthesis.half_range(element_samples.col(e), element_signal(e));
            continue;
          }
          Eigen::Index by_torque = elements.front(), by_stress = elements.front();
          for (Eigen::Index e : elements) {
            const auto ue = static_cast<std::size_t>(e);
            if (amplitude_sum[e] > amplitude_sum[by_torque]) by_torque = e;
            if (amplitude_sum[e] * inverse_modulus[ue] >
                amplitude_sum[by_stress] * inverse_modulus[static_cast<std::size_t>(by_stress)])
              by_stress = e;
          }
          wanted.assign(1, by_torque);
          if (by_stress != by_torque) wanted.push_back(by_stress);
          sample_elements();
          double top = 0.0, top_stress = 0.0;
          auto refine = [&](Eigen::Index e) {
            element_half_range[e] =
                local_synthesis.half_range(element_samples.col(e), element_signal(e));
            top = std::max(top, element_half_range[e]);
            top_stress = std::max(
                top_stress, element_half_range[e] * inverse_modulus[static_cast<std::size_t>(e)]);
          };
          refine(by_torque);
          if (by_stress != by_torque) refine(by_stress);
          const auto reaches = [&](Eigen::Index e, double upper) {
            const double w = inverse_modulus[static_cast<std::size_t>(e)];
            return upper >= top || (w > 0 && upper * w >= top_stress);
          };
          // Samples, bounds and, where they reach a refined value, refinement of `wanted`;
          // upper_bound[e] keeps the sampled upper bound.
          const auto bound_wanted = [&]() {
            sample_elements();
            for (Eigen::Index e : wanted) {
              const auto [lower, upper] =
                  local_synthesis.half_range_bounds(element_samples.col(e), element_signal(e));
              upper_bound[e] = upper;
              if (reaches(e, upper)) {
                refine(e);
              } else {
                element_half_range[e] = lower;
              }
            }
          };
          // Pivots: every kPivotStride-th element and the last are sampled. Any other element e
          // then has the bound HR(T_e) ≤ HR(T_p) + HR(T_e − T_p) ≤ upper_p + Σ_q|T̂_e − T̂_p| from
          // the pivots p on either side of it (the elements of a shaft carry nearly the same
          // torque, differing by the inertia torques of the nodes between them), and is sampled
          // only when that bound, or Σ|T̂_e|, reaches a refined value.
          const auto m = elements.size();
          wanted.clear();
          for (std::size_t i = 0; i < m; ++i) {
            const Eigen::Index e = elements[i];
            upper_bound[e] = amplitude_sum[e];
            if ((i % kPivotStride == 0 || i + 1 == m) && e != by_torque && e != by_stress)
              wanted.push_back(e);
          }
          upper_bound[by_torque] = element_half_range[by_torque];
          upper_bound[by_stress] = element_half_range[by_stress];
          bound_wanted();
          const auto distance = [&](Eigen::Index e, Eigen::Index p) {
            const double* x = signals.col(kElement + e).data();
            const double* y = signals.col(kElement + p).data();
            double d = 0.0;
            for (Eigen::Index k = 0; k < no; ++k) {
              const double dr = x[k] - y[k];
              const double di = x[no + k] - y[no + k];
              d += std::sqrt(dr * dr + di * di);
            }
            return d;
          };
          wanted.clear();
          for (std::size_t i = 0; i < m; ++i) {
            const Eigen::Index e = elements[i];
            if (i % kPivotStride == 0 || i + 1 == m || e == by_torque || e == by_stress) continue;
            const Eigen::Index left = elements[i / kPivotStride * kPivotStride];
            const Eigen::Index right =
                elements[std::min(m - 1, (i / kPivotStride + 1) * kPivotStride)];
            double upper = amplitude_sum[e];
            if (reaches(e, upper)) upper = std::min(upper, upper_bound[left] + distance(e, left));
            if (reaches(e, upper)) upper = std::min(upper, upper_bound[right] + distance(e, right));
            if (reaches(e, upper)) {
              wanted.push_back(e);
            } else {
              element_half_range[e] = 0.0;
            }
          }
          bound_wanted();
        }
        for (Eigen::Index gi = 0; gi < ng; ++gi)
          r.gears[static_cast<std::size_t>(gi)].vibratory_torque[v] = half_range[kMesh + gi];

        // Transmitted torques of the damped lumped shafts: (k(1 + iη) + iωc)·Δθ̂ per order
        // (ω = q·Ω in every branch: a gear changes the amplitude, not the frequency).
        if (n_damped > 0) {
          for (Eigen::Index j = 0; j < n_damped; ++j) {
            const Eigen::Index e = damped[static_cast<std::size_t>(j)];
            const models::Element& el = model.elements[static_cast<std::size_t>(e)];
            const double* a = stacked.col(el.a).data();
            const double* b = el.b == models::kGround ? ground.data() : stacked.col(el.b).data();
            double* out = transmitted.col(j).data();
            for (Eigen::Index k = 0; k < no; ++k) {
              const double tr = a[k] - b[k];
              const double ti = a[no + k] - b[no + k];
              const double loss = el.eta * el.k + omegas[k] * el.c;  // Im of the element's modulus
              out[k] = el.k * tr - loss * ti;
              out[no + k] = el.k * ti + loss * tr;
            }
          }
          local_synthesis.sample(transmitted, transmitted_samples);
          for (Eigen::Index j = 0; j < n_damped; ++j) {
            const Eigen::Index e = damped[static_cast<std::size_t>(j)];
            ShaftResponse& shaft = r.shafts[static_cast<std::size_t>(
                model.elements[static_cast<std::size_t>(e)].shaft)];
            shaft.transmitted_torque[v] =
                local_synthesis.half_range(transmitted_samples.col(j), transmitted.col(j));
            if (options.keep_orders) {
              const double* x = transmitted.col(j).data();
              for (Eigen::Index k = 0; k < no; ++k)
                shaft.transmitted_order_torque(v, k) =
                    std::sqrt(x[k] * x[k] + x[no + k] * x[no + k]);
            }
          }
        }

        for (Eigen::Index e = 0; e < ne; ++e) {
          const models::Element& el = model.elements[static_cast<std::size_t>(e)];
          ShaftResponse& shaft = r.shafts[static_cast<std::size_t>(el.shaft)];
          const double sum = amplitude_sum[e];
          if (element_half_range[e] >= shaft.vibratory_torque[v]) {
            shaft.vibratory_torque[v] = element_half_range[e];
            const double* x = signals.col(kElement + e).data();
            if (options.keep_orders) {
              for (Eigen::Index k = 0; k < no; ++k)
                shaft.order_torque(v, k) = std::sqrt(x[k] * x[k] + x[no + k] * x[no + k]);
            }
            if (options.keep_phasors) {
              for (Eigen::Index k = 0; k < no; ++k)
                shaft.order_phasor(v, k) = Complex(x[k], x[no + k]);
            }
          }
          shaft.amplitude_sum[v] = std::max(shaft.amplitude_sum[v], sum);
          if (shaft.stress.size() > 0) {
            shaft.stress[v] =
                std::max(shaft.stress[v],
                         element_half_range[e] * inverse_modulus[static_cast<std::size_t>(e)]);
            for (Eigen::Index c = 0; c < shaft.section_torque.cols(); ++c) {
              if (element_spans_section(model, static_cast<int>(e), static_cast<int>(c)))
                shaft.section_torque(v, c) =
                    std::max(shaft.section_torque(v, c), element_half_range[e]);
            }
          }
        }
        for (Eigen::Index d = 0; d < nd; ++d) {
          DiscResponse& disc = r.discs[static_cast<std::size_t>(d)];
          disc.amplitude[v] = half_range[kAngle + d];
          // δ = (ω_max − ω_min)/ω_mean with ω = |s|Ω + θ̇ in the disc's own sense.
          const double mean =
              std::abs(model.stations[static_cast<std::size_t>(d)].speed_factor) * speed;
          disc.cyclic_irregularity[v] = 2.0 * half_range[kSpeed + d] / mean;
        }
      }
    }
  };
  const int threads = static_cast<int>(std::clamp<Eigen::Index>(
      options.threads > 0 ? options.threads : std::thread::hardware_concurrency(), 1,
      std::max<Eigen::Index>(1, nv / kMinSpeedsPerThread)));
  if (threads == 1) {
    bool given = false;
    const auto all = [&] {
      const Eigen::Index last = given ? 0 : nv;
      given = true;
      return std::pair<Eigen::Index, Eigen::Index>(0, last);
    };
    Eigen::Index current = 0;
    scan(all, current);
    return r;
  }
  std::atomic<Eigen::Index> next_block{0};
  const auto block = [&] {
    const Eigen::Index first = std::min(nv, kSpeedBlock * next_block.fetch_add(1));
    return std::pair<Eigen::Index, Eigen::Index>(first, std::min(nv, first + kSpeedBlock));
  };
  // Per worker: the speed of its error (if any) and the error.
  std::vector<std::pair<Eigen::Index, std::exception_ptr>> errors(static_cast<std::size_t>(threads),
                                                                  {nv, nullptr});
  const auto worker = [&](int t) {
    Eigen::Index current = 0;
    try {
      scan(block, current);
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = {current, std::current_exception()};
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
    worker(0);  // the calling thread is worker 0
  }
  const auto lowest = std::min_element(
      errors.begin(), errors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (lowest->second) std::rethrow_exception(lowest->second);
  return r;
}

}  // namespace torsim::engine
