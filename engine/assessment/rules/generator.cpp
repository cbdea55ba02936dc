/// \file
/// The generator rules of the assessment (engine/assessment/rules/generator.hpp).

#include "engine/assessment/rules/generator.hpp"

#include <string>
#include <utility>

namespace torsim::engine {

void generator_series(const models::LimitsSpec& limits, const AssessmentInput& input,
                      std::vector<RatioSeries>& series) {
  const std::size_t nv = input.speeds.size();
  for (const auto& [id, l] : limits.discs) {
    const std::string path = "/limits/discs/" + id;
    const DiscSeries& d = disc_series(input, id, path);
    if (l.max_cyclic_irregularity) {
      require_size(d.cyclic_irregularity, nv, path + "/max_cyclic_irregularity",
                   "cyclic irregularity");
      RatioSeries r{"cyclic_irregularity", id, {}, true, {}, {}};
      for (std::size_t v = 0; v < nv; ++v) {
        r.ratio.push_back(d.cyclic_irregularity[v] / *l.max_cyclic_irregularity);
      }
      series.push_back(std::move(r));
    }
    if (l.max_electrical_angle && l.pole_pairs) {
      require_size(d.amplitude, nv, path + "/max_electrical_deg", "angle amplitude");
      RatioSeries r{"electrical_angle", id, {}, true, {}, {}};
      for (std::size_t v = 0; v < nv; ++v) {
        // docs/references.md §2.5 [MEM]: electrical angle = mechanical angle × pole pairs p.
        r.ratio.push_back(d.amplitude[v] * *l.pole_pairs / *l.max_electrical_angle);
      }
      series.push_back(std::move(r));
    }
  }
}

}  // namespace torsim::engine
