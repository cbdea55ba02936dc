/// \file
/// The passage series of a run-up or run-down (engine/jobs/passage_case.hpp).

#include "engine/jobs/passage_case.hpp"

#include <algorithm>

#include "models/core/errors.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

PassageSeries passage_series(const models::Model& model, const RunupResult& r,
                             const std::string& direction) {
  TORSIM_ASSERT(r.times.size() == r.speeds.size());
  TORSIM_ASSERT(r.shafts.size() == model.shafts.size());
  TORSIM_ASSERT(r.element_vibratory_torque.size() == model.elements.size());
  PassageSeries p;
  p.direction = direction;
  p.speeds = r.speeds;
  p.times = r.times;
  const std::size_t nw = r.speeds.size();
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    const RunupResult::Shaft& rs = r.shafts[s];
    PassageShaft ps;
    ps.series.vibratory_torque = rs.vibratory_torque;
    ps.peak_torque = rs.peak_torque;
    ps.transmitted = !rs.transmitted_torque.empty();
    for (const StressSection& where : stress_sections(model, static_cast<int>(s))) {
      SectionSeries x;
      x.where = where;
      x.vibratory_torque.assign(nw, 0.0);
      for (std::size_t e = 0; e < model.elements.size(); ++e) {
        if (model.elements[e].shaft != static_cast<int>(s) ||
            !element_spans_section(model, static_cast<int>(e), where.section))
          continue;
        const std::vector<double>& t = r.element_vibratory_torque[e];
        for (std::size_t w = 0; w < nw; ++w)
          x.vibratory_torque[w] = std::max(x.vibratory_torque[w], t[w]);
      }
      ps.series.sections.push_back(std::move(x));
    }
    p.shafts.emplace(model.shafts[s].id, std::move(ps));
  }
  return p;
}

}  // namespace torsim::engine
