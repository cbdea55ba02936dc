#include "models/referred.hpp"

#include <cmath>
#include <cstddef>

#include "models/core/errors.hpp"
#include "models/shaft_geometry.hpp"

namespace torsim::models {

double equivalent_length(const std::vector<ShaftSection>& sections, double reference_diameter) {
  const double reference = polar_moment(reference_diameter, 0.0);
  double l = 0.0;
  for (const ShaftSection& s : sections)
    l += s.length * reference / polar_moment(s.outer_diameter, s.inner_diameter);
  return l;
}

ReferredSystem referred_system(const Model& model) {
  ReferredSystem r;
  r.reference_disc = model.reference_disc;
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    const double s = model.stations[d].speed_factor;
    r.discs.push_back({s, model.discs[d].inertia * s * s});
    r.total_inertia += r.discs.back().inertia_referred;
  }
  for (const ShaftData& shaft : model.shafts) {
    const double s = model.stations[static_cast<std::size_t>(shaft.from)].speed_factor;
    // Both ends turn at the same speed (build_model checks it to 1e-12 relative).
    TORSIM_ASSERT(shaft.to == kGround ||
                  std::abs(model.stations[static_cast<std::size_t>(shaft.to)].speed_factor - s) <=
                      1e-12 * std::abs(s));
    ReferredShaft e;
    e.speed_ratio = s;
    e.stiffness_referred = shaft.stiffness * s * s;
    e.inertia_referred = shaft.inertia * s * s;
    if (shaft.has_geometry()) {
      e.reference_diameter = shaft.sections.front().outer_diameter;
      e.equivalent_length = equivalent_length(shaft.sections, *e.reference_diameter);
    }
    r.total_inertia += e.inertia_referred;
    r.shafts.push_back(e);
  }
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    r.rows.push_back({true, static_cast<int>(d)});
    for (std::size_t i = 0; i < model.shafts.size(); ++i) {
      if (model.shafts[i].from == static_cast<int>(d))
        r.rows.push_back({false, static_cast<int>(i)});
    }
  }
  return r;
}

}  // namespace torsim::models
