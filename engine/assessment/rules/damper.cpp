/// \file
/// The damper rule of the assessment (engine/assessment/rules/damper.hpp).

#include "engine/assessment/rules/damper.hpp"

#include <string>
#include <utility>

#include <fmt/format.h>

#include "models/core/errors.hpp"

namespace torsim::engine {

void damper_series(const DamperLimits& dampers, const AssessmentInput& input,
                   std::vector<RatioSeries>& series) {
  const std::size_t nv = input.speeds.size();
  for (const auto& [id, l] : dampers) {
    const std::string path = "/limits/dampers/" + id;
    const std::vector<double>* power = nullptr;
    if (const auto s = input.shafts.find(id); s != input.shafts.end()) {
      power = &s->second.dissipated_power;
    } else if (const auto d = input.discs.find(id); d != input.discs.end()) {
      power = &d->second.dissipated_power;
    } else {
      throw InputError("", path, fmt::format("results for shaft or disc \"{}\"", id), "none");
    }
    require_size(*power, nv, path, "dissipated power");
    RatioSeries r{"damper_power", id, {}, true, {}, {}};
    for (std::size_t v = 0; v < nv; ++v) r.ratio.push_back((*power)[v] / l.max_power);
    series.push_back(std::move(r));
  }
}

}  // namespace torsim::engine
