#include "engine/analysis/frequency/campbell.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace torsim::engine {

namespace {
/// |Σ e^{−iqδ}| within this of z counts as all cylinders in phase (angles are exact
/// multiples of the firing interval, so only rounding separates them).
constexpr double kInPhase = 1e-9;
}  // namespace

CampbellResult compute_campbell(const models::Model& model, const ModesResult& modes,
                                const CampbellOptions& options) {
  CampbellResult r;
  r.speed_min = options.speed_min;
  r.speed_max = options.speed_max;
  for (const Mode& m : modes.modes) {
    if (!m.rigid_body) r.natural_frequencies.push_back(m.omega);
  }

  struct Line {
    double order_ref;  // per reference revolution
    double order_own;  // per revolution of the crank or the excited disc
    std::string source;
    int disc = -1;  // generic excitation: the excited disc
  };
  std::vector<Line> lines;
  if (model.engine && !model.throw_discs.empty()) {
    const double step = model.engine->cycle == models::EngineCycle::kFourStroke ? 0.5 : 1.0;
    const double s =
        std::abs(model.stations[static_cast<std::size_t>(model.throw_discs.front())].speed_factor);
    for (double q = step; q <= options.max_engine_order + 1e-9; q += step)
      lines.push_back({q * s, q, "engine"});
  }
  for (const models::ExcitationSpec& x : model.excitations) {
    const int d = model.disc_index(x.disc);
    const double s = std::abs(model.stations[static_cast<std::size_t>(d)].speed_factor);
    lines.push_back({x.order * s, x.order, "excitation:" + x.disc, d});
  }
  for (const Line& l : lines) {
    r.orders.push_back(l.order_ref);
    r.order_sources.push_back(l.source);
  }

  for (std::size_t mi = 0; mi < modes.modes.size(); ++mi) {
    const Mode& mode = modes.modes[mi];
    if (mode.rigid_body) continue;
    for (const Line& l : lines) {
      const double speed = mode.omega / l.order_ref;
      if (speed < options.speed_min || speed > options.speed_max) continue;
      CriticalSpeed c;
      c.mode = static_cast<int>(mi) + 1;
      c.omega = mode.omega;
      c.order = l.order_ref;
      c.speed = speed;
      c.source = l.source;
      if (l.disc >= 0) {
        c.relative_excitation = std::abs(mode.shape[l.disc]);
      } else {
        // Vector sum over all cylinders (every bank), each at its throw's mode amplitude,
        // engine order q per crank revolution (docs/references.md §4.6, §4.7).
        std::complex<double> sum = 0.0, phases = 0.0;
        for (const models::CylinderData& cyl : model.cylinders) {
          const std::complex<double> e = std::polar(1.0, -l.order_own * cyl.firing_angle);
          sum += mode.shape[model.throw_discs[static_cast<std::size_t>(cyl.throw_index)]] * e;
          phases += e;
        }
        const auto n = static_cast<double>(model.cylinders.size());
        c.relative_excitation = std::abs(sum);
        c.major = std::abs(std::abs(phases) - n) < kInPhase * n;
      }
      r.critical_speeds.push_back(c);
    }
  }
  std::stable_sort(
      r.critical_speeds.begin(), r.critical_speeds.end(),
      [](const CriticalSpeed& a, const CriticalSpeed& b) { return a.speed < b.speed; });
  return r;
}

}  // namespace torsim::engine
