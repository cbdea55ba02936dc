#include "models/numerics/tree_solver.hpp"

#include <algorithm>
#include <deque>
#include <set>

namespace torsim::models {

namespace {

/// Breadth-first search of the graph `adj`: from `first` (when ≥ 0 and not skipped), then from
/// every coordinate not yet reached and not skipped (`skip` empty: none is). Sets parent (−1 at
/// the roots) and appends the coordinates to `order` as they are visited. Returns false at the
/// first edge that closes a loop, whose two ends it stores in `loop`.
bool breadth_first(const std::vector<std::set<int>>& adj, int first, const std::vector<bool>& skip,
                   std::vector<int>& parent, std::vector<int>& order, std::pair<int, int>& loop) {
  const std::size_t n = adj.size();
  const auto skipped = [&](std::size_t v) { return !skip.empty() && skip[v]; };
  parent.assign(n, -1);
  order.clear();
  order.reserve(n);
  std::vector<bool> seen(n, false);
  auto start = [&](int root) {
    std::deque<int> queue{root};
    seen[static_cast<std::size_t>(root)] = true;
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      order.push_back(v);
      for (int w : adj[static_cast<std::size_t>(v)]) {
        if (w == parent[static_cast<std::size_t>(v)]) continue;
        if (seen[static_cast<std::size_t>(w)]) {
          loop = {v, w};
          return false;
        }
        seen[static_cast<std::size_t>(w)] = true;
        parent[static_cast<std::size_t>(w)] = v;
        queue.push_back(w);
      }
    }
    return true;
  };
  if (first >= 0 && !skipped(static_cast<std::size_t>(first)) && !start(first)) return false;
  for (std::size_t v = 0; v < n; ++v) {
    if (!seen[v] && !skipped(v) && !start(static_cast<int>(v))) return false;
  }
  return true;
}

}  // namespace

std::optional<TreeStructure> TreeStructure::from_matrices(
    int n, const std::vector<const Eigen::SparseMatrix<double>*>& matrices, int root,
    std::pair<int, int>* loop) {
  std::vector<std::set<int>> adj(static_cast<std::size_t>(n));
  for (const Eigen::SparseMatrix<double>* a : matrices) {
    for (int col = 0; col < a->outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
        const auto row = static_cast<int>(it.row());
        if (row != col) adj[static_cast<std::size_t>(row)].insert(col);
      }
    }
  }
  TreeStructure t;
  std::vector<int> bfs;
  std::pair<int, int> closing;
  if (!breadth_first(adj, root, {}, t.parent_, bfs, closing)) {
    if (loop) *loop = closing;
    return std::nullopt;
  }
  t.order_.assign(bfs.rbegin(), bfs.rend());
  return t;
}

std::optional<TreeStructure> TreeStructure::from_graph(
    int n, const std::vector<std::pair<int, int>>& edges, int root,
    const std::vector<Attached>& attached) {
  const auto size = static_cast<std::size_t>(n);
  std::vector<std::set<int>> adj(size);
  for (const auto& [a, b] : edges) {
    if (a == b) continue;
    adj[static_cast<std::size_t>(a)].insert(b);
    adj[static_cast<std::size_t>(b)].insert(a);
  }
  TreeStructure t;
  t.second_.assign(size, -1);
  t.edge_.assign(size, -1);
  std::vector<bool> is_attached(size, false);
  for (const Attached& x : attached) is_attached[static_cast<std::size_t>(x.node)] = true;
  for (std::size_t v = 0; v < size; ++v) {
    if (is_attached[v] && !adj[v].empty()) return std::nullopt;
  }
  std::vector<int> bfs;
  std::pair<int, int> loop;
  if (!breadth_first(adj, root, is_attached, t.parent_, bfs, loop)) return std::nullopt;
  std::vector<int> leaves;  // attached with a second coupling: they lead the order
  std::vector<int> plain;   // attached with one coupling: ordinary leaves
  for (const Attached& x : attached) {
    const auto v = static_cast<std::size_t>(x.node);
    t.parent_[v] = x.parent;
    if (x.second < 0) {
      plain.push_back(x.node);
      continue;
    }
    const int p = x.parent, w = x.second;
    if (t.parent_[static_cast<std::size_t>(p)] == w) {
      t.edge_[v] = p;
    } else if (t.parent_[static_cast<std::size_t>(w)] == p) {
      t.edge_[v] = w;
    } else {
      return std::nullopt;  // p and w not adjacent: eliminating v would fill in
    }
    t.second_[v] = w;
    leaves.push_back(x.node);
  }
  t.order_ = leaves;
  t.order_.insert(t.order_.end(), plain.begin(), plain.end());
  t.order_.insert(t.order_.end(), bfs.rbegin(), bfs.rend());
  t.attached_count_ = static_cast<int>(leaves.size());
  return t;
}

namespace {
/// e_v = a(v, other(v)) for every coordinate v with other(v) ≥ 0, else 0.
template <class Other>
Eigen::VectorXd couplings(const Eigen::SparseMatrix<double>& a, int size, Other other) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size);
  for (int v = 0; v < size; ++v) {
    const int w = other(v);
    if (w >= 0) e[v] = a.coeff(v, w);
  }
  return e;
}
}  // namespace

Eigen::VectorXd TreeStructure::to_second(const Eigen::SparseMatrix<double>& a) const {
  return couplings(a, size(), [this](int v) { return second(v); });
}

Eigen::VectorXd TreeStructure::diagonal(const Eigen::SparseMatrix<double>& a) const {
  Eigen::VectorXd d(size());
  for (int v = 0; v < size(); ++v) d[v] = a.coeff(v, v);
  return d;
}

Eigen::VectorXd TreeStructure::to_parent(const Eigen::SparseMatrix<double>& a) const {
  return couplings(a, size(), [this](int v) { return parent(v); });
}

}  // namespace torsim::models
