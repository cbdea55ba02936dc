#include "models/speed_grid.hpp"

#include <cmath>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::models {

namespace {
/// Default number of speeds of a scan over the operating range.
constexpr int kDefaultSpeeds = 400;
}  // namespace

std::vector<double> SpeedGrid::speeds() const {
  std::vector<double> out;
  const auto n = static_cast<long>(std::floor((to - from) / step * (1.0 + 1e-12))) + 1;
  for (long i = 0; i < n; ++i) out.push_back(from + static_cast<double>(i) * step);
  return out;
}

namespace {
void require_operating(const Study& study, const char* command) {
  if (!study.operating) {
    throw InputError(study.source_file, "/operating",
                     fmt::format("the operating speeds (needed by {})", command), "nothing");
  }
}
}  // namespace

double rated_speed(const Study& study, const char* command) {
  require_operating(study, command);
  return study.operating->rated_speed;
}

SpeedGrid default_speed_grid(const Study& study, const char* command) {
  require_operating(study, command);
  const OperatingSpec& op = *study.operating;
  const double step = study.analyses.speed_step > 0
                          ? study.analyses.speed_step
                          : (op.speed_max - op.speed_min) / (kDefaultSpeeds - 1);
  return {op.speed_min, op.speed_max, step};
}

}  // namespace torsim::models
