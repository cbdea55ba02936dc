#pragma once
/// \file
/// Fill-in-free LDLᵀ of matrices with the coupling pattern of the shaft line.
///
/// A shaft line with branches at gears is a tree in reduced coordinates (gear groups are
/// single coordinates). Eliminating the coordinates leaves first, toward a root, creates no
/// fill-in: the factorization and the solve are O(n) for any chain or branched tree. The same
/// recursion on K − ω²M is the Riccati (dynamic-stiffness) form of Holzer's transfer-matrix
/// method, and its negative pivots count the natural frequencies below ω (Sylvester's law of
/// inertia; Wittrick-Williams). Used by the Holzer modes, the forced response (complex
/// dynamic stiffness) and the integrator's Newton matrix.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <type_traits>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace torsim::models {

/// Elimination tree of the reduced coordinates (a forest when parts are coupled by
/// damping only). Built once per model.
class TreeStructure {
 public:
  /// The forest of the off-diagonal pattern of the `n`×`n` matrices, rooted at `root` (then at
  /// the lowest unvisited coordinate of every further component). Returns nullopt, with
  /// `loop` set to two coordinates of a coupling that closes a loop, when the pattern is not
  /// a forest. A model's tree: models/model_tree.hpp.
  static std::optional<TreeStructure> from_matrices(
      int n, const std::vector<const Eigen::SparseMatrix<double>*>& matrices, int root,
      std::pair<int, int>* loop = nullptr);

  /// A forest of `n` coordinates from its undirected edges, rooted at `root` (then at the
  /// lowest unvisited coordinate of every further component), plus "attached" leaves: a
  /// coordinate v coupled to exactly two coordinates (parent p and second w) that are adjacent
  /// in the forest, and to nothing else. Eliminating v first adds fill only at (p, w), which is
  /// an edge already: the factorization stays fill-in free. This is the pattern of a
  /// Craig–Bampton reduced FE shaft (engine/analysis/time/craig_bampton.cpp): each fixed-interface
  /// mode couples to the shaft's two end coordinates (by mass), which the static part couples
  /// directly. Attached leaves with a single coupling (w = -1) are ordinary leaves. Returns nullopt
  /// when the edges are not a forest, an attached leaf appears in `edges`, or its two couplings are
  /// not adjacent.
  struct Attached {
    int node = 0, parent = 0, second = -1;
  };
  static std::optional<TreeStructure> from_graph(int n,
                                                 const std::vector<std::pair<int, int>>& edges,
                                                 int root, const std::vector<Attached>& attached);

  int size() const { return static_cast<int>(parent_.size()); }
  /// Coordinates in elimination order: every child before its parent; attached leaves
  /// (second() >= 0) first, at positions 0 .. attached_count() − 1.
  const std::vector<int>& order() const { return order_; }
  /// Parent coordinate, or -1 for a root.
  int parent(int v) const { return parent_[static_cast<std::size_t>(v)]; }
  /// Second coupling of an attached leaf, or -1.
  int second(int v) const { return second_.empty() ? -1 : second_[static_cast<std::size_t>(v)]; }
  /// The coordinate whose coupling to its parent is the edge (parent(v), second(v)).
  int second_edge(int v) const { return edge_[static_cast<std::size_t>(v)]; }
  /// Number of attached leaves with a second coupling (they lead order()).
  int attached_count() const { return attached_count_; }

  /// Diagonal of a reduced matrix, and each coordinate's coupling to its parent A(v, parent(v))
  /// (0 for roots).
  Eigen::VectorXd diagonal(const Eigen::SparseMatrix<double>& a) const;
  Eigen::VectorXd to_parent(const Eigen::SparseMatrix<double>& a) const;
  /// A(v, second(v)) (0 where there is no second coupling).
  Eigen::VectorXd to_second(const Eigen::SparseMatrix<double>& a) const;

 private:
  std::vector<int> order_;
  std::vector<int> parent_;
  std::vector<int> second_;  // empty: none
  std::vector<int> edge_;
  int attached_count_ = 0;
};

/// LDLᵀ (no pivoting, leaves first) of a symmetric (real) or complex-symmetric matrix
/// with tree pattern, given its diagonal d and couplings e to the parent. The factor keeps the
/// reciprocal pivots 1/d_v and the multipliers l_v = e_v/d_v, so that a solve is
/// multiplications only (the integrator solves its mass and Newton matrices at every step and
/// factorizes them rarely).
///
/// Two treatments of a pivot that vanishes:
///  - by default an exactly zero pivot is replaced by a tiny one (factor()), which keeps the
///    inertia count of K − λM consistent (Holzer) and flags the matrix (replaced_zero_pivot(),
///    singular()) for callers that must not solve with it;
///  - with pinning (pin_pivots_below(), for the static K q = f of a line that may be free or
///    hold parts by damping only: engine/assessment/assessment.cpp, MeanTorqueSolver) a pivot
///    within a given fraction of the matrix's largest diagonal entry is *pinned*: its coordinate is
///    held at 0 and its equation dropped. Eliminating leaves first, pivot d_v is the stiffness of v
///    with its subtree condensed and its parent held, so it vanishes exactly where v and its
///    subtree can move freely against the rest (the root of a free line: its rigid-body mode;
///    a part coupled by damping only, a forest component of its own: its root). Pinning such a
///    coordinate fixes that free motion; solve() then returns the particular solution with
///    x_v = 0, which satisfies A x = b whenever b does no work on the free motion (b orthogonal
///    to the null space) — the caller checks the residual when that is not known.
template <class Scalar>
class TreeLdl {
 public:
  explicit TreeLdl(const TreeStructure& tree)
      : tree_(&tree), pivot_(tree.size()), coupling_(tree.size()) {}

