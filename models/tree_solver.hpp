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

struct Model;

/// Elimination tree of the reduced coordinates (a forest when parts are coupled by
/// damping only). Built once per model.
class TreeStructure {
 public:
  /// Which couplings define the pattern: the undamped problem needs K and M only; the
  /// damped (forced, time-domain) problems also C and H.
  enum class Pattern { kUndamped, kDamped };

  /// Returns nullopt, with `loop_shaft` set to a shaft closing a loop, when the coupling
  /// pattern is not a forest.
  static std::optional<TreeStructure> build(const Model& model, Pattern pattern,
                                            int* loop_shaft = nullptr);

  int size() const { return static_cast<int>(parent_.size()); }
  /// Coordinates in elimination order: every child before its parent.
  const std::vector<int>& order() const { return order_; }
  /// Parent coordinate, or -1 for a root.
  int parent(int v) const { return parent_[static_cast<std::size_t>(v)]; }

  /// Diagonal of a reduced matrix, and each coordinate's coupling to its parent A(v, parent(v))
  /// (0 for roots).
  Eigen::VectorXd diagonal(const Eigen::SparseMatrix<double>& a) const;
  Eigen::VectorXd to_parent(const Eigen::SparseMatrix<double>& a) const;

 private:
  std::vector<int> order_;
  std::vector<int> parent_;
};

/// LDLᵀ (no pivoting, leaves first) of a symmetric (real) or complex-symmetric matrix
/// with tree pattern, given its diagonal d and couplings e to the parent. The factor keeps the
/// reciprocal pivots 1/d_v and the multipliers l_v = e_v/d_v, so that a solve is
/// multiplications only (the integrator solves its mass and Newton matrices at every step and
/// factorizes them rarely).
template <class Scalar>
class TreeLdl {
 public:
  explicit TreeLdl(const TreeStructure& tree)
      : tree_(&tree), pivot_(tree.size()), coupling_(tree.size()) {}

  /// Factorizes; a pivot that is exactly zero is replaced by kTiny times the size of the
  /// matrix (largest |entry|), a perturbation that leaves the inertia count consistent.
  /// Returns the number of negative pivots (real part), which for K − λM is the count of
  /// eigenvalues below λ.
  /// `scale` [same unit as the entries]: the size of the terms the entries were formed from
  /// (k and ω²m of k − ω²m) when it exceeds the entries' own, for singular().
  int factor(const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& diagonal,
             const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& to_parent, double scale = 0.0) {
    const TreeStructure& t = *tree_;
    pivot_ = diagonal;
    coupling_ = to_parent;
    inverse_.resize(pivot_.size());
    multiplier_.resize(pivot_.size());
    double size = 0.0;  // max |entry|, via |·|² (no hypot per entry)
    for (int v = 0; v < t.size(); ++v) {
      size = std::max({size, std::norm(diagonal[v]), std::norm(to_parent[v])});
    }
    size = std::sqrt(size);
    const Scalar tiny(kTiny * (size > 0 ? size : 1.0));
    // Singular to working precision: a pivot within rounding of zero, |d| <= n·ε·max|a_ij|
    // (the backward-error scale of an LDLᵀ without growth, Golub & Van Loan §3.3, §4.2), a_ij
    // measured before cancellation when `scale` is given.
    const double negligible = static_cast<double>(t.size()) *
                              std::numeric_limits<double>::epsilon() * std::max(size, scale);
    const double negligible2 = negligible * negligible;  // compared with |d|²: no hypot
    replaced_ = false;
    singular_ = false;
    int negative = 0;
    for (int v : t.order()) {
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

  /// Solves A x = b in place (after factor()).
  void solve(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& b) const {
    const TreeStructure& t = *tree_;
    const std::vector<int>& order = t.order();
    for (int v : order) {
      const int p = t.parent(v);
      if (p >= 0) b[p] -= multiplier_[v] * b[v];
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      const int v = *it;
      const int p = t.parent(v);
      b[v] = (p >= 0 ? b[v] - coupling_[v] * b[p] : b[v]) * inverse_[v];
    }
  }

  const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& pivots() const { return pivot_; }
  /// True when the last factor() met an exactly singular pivot (the matrix is singular).
  bool replaced_zero_pivot() const { return replaced_; }
  /// True when the last factor() met a pivot that is zero to working precision (an exact zero
  /// included): a solve would return rounding noise amplified beyond meaning.
  bool singular() const { return singular_; }

 private:
  static constexpr double kTiny = 1e-14;
  const TreeStructure* tree_;
  bool replaced_ = false;
  bool singular_ = false;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> pivot_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> inverse_;     // 1/pivot: one division per pivot
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> multiplier_;  // L entry e_v/d_v: solves multiply only
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> coupling_;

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
