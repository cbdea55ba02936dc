#pragma once
/// \file
/// Mesh torques of the forced scan (GearResponse, engine/analysis/frequency/forced.hpp): the
/// torque a rigid mesh exerts on its "from" wheel, from the dynamic equilibrium of the wheels on
/// its "from" side. Internal to engine/analysis/frequency.

#include <utility>
#include <vector>

#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/frequency/forced_scan.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// The speed-independent part, found once per scan; mesh_torques() per speed.
class MeshTorques {
 public:
  explicit MeshTorques(const models::Model& model);

  /// The mesh torques of every gear and order into a.signals (columns first_mesh + gear), from
  /// a.stacked and a.torque; with keep_orders their |T̂_q| into r.gears[·].order_torque(a.v, ·).
  void compute(SpeedAmplitudes& a, bool keep_orders, ForcedResult& r) const;

 private:
  /// The elements with an end on a wheel, and which ends (fixed: found once, not per order).
  struct WheelElement {
    const models::Element* element;
    bool at_a, at_b;
  };
  const models::Model& model_;
  // Per gear, the wheels on its "from" side (reached without crossing this mesh) with their
  // speed factors relative to the "from" wheel; per wheel, its elements.
  std::vector<std::vector<std::pair<int, double>>> mesh_side_;
  std::vector<int> wheels_;
  std::vector<WheelElement> wheel_elements_;
};

}  // namespace torsim::engine
