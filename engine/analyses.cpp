#include "engine/analyses.hpp"

#include <cmath>
#include <complex>
#include <cstdlib>
#include <vector>

#include <fmt/format.h>

#include "engine/modes.hpp"
#include "engine/synthesis.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/errors.hpp"
#include "models/units.hpp"

namespace torsim::engine {

namespace {
/// Largest speed grid accepted from the command line.
constexpr double kMaxSpeeds = 1e6;
/// Default number of speeds of a scan over the operating range.
constexpr int kDefaultSpeeds = 400;
/// Longest synthesis window tried for orders that are not commensurate [revolutions].
constexpr double kMaxWindow = 64.0;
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
void require_operating(const models::Model& model, const char* command) {
  if (!model.operating) {
    throw InputError(model.source_file, "/operating",
                     fmt::format("the operating speeds (needed by {})", command), "nothing");
  }
}
}  // namespace

double rated_speed(const models::Model& model, const char* command) {
  require_operating(model, command);
  return model.operating->rated_speed;
}

SpeedGrid default_speed_grid(const models::Model& model, const char* command) {
  require_operating(model, command);
  const models::OperatingSpec& op = *model.operating;
  const double step = model.analyses.speed_step > 0
                          ? model.analyses.speed_step
                          : (op.speed_max - op.speed_min) / (kDefaultSpeeds - 1);
  return {op.speed_min, op.speed_max, step};
}

ForcedResult run_forced(const models::Model& model, const std::vector<double>& speeds,
                        const std::optional<std::vector<int>>& misfiring, bool keep_phasors,
                        int threads, bool keep_orders) {
  const excitation::LineExcitation excitation(model);
  if (!excitation.engine() && excitation.generic().empty()) {
    throw InputError(model.source_file, "/",
                     "an \"engine\" or \"excitations\" to drive the forced response", "neither");
  }
  // The loads split by their speed dependence once (LoadTable), evaluated per speed.
  const excitation::LoadTable table =
      misfiring ? excitation.load_table(*misfiring, model.analyses.max_order)
                : excitation.load_table(model.analyses.max_order);
  ForcedOptions options;
  options.speeds = speeds;
  options.keep_phasors = keep_phasors;
  options.keep_orders = keep_orders;
  options.threads = threads;
  options.orders = table.orders();
  // One working cycle: 720° of the crank for four-stroke engines (half orders), one
  // revolution otherwise; longer when generic orders need it to repeat.
  options.revolutions_per_cycle = common_period(options.orders, 1.0, kMaxWindow);
  const LoadFunction loads = [&table](double speed, Eigen::MatrixXcd& torque) {
    thread_local std::vector<std::complex<double>> at;  // one per scan thread, reused
    table.evaluate(speed, at);
    const std::size_t nd = table.disc_count();
    for (std::size_t k = 0; k < table.orders().size(); ++k) {
      for (std::size_t d = 0; d < nd; ++d) {
        torque(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(k)) = at[k * nd + d];
      }
    }
  };
  return compute_forced(model, options, loads);
}

CampbellResult run_campbell(const models::Model& model) {
  const SpeedGrid grid = default_speed_grid(model, "campbell");
  CampbellOptions options;
  options.speed_min = grid.from;
  options.speed_max = grid.to;
  options.max_engine_order = model.analyses.max_order;
  return compute_campbell(model, compute_modes(model, {}), options);
}

}  // namespace torsim::engine