  /// Turns pinning on for the following factor() calls: a pivot with
  /// !(|d_v| > relative · max_u |A(u,u)|) (NaN included) is pinned, its coordinate held at 0.
  /// For a positive semi-definite A (a stiffness matrix) the largest diagonal entry is the
  /// largest entry. `relative` >= 0; 1e-9 suits a stiffness matrix (rounding leaves
  /// ~n·1e-16 of the stiffness where a free line's rigid-body mode cancels it).
  void pin_pivots_below(double relative) {
    pinning_ = true;
    pin_relative_ = relative;
  }

  /// Factorizes; a pivot that is exactly zero is replaced by kTiny times the size of the
  /// matrix (largest |entry|), a perturbation that leaves the inertia count consistent
  /// (with pinning: see pin_pivots_below(); no pivot is then replaced).
  /// Returns the number of negative pivots (real part; pinned pivots not counted), which for
  /// K − λM is the count of eigenvalues below λ.
  /// `scale` [same unit as the entries]: the size of the terms the entries were formed from
  /// (k and ω²m of k − ω²m) when it exceeds the entries' own, for singular().
  int factor(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& diagonal,
             const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_parent, double scale = 0.0) {
    return factor(diagonal, to_parent, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>(), scale);
  }
  /// The same with the couplings A(v, second(v)) of attached leaves (TreeStructure::from_graph;
  /// empty or zero where there are none).
  int factor(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& diagonal,
             const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_parent,
             const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_second, double scale) {
    return pinning_ ? factor_impl<true>(diagonal, to_parent, to_second, scale)
                    : factor_impl<false>(diagonal, to_parent, to_second, scale);
  }

  /// Solves A x = b in place (after factor()); with pinning, x_v = 0 at every pinned v.
  void solve(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& b) const {
    if (pinning_) {
      solve_impl<true>(b);
    } else {
      solve_impl<false>(b);
    }
  }

  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& pivots() const { return pivot_; }
  /// True when the last factor() met an exactly singular pivot (the matrix is singular).
  bool replaced_zero_pivot() const { return replaced_; }
  /// True when the last factor() met a pivot that is zero to working precision (an exact zero
  /// included): a solve would return rounding noise amplified beyond meaning. Pinned pivots
  /// do not count.
  bool singular() const { return singular_; }
  /// With pinning: whether the last factor() pinned coordinate v (false without pinning).
  bool pinned(int v) const { return pinning_ && pinned_[static_cast<std::size_t>(v)] != 0; }
  /// With pinning: the number of coordinates the last factor() pinned (0 without pinning).
  int pinned_count() const {
    return pinning_ ? static_cast<int>(std::count(pinned_.begin(), pinned_.end(), char{1})) : 0;
  }

 private:
  static constexpr double kTiny = 1e-14;
  const TreeStructure* tree_;
  bool pinning_ = false;
  double pin_relative_ = 0.0;
  bool replaced_ = false;
  bool singular_ = false;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> pivot_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> inverse_;     // 1/pivot: one division per pivot
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> multiplier_;  // L entry e_v/d_v: solves multiply only
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> coupling_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> second_coupling_;    // attached leaves only
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> second_multiplier_;  // attached leaves only
  std::vector<char> pinned_;                                    // with pinning only

