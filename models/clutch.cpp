#include <algorithm>

#include "models/interpolation.hpp"
#include "models/scenario.hpp"

namespace torsim::models {

/// The capacity ramp of a friction clutch (docs/scenario-format.md `clutches[]`).
double ClutchSpec::fraction(double tau) const {
  if (engaged) return 1.0;
  if (tau < 0) return 0.0;
  if (!ramp_time.empty()) return interpolate_clamped(ramp_time, ramp_fraction, tau);
  if (engagement_time <= 0) return 1.0;
  return std::min(1.0, tau / engagement_time);
}

}  // namespace torsim::models
