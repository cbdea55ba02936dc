/// Verification of the speed ramp (engine/analysis/time/time_domain.hpp, run_runup) on a
/// single-degree-of- freedom line: passage through resonance against the undamped asymptote of
/// docs/references.md §5 (run-up and run-down), and a damped passage against an
/// independent fixed-step RK4 integration of the same equation (tests/support/sdof_rk4.hpp).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/time/time_domain.hpp"
#include "tests/support/sample_models.hpp"
#include "tests/support/sdof_rk4.hpp"

namespace torsim::engine {
namespace {

// SDOF: J = 1 kg·m², k = 1e4 N·m/rad → ω_n = 100 rad/s (954.93 rpm); T = F·cos φ at the disc,
// order 1, F = 1 N·m, so x_st = F/k and the static shaft torque k·x_st = F.
constexpr double kJ = 1.0, kK = 1e4, kF = 1.0, kOmegaN = 100.0;

std::string sdof(double damping) {
  return fmt::format(R"({{"torsim": 1, "name": "sdof", "discs": [{{"id": "d", "inertia": {}}}],
    "shafts": [{{"id": "s", "from": "d", "to": "ground", "stiffness": {}, "damping": {}}}],
    "excitations": [{{"disc": "d", "order": 1, "amplitude": {}}}]}})",
                     kJ, kK, damping, kF);
}

RunupOptions ramp(double from, double to, double eta) {
  RunupOptions o;
  o.from = from;
  o.to = to;
  o.rate = eta * kOmegaN * kOmegaN;  // §5: η = α/ω_n² (order 1: α = ε)
  o.time_domain.relative_tolerance = 1e-7;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;  // §5's linear model
  return o;
}

/// §5 undamped asymptotics at η = 1e-3: x_max/x_st ≈ 1.4672/√η = 46.40, peak at
/// ω_n(1 ± 2.157√η) = 1.0682 / 0.9318 ω_n. The asymptote neglects the non-resonant part of the
/// response (≈ x_st/2, i.e. 1 % of the peak at this η) and a half-range per revolution is
/// located to one revolution (α·2π/Ω = 0.6 % of the speed): tolerances 2 % and 1 %.
constexpr double kEta = 1e-3;
constexpr double kPeakTolerance = 0.02;
constexpr double kSpeedTolerance = 0.01;

TEST(RunupUndamped, PeakAndItsSpeedFollowTheAsymptoteOfStandards5) {
  const models::Model model = testing::model_from_json(sdof(0.0));
  const RunupResult r = run_runup(model, ramp(0.5 * kOmegaN, 1.5 * kOmegaN, kEta));
  const double expected_peak = 1.4672 / std::sqrt(kEta) * kF;
  EXPECT_NEAR(r.shafts[0].peak, expected_peak, kPeakTolerance * expected_peak);
  const double expected_speed = kOmegaN * (1 + 2.157 * std::sqrt(kEta));
  EXPECT_NEAR(r.shafts[0].peak_speed, expected_speed, kSpeedTolerance * expected_speed);
  EXPECT_GT(r.shafts[0].peak_speed, kOmegaN);  // run-up: the peak lies above ω_n
  // One entry per revolution (no engine): Δφ = 2π per entry.
  EXPECT_NEAR(static_cast<double>(r.speeds.size()),
              std::floor((1.5 * 1.5 - 0.5 * 0.5) * kOmegaN * kOmegaN / (2 * ramp(0, 0, kEta).rate) /
                         (2 * M_PI)),
              1.0);
}

TEST(RunupUndamped, RunDownPeaksBelowTheNaturalFrequency) {
  const models::Model model = testing::model_from_json(sdof(0.0));
  const RunupResult r = run_runup(model, ramp(1.5 * kOmegaN, 0.5 * kOmegaN, kEta));
  const double expected_peak = 1.4672 / std::sqrt(kEta) * kF;
  EXPECT_NEAR(r.shafts[0].peak, expected_peak, kPeakTolerance * expected_peak);
  const double expected_speed = kOmegaN * (1 - 2.157 * std::sqrt(kEta));
  EXPECT_NEAR(r.shafts[0].peak_speed, expected_speed, kSpeedTolerance * expected_speed);
  EXPECT_LT(r.shafts[0].peak_speed, kOmegaN);
}

TEST(RunupDamped, AgreesWithAnIndependentRk4IntegrationAndLowersAndShiftsThePeak) {
  // ζ = 2 %: c = 2ζ·sqrt(kJ) = 4 N·m·s/rad; steady resonance peak 1/(2ζ√(1−ζ²)) = 25.01·F.
  const double zeta = 0.02, c = 2 * zeta * std::sqrt(kK * kJ);
  const models::Model model = testing::model_from_json(sdof(c));
  const RunupOptions o = ramp(0.6 * kOmegaN, 1.4 * kOmegaN, kEta);
  const RunupResult r = run_runup(model, o);
  const double t_end = (o.to - o.from) / o.rate;
  // RK4 at dt = 2e-5 s (ω_n·dt = 2e-3): local error (ω dt)^5 ≈ 3e-14, far below the check.
  const std::vector<double> ref =
      testing::sdof_rk4_revolutions({kJ, kK, c, kF}, o.from, o.rate, t_end, 2e-5).half_range;
  ASSERT_GE(ref.size(), r.speeds.size());
  const double ref_peak = *std::max_element(ref.begin(), ref.end());
  // Both sample the same revolutions; CVODE at rtol 1e-7 and its parabolic refinement of the
  // extremes against RK4's step-wise extremes ((ω dt)²/8 = 5e-7): 1e-4 of the peak.
  constexpr double kAgreement = 1e-4;
  double worst = 0;
  for (std::size_t i = 0; i < r.speeds.size(); ++i) {
    worst = std::max(worst, std::abs(r.shafts[0].vibratory_torque[i] - ref[i]));
  }
  EXPECT_LT(worst, kAgreement * ref_peak);
  EXPECT_NEAR(r.shafts[0].peak, ref_peak, kAgreement * ref_peak);
  // The run-up peak is below the steady resonance peak and above ω_n.
  const double steady_peak = kF / (2 * zeta * std::sqrt(1 - zeta * zeta));
  EXPECT_LT(r.shafts[0].peak, 0.95 * steady_peak);
  EXPECT_GT(r.shafts[0].peak_speed, kOmegaN);
}

}  // namespace
}  // namespace torsim::engine
