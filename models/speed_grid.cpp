#include "models/speed_grid.hpp"

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::models {

namespace {
/// Largest speed grid accepted from the command line.
constexpr double kMaxSpeeds = 1e6;
/// Default number of speeds of a scan over the operating range.
constexpr int kDefaultSpeeds = 400;
}  // namespace

std::vector<double> SpeedGrid::speeds() const {
  std::vector<double> out;
  const auto n = static_cast<long>(std::floor((to - from) / step * (1.0 + 1e-12))) + 1;
  for (long i = 0; i < n; ++i) out.push_back(from + static_cast<double>(i) * step);
  return out;
}

SpeedGrid parse_speed_grid(const std::string& text) {
  const std::string expected =
      "FROM:TO:STEP in rpm with 0 < FROM <= TO, STEP > 0 and at most 1e6 speeds";
  double v[3];
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = text.find(':', pos);
    const std::string part =
        text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    char* stop = nullptr;
    v[i] = std::strtod(part.c_str(), &stop);
    if (part.empty() || *stop != '\0' || !std::isfinite(v[i]) ||
        (i < 2) != (end != std::string::npos)) {
      throw InputError("command line", "--speeds", expected, fmt::format("\"{}\"", text));
    }
    pos = end + 1;
  }
  if (!(v[0] > 0 && v[1] >= v[0] && v[2] > 0 && (v[1] - v[0]) / v[2] < kMaxSpeeds)) {
    throw InputError("command line", "--speeds", expected, fmt::format("\"{}\"", text));
  }
  return {units::rpm_to_rad_per_s(v[0]), units::rpm_to_rad_per_s(v[1]),
          units::rpm_to_rad_per_s(v[2])};
}

namespace {
void require_operating(const Model& model, const char* command) {
  if (!model.operating) {
    throw InputError(model.source_file, "/operating",
                     fmt::format("the operating speeds (needed by {})", command), "nothing");
  }
}
}  // namespace

double rated_speed(const Model& model, const char* command) {
  require_operating(model, command);
  return model.operating->rated_speed;
}

SpeedGrid default_speed_grid(const Model& model, const char* command) {
  require_operating(model, command);
  const OperatingSpec& op = *model.operating;
  const double step = model.analyses.speed_step > 0
                          ? model.analyses.speed_step
                          : (op.speed_max - op.speed_min) / (kDefaultSpeeds - 1);
  return {op.speed_min, op.speed_max, step};
}

}  // namespace torsim::models