  template <bool kPin>
  int factor_impl(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& diagonal,
                  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_parent,
                  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_second, double scale) {
    const TreeStructure& t = *tree_;
    pivot_ = diagonal;
    coupling_ = to_parent;
    inverse_.resize(pivot_.size());
    multiplier_.resize(pivot_.size());
    const int attached = t.attached_count();
    if (attached > 0) {
      second_coupling_ = to_second;
      second_multiplier_.resize(pivot_.size());
    }
    double size = 0.0;  // max |entry|, via |·|² (no hypot per entry)
    for (int v = 0; v < t.size(); ++v) {
      size = std::max({size, std::norm(diagonal[v]), std::norm(to_parent[v])});
      if (attached > 0) size = std::max(size, std::norm(to_second[v]));
    }
    size = std::sqrt(size);
    const Scalar tiny(kTiny * (size > 0 ? size : 1.0));
    // Singular to working precision: a pivot within rounding of zero, |d| <= n·ε·max|a_ij|
    // (the backward-error scale of an LDLᵀ without growth, Golub & Van Loan §3.3, §4.2), a_ij
    // measured before cancellation when `scale` is given.
    const double negligible = static_cast<double>(t.size()) *
                              std::numeric_limits<double>::epsilon() * std::max(size, scale);
    const double negligible2 = negligible * negligible;  // compared with |d|²: no hypot
    // With pinning, a pivot !(|d| > pin_limit) is pinned: v held at 0, its row and column
    // dropped (no update of the parent's pivot; in the solve nothing but x_v = 0).
    double pin_limit = 0.0;
    if (kPin) {
      pinned_.assign(static_cast<std::size_t>(t.size()), 0);
      double largest = 0.0;  // max |A(u,u)|
      for (int v = 0; v < t.size(); ++v) largest = std::max(largest, std::abs(diagonal[v]));
      pin_limit = pin_relative_ * largest;
    }
    replaced_ = false;
    singular_ = false;
    int negative = 0;
    const std::vector<int>& order = t.order();
    for (int i = 0; i < attached; ++i) {
      // An attached leaf v: eliminating it updates both pivots and the edge (p, w).
      const int v = order[static_cast<std::size_t>(i)];
      if (kPin && !(std::abs(pivot_[v]) > pin_limit)) {
        pinned_[static_cast<std::size_t>(v)] = 1;
        continue;
      }
      Scalar& d = pivot_[v];
      if (std::norm(d) <= negligible2) singular_ = true;
      if (d == Scalar(0)) {
        d = tiny;
        replaced_ = true;
      }
      if (std::real(d) < 0) ++negative;
      const int p = t.parent(v), w = t.second(v);
      inverse_[v] = reciprocal(d);
      multiplier_[v] = coupling_[v] * inverse_[v];
      second_multiplier_[v] = second_coupling_[v] * inverse_[v];
      pivot_[p] -= coupling_[v] * multiplier_[v];
      pivot_[w] -= second_coupling_[v] * second_multiplier_[v];
      coupling_[t.second_edge(v)] -= coupling_[v] * second_multiplier_[v];
    }
    for (std::size_t i = static_cast<std::size_t>(attached); i < order.size(); ++i) {
      const int v = order[i];
      if (kPin && !(std::abs(pivot_[v]) > pin_limit)) {
        pinned_[static_cast<std::size_t>(v)] = 1;
        continue;
      }
      Scalar& d = pivot_[v];
      if (std::norm(d) <= negligible2) singular_ = true;  // exact zeros included
      if (d == Scalar(0)) {
        d = tiny;
        replaced_ = true;
      }
      if (std::real(d) < 0) ++negative;
      const int p = t.parent(v);
      inverse_[v] = reciprocal(d);
      multiplier_[v] = coupling_[v] * inverse_[v];
      if (p >= 0) pivot_[p] -= coupling_[v] * multiplier_[v];
    }
    return negative;
  }

  template <bool kPin>
  void solve_impl(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& b) const {
    const TreeStructure& t = *tree_;
    const std::vector<int>& order = t.order();
    const auto attached = static_cast<std::size_t>(t.attached_count());
    for (std::size_t i = 0; i < attached; ++i) {
      const int v = order[i];
      if (held<kPin>(v)) continue;
      b[t.parent(v)] -= multiplier_[v] * b[v];
      b[t.second(v)] -= second_multiplier_[v] * b[v];
    }
    for (std::size_t i = attached; i < order.size(); ++i) {
      const int v = order[i];
      const int p = t.parent(v);
      if (p >= 0 && !held<kPin>(v)) b[p] -= multiplier_[v] * b[v];
    }
    for (std::size_t i = order.size(); i-- > attached;) {
      const int v = order[i];
      const int p = t.parent(v);
      if (held<kPin>(v)) {
        b[v] = Scalar(0);
        continue;
      }
      b[v] = (p >= 0 ? b[v] - coupling_[v] * b[p] : b[v]) * inverse_[v];
    }
    for (std::size_t i = attached; i-- > 0;) {
      const int v = order[i];
      if (held<kPin>(v)) {
        b[v] = Scalar(0);
        continue;
      }
      b[v] = (b[v] - coupling_[v] * b[t.parent(v)] - second_coupling_[v] * b[t.second(v)]) *
             inverse_[v];
    }
  }

  /// Coordinate v pinned by the last factor() (kPin: with pinning).
  template <bool kPin>
  bool held(int v) const {
    return kPin && pinned_[static_cast<std::size_t>(v)] != 0;
  }

  /// 1/d without the library's inf/NaN-careful complex division (pivots here are finite and
  /// nonzero: exact zeros are replaced in factor()).
  static Scalar reciprocal(const Scalar& d) {
    if constexpr (std::is_floating_point_v<Scalar>) {
      return 1.0 / d;
    } else {
      return std::conj(d) / std::norm(d);
    }
  }
};

}  // namespace torsim::models
