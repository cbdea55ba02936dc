#include "models/model_tree.hpp"

#include <utility>
#include <vector>

namespace torsim::models {

std::optional<TreeStructure> tree_structure(const Model& model, TreePattern pattern,
                                            int* loop_shaft) {
  std::vector<const Eigen::SparseMatrix<double>*> matrices{&model.stiffness, &model.mass};
  if (pattern == TreePattern::kDamped) {
    matrices.push_back(&model.damping);
    matrices.push_back(&model.hysteretic);
  }
  const int root = model.stations[static_cast<std::size_t>(model.reference_disc)].dof;
  std::pair<int, int> loop{-1, -1};
  std::optional<TreeStructure> t =
      TreeStructure::from_matrices(model.dof_count, matrices, root, &loop);
  if (!t && loop_shaft) {
    *loop_shaft = -1;
    const auto [v, w] = loop;
    for (const Element& e : model.elements) {
      if (e.b == kGround || *loop_shaft >= 0) continue;
      const int da = model.stations[static_cast<std::size_t>(e.a)].dof;
      const int db = model.stations[static_cast<std::size_t>(e.b)].dof;
      if ((da == v && db == w) || (da == w && db == v)) *loop_shaft = e.shaft;
    }
  }
  return t;
}

}  // namespace torsim::models
