#pragma once
/// \file
/// The half-ranges of one speed of the forced scan (engine/analysis/frequency/forced.hpp): the
/// disc angles, disc speeds and mesh torques synthesised as they are, and of the element torques
/// only those that can hold their shaft's (or section's) largest half-range or stress: sampled
/// and refined by the synthesis (synthesis.hpp), the others bounded from Σ_q|T̂_q| and from
/// pivot elements. Internal to engine/analysis/frequency.

#include <vector>

#include <Eigen/Core>

#include "engine/analysis/frequency/forced_scan.hpp"
#include "engine/analysis/frequency/synthesis.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// The elements of each shaft, FE shafts of several sections one group per section: a group's
/// result is the largest of its elements' (a shaft's the largest of its groups', a section's
/// torque that of its group), so an element that provably cannot be its group's largest one
/// (an upper bound, Σ|T̂_q| or from its samples, below a value already found) is not refined,
/// nor even sampled (ElementRefinement).
std::vector<std::vector<Eigen::Index>> shaft_element_groups(const models::Model& model);

/// One per scan thread (its synthesis scratch and sample buffers).
class ElementRefinement {
 public:
  /// \param synthesis the scan thread's own copy; \param groups shaft_element_groups(model);
  /// \param inverse_modulus per element, max 1/W_p over its sections (models/section_stress.hpp
  ///   element_stress_factors). All three outlive this.
  ElementRefinement(const models::Model& model, const Synthesis& synthesis,
                    const std::vector<std::vector<Eigen::Index>>& groups,
                    const std::vector<double>& inverse_modulus);

  /// a.half_range of every signal from a.signals and a.amplitude_sum: exact for the disc
  /// angles, disc speeds, mesh torques and every element that can hold its group's largest
  /// half-range or stress; a value below a refined one of its group for the other elements.
  void compute(SpeedAmplitudes& a);

 private:
  /// Samples of the elements in wanted_ into element_samples_.
  void sample_elements(const SpeedAmplitudes& a);
  /// The half-ranges of one group of several elements (compute()).
  void refine_group(const std::vector<Eigen::Index>& elements, SpeedAmplitudes& a);

  const models::Model& model_;
  const Synthesis& synthesis_;  // the scan thread's own (its scratch buffers are per thread)
  const std::vector<std::vector<Eigen::Index>>& groups_;
  const std::vector<double>& inverse_modulus_;
  // The element torques that are not differences of disc angles (FE shaft elements) are
  // sampled directly from `direct_`, a copy of the wanted ones.
  Eigen::MatrixXd direct_;
  Eigen::MatrixXd samples_, direct_samples_;
  Eigen::MatrixXd element_samples_;
  std::vector<Eigen::Index> wanted_, direct_elements_;
  Eigen::VectorXd upper_bound_;  // FE shafts: an upper bound of each element's half-range
};

}  // namespace torsim::engine
