#include "models/tree_solver.hpp"

#include <algorithm>
#include <deque>
#include <set>

#include "models/model.hpp"

namespace torsim::models {

std::optional<TreeStructure> TreeStructure::build(const Model& model, Pattern pattern,
                                                  int* loop_shaft) {
  const auto n = static_cast<std::size_t>(model.dof_count);
  std::vector<std::set<int>> adj(n);
  std::vector<const Eigen::SparseMatrix<double>*> matrices{&model.stiffness, &model.mass};
  if (pattern == Pattern::kDamped) {
    matrices.push_back(&model.damping);
    matrices.push_back(&model.hysteretic);
  }
  for (const Eigen::SparseMatrix<double>* a : matrices) {
    for (int col = 0; col < a->outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
        const auto row = static_cast<int>(it.row());
        if (row != col) adj[static_cast<std::size_t>(row)].insert(col);
      }
    }
  }
  TreeStructure t;
  t.parent_.assign(n, -1);
  std::vector<bool> seen(n, false);
  std::vector<int> bfs;
  bfs.reserve(n);
  auto start = [&](int root) {
    std::deque<int> queue{root};
    seen[static_cast<std::size_t>(root)] = true;
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      bfs.push_back(v);
      for (int w : adj[static_cast<std::size_t>(v)]) {
        if (w == t.parent_[static_cast<std::size_t>(v)]) continue;
        if (seen[static_cast<std::size_t>(w)]) {
          if (loop_shaft) {
            *loop_shaft = -1;
            for (const Element& e : model.elements) {
              if (e.b == kGround || *loop_shaft >= 0) continue;
              const int da = model.stations[static_cast<std::size_t>(e.a)].dof;
              const int db = model.stations[static_cast<std::size_t>(e.b)].dof;
              if ((da == v && db == w) || (da == w && db == v)) *loop_shaft = e.shaft;
            }
          }
          return false;
        }
        seen[static_cast<std::size_t>(w)] = true;
        t.parent_[static_cast<std::size_t>(w)] = v;
        queue.push_back(w);
      }
    }
    return true;
  };
  const int first = model.stations[static_cast<std::size_t>(model.reference_disc)].dof;
  if (!start(first)) return std::nullopt;
  for (std::size_t v = 0; v < n; ++v) {
    if (!seen[v] && !start(static_cast<int>(v))) return std::nullopt;
  }
  t.order_.assign(bfs.rbegin(), bfs.rend());
  return t;
}

Eigen::VectorXd TreeStructure::diagonal(const Eigen::SparseMatrix<double>& a) const {
  Eigen::VectorXd d(size());
  for (int v = 0; v < size(); ++v) d[v] = a.coeff(v, v);
  return d;
}

Eigen::VectorXd TreeStructure::to_parent(const Eigen::SparseMatrix<double>& a) const {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size());
  for (int v = 0; v < size(); ++v) {
    const int p = parent(v);
    if (p >= 0) e[v] = a.coeff(v, p);
  }
  return e;
}

}  // namespace torsim::models
