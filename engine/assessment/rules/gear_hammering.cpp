/// \file
/// The gear-hammering rule of the assessment (engine/assessment/rules/gear_hammering.hpp).

#include "engine/assessment/rules/gear_hammering.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "models/core/errors.hpp"

namespace torsim::engine {

void gear_hammering_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                           std::vector<RatioSeries>& series) {
  const std::size_t nv = input.speeds.size();
  for (const auto& [id, l] : limits.gears) {
    if (!l.hammering) continue;
    const std::string path = "/limits/gears/" + id;
    const auto it = input.gears.find(id);
    if (it == input.gears.end()) {
      throw InputError("", path, fmt::format("results for gear \"{}\"", id), "none");
    }
    const GearSeries& g = it->second;
    require_size(g.vibratory_torque, nv, path, "vibratory mesh torque");
    require_size(g.mean_torque, nv, path, "mean mesh torque");
    const auto nan = [](double x) { return std::isnan(x); };
    if (std::any_of(g.vibratory_torque.begin(), g.vibratory_torque.end(), nan) ||
        std::any_of(g.mean_torque.begin(), g.mean_torque.end(), nan)) {
      throw InputError("", path, "a mesh torque to check hammering against",
                       g.note.empty() ? std::string("none") : g.note,
                       "the mesh torque is found at a wheel with one mesh and one shaft");
    }
    RatioSeries r{"gear_hammering", id, {}, true, g.note, {}};
    for (std::size_t v = 0; v < nv; ++v) {
      // docs/references.md §2.3 [MEM]: no tooth separation while T_vib,mesh < T_mean,mesh.
      const double vib = g.vibratory_torque[v];
      const double mean = std::abs(g.mean_torque[v]);
      r.ratio.push_back(vib == 0 ? 0.0 : mean == 0 ? kRuleInf : vib / mean);
    }
    series.push_back(std::move(r));
  }
}

}  // namespace torsim::engine
