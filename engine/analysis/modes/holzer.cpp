#include "engine/analysis/modes/holzer.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/json_path.hpp"
#include "models/model_tree.hpp"
#include "models/numerics/tree_solver.hpp"

namespace torsim::engine {

using models::Model;
using models::TreeLdl;
using models::TreeStructure;

namespace {

/// Most bisection steps for one frequency (from the upper bound down to 1e-15 relative
/// needs about 50 + log2(ω²_max/ω²_k)).
constexpr int kMaxBisections = 400;
/// Inverse-iteration steps for a mode shape at a shift that is already an eigenvalue to
/// about 1e-15: each step gains a factor |λ_k − σ|/|λ_j − σ| ≈ 1e-13 or better.
constexpr int kInverseIterations = 3;
/// Shapes within this relative distance of ω² are M-orthogonalised (repeated frequencies).
constexpr double kClusterTolerance = 1e-8;

/// The Holzer recursion for one model, reused at every trial frequency.
class Holzer {
 public:
  explicit Holzer(const Model& model) : model_(model), tree_(build(model)), ldl_(tree_) {
    kd_ = tree_.diagonal(model.stiffness);
    md_ = tree_.diagonal(model.mass);
    ke_ = tree_.to_parent(model.stiffness);
    me_ = tree_.to_parent(model.mass);
  }

  /// Natural frequencies below λ = ω²: negative pivots of K − λM.
  int count(double lambda) {
    ldl_.factor(kd_ - lambda * md_, ke_ - lambda * me_);
    return negatives();
  }

  /// An upper bound with every finite natural frequency below it.
  double upper_bound() {
    double lambda = 1.0;
    for (int v = 0; v < tree_.size(); ++v) {
      if (md_[v] > 0) lambda = std::max(lambda, 2.0 * std::abs(kd_[v]) / md_[v]);
    }
    const auto finite = static_cast<int>(model_.dynamic_dofs.size());
    for (int i = 0; i < 2000 && count(lambda) < finite; ++i) lambda *= 2.0;
    if (count(lambda) < finite) {
      throw NumericalError("modes (holzer): no upper bound found for the natural frequencies");
    }
    return lambda;
  }

  /// Solves (K − σM) x = M x_prev repeatedly; returns the reduced-coordinate vector.
  Eigen::VectorXd inverse_iteration(double sigma, const std::vector<Eigen::VectorXd>& cluster) {
    Eigen::VectorXd x(tree_.size());
    for (int v = 0; v < tree_.size(); ++v) x[v] = 1.0 + 0.5 * std::sin(1.7 * v + 0.3);
    ldl_.factor(kd_ - sigma * md_, ke_ - sigma * me_);
    for (int it = 0; it < kInverseIterations; ++it) {
      Eigen::VectorXd b = model_.mass * x;
      ldl_.solve(b);
      x = b;
      for (const Eigen::VectorXd& y : cluster)
        x -= (y.dot(model_.mass * x) / y.dot(model_.mass * y)) * y;
      const double norm = x.cwiseAbs().maxCoeff();
      if (!(norm > 0) || !std::isfinite(norm)) {
        throw NumericalError(
            fmt::format("modes (holzer): inverse iteration failed at ω² = {:.6g}", sigma));
      }
      x /= norm;
    }
    return x;
  }

 private:
  static TreeStructure build(const Model& model) {
    int shaft = -1;
    auto t = models::tree_structure(model, models::TreePattern::kUndamped, &shaft);
    if (!t) {
      const std::string where =
          shaft >= 0 ? models::json::child_path("/shafts", static_cast<std::size_t>(shaft))
                     : "/shafts";
      throw InputError(
          model.source_file, where,
          "a shaft line without closed loops for the Holzer method (a chain or a tree)",
          shaft >= 0 ? fmt::format("shaft \"{}\" closing a loop",
                                   model.shafts[static_cast<std::size_t>(shaft)].id)
                     : "a closed loop",
          "use the eigen method (ModesMethod::kEigen) for looped models");
    }
    return *t;
  }
  int negatives() const {
    int n = 0;
    for (int v = 0; v < tree_.size(); ++v) n += ldl_.pivots()[v] < 0 ? 1 : 0;
    return n;
  }

  const Model& model_;
  TreeStructure tree_;
  TreeLdl<double> ldl_;
  Eigen::VectorXd kd_, md_, ke_, me_;
};

}  // namespace

int count_frequencies_below(const Model& model, double lambda) {
  return Holzer(model).count(lambda);
}

ModesResult compute_modes_holzer(const Model& model, const ModesOptions& options) {
  Holzer h(model);
  ModesResult result;
  result.method = ModesMethod::kHolzer;
  const auto finite = static_cast<int>(model.dynamic_dofs.size());
  const int wanted = options.count > 0 ? std::min(options.count, finite) : finite;
  const double top = h.upper_bound();

  std::vector<double> lambdas;
  double lo = 0.0;  // count(lo) < k for the next k (rigid-body modes sit at exactly 0)
  for (int k = model.rigid_body_modes + 1; k <= wanted; ++k) {
    double hi = top;
    for (int it = 0; it < kMaxBisections && hi - lo > kHolzerRelativeTolerance * hi; ++it) {
      const double mid = (lo > 0 && hi > 4.0 * lo) ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (h.count(mid) >= k ? hi : lo) = mid;
    }
    lambdas.push_back(0.5 * (lo + hi));
  }

  // Shapes: rigid-body modes at a small negative shift, elastic ones at their ω².
  const double first = lambdas.empty() ? 1.0 : lambdas.front();
  std::vector<Eigen::VectorXd> shapes;
  std::vector<double> shifts;
  for (int i = 0; i < std::min(model.rigid_body_modes, wanted); ++i)
    shifts.push_back(-1e-6 * first);
  for (double l : lambdas) shifts.push_back(l);
  for (std::size_t i = 0; i < shifts.size(); ++i) {
    std::vector<Eigen::VectorXd> cluster;
    for (std::size_t j = 0; j < i; ++j) {
      if (std::abs(shifts[j] - shifts[i]) <=
          kClusterTolerance * std::max(std::abs(shifts[i]), first)) {
        cluster.push_back(shapes[j]);
      }
    }
    shapes.push_back(h.inverse_iteration(shifts[i], cluster));
    const bool rigid = static_cast<int>(i) < model.rigid_body_modes;
    result.modes.push_back(
        make_mode(model, rigid ? 0.0 : std::sqrt(shifts[i]), rigid, shapes.back()));
  }
  return result;
}

}  // namespace torsim::engine
