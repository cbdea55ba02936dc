/// Verification of the Campbell analysis (engine/analysis/frequency/campbell.hpp): critical speeds
/// n = ω/q, relative excitation as the phase vector sum at the throws, major orders
/// (docs/references.md §4.6).

#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExact = 1e-12;

/// Six equal throws, flywheel, firing order 1-5-3-6-2-4 (δ = 0, 480, 240, 600, 120, 360°),
/// and a generic 3rd-order excitation at the flywheel.
const char* kSixCylinder = R"({"torsim": 1, "name": "6L",
  "discs": [{"id": "c1", "inertia": 1}, {"id": "c2", "inertia": 1}, {"id": "c3", "inertia": 1},
            {"id": "c4", "inertia": 1}, {"id": "c5", "inertia": 1}, {"id": "c6", "inertia": 1},
            {"id": "fw", "inertia": 30}],
  "shafts": [{"id": "a", "from": "c1", "to": "c2", "stiffness": 3e6}, {"id": "b", "from": "c2", "to": "c3", "stiffness": 3e6},
             {"id": "c", "from": "c3", "to": "c4", "stiffness": 3e6}, {"id": "d", "from": "c4", "to": "c5", "stiffness": 3e6},
             {"id": "e", "from": "c5", "to": "c6", "stiffness": 3e6}, {"id": "f", "from": "c6", "to": "fw", "stiffness": 5e6}],
  "engine": {"throws": ["c1", "c2", "c3", "c4", "c5", "c6"], "firing_order": [1, 5, 3, 6, 2, 4],
             "bore_mm": 170, "stroke_mm": 210, "conrod_length_mm": 420,
             "tangential_harmonics": [{"order": 0.5, "amplitude_bar": 1}]},
  "excitations": [{"disc": "fw", "order": 3, "amplitude": 100}]})";

TEST(Campbell, CriticalSpeedsMajorOrdersAndVectorSums) {
  const models::Model m = testing::model_from_json(kSixCylinder);
  const ModesResult modes = compute_modes(m, {});
  CampbellOptions o;
  o.speed_min = 1.0;
  o.speed_max = 1e5;
  const CampbellResult r = compute_campbell(m, modes, o);
  ASSERT_EQ(r.natural_frequencies.size(), 6u);  // 7 discs, one rigid-body mode
  ASSERT_EQ(r.orders.size(), 25u);              // 24 engine orders 0.5 … 12, one generic
  int checked = 0;
  for (const CriticalSpeed& c : r.critical_speeds) {
    EXPECT_NEAR(c.speed * c.order / c.omega, 1.0, kExact);  // n = ω/q
    const Mode& mode = modes.modes[static_cast<std::size_t>(c.mode - 1)];
    if (c.source != "engine") {
      EXPECT_NEAR(c.relative_excitation, std::abs(mode.shape[6]), kExact);
      continue;
    }
    // Major orders of a six-cylinder four-stroke: q = 3k (all cylinders in phase).
    const bool major = std::abs(c.order / 3.0 - std::round(c.order / 3.0)) < 1e-12;
    EXPECT_EQ(c.major, major) << "order " << c.order;
    // The vector sum, by hand with the firing angles.
    const double delta_deg[] = {0, 480, 240, 600, 120, 360};
    std::complex<double> sum = 0.0;
    for (int j = 0; j < 6; ++j)
      sum += mode.shape[j] * std::polar(1.0, -c.order * delta_deg[j] * kPi / 180);
    EXPECT_NEAR(c.relative_excitation, std::abs(sum), 1e-12);
    if (major) {  // in phase: the plain sum of the throw amplitudes
      EXPECT_NEAR(c.relative_excitation, std::abs(mode.shape.head(6).sum()), 1e-9);
    }
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Campbell, EqualAmplitudesCancelMinorOrder) {
  // With equal throw amplitudes (a shape constant along the crank) order 1.5 cancels:
  // 1.5·δ = 0, 720, 360, 900, 180, 540° → e^{−i·}: 1, 1, 1, −1, −1, −1, sum 0.
  std::complex<double> sum = 0.0;
  for (double d : {0.0, 480.0, 240.0, 600.0, 120.0, 360.0})
    sum += std::polar(1.0, -1.5 * d * kPi / 180);
  EXPECT_NEAR(std::abs(sum), 0.0, 1e-12);
}

TEST(Campbell, OnlySpeedsInsideTheRange) {
  const models::Model m = testing::model_from_json(kSixCylinder);
  const ModesResult modes = compute_modes(m, {});
  CampbellOptions o;
  o.speed_min = 300 * kPi / 30;
  o.speed_max = 1800 * kPi / 30;
  const CampbellResult r = compute_campbell(m, modes, o);
  for (const CriticalSpeed& c : r.critical_speeds) {
    EXPECT_GE(c.speed, o.speed_min);
    EXPECT_LE(c.speed, o.speed_max);
  }
  for (std::size_t i = 1; i < r.critical_speeds.size(); ++i) {
    EXPECT_LE(r.critical_speeds[i - 1].speed, r.critical_speeds[i].speed);
  }
}

}  // namespace
}  // namespace torsim::engine
