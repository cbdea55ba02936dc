/// Verification of the time domain's nonlinear elements (shaft "backlash_deg", "characteristic")
/// and transient torque events ("events"): linear limits against the linear model and the
/// frequency domain, energy conservation of undamped nonlinear free vibration, the step response
/// of an oscillator against its closed form, and the loader's checks of the new keys.

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/core/errors.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Engine disc, bull gear, gear mesh ×2 to a rim, the mesh compliance as shaft "mesh" (k = 5e4,
/// referred to the pinion), pinion and pump. `mesh_extra` adds keys to the mesh shaft.
std::string geared(const std::string& mesh_extra) {
  return fmt::format(R"({{"torsim": 1, "name": "gear train",
 "discs": [{{"id": "engine", "inertia": 2.0, "damping": 2}}, {{"id": "bull", "inertia": 0.3}},
           {{"id": "rim", "inertia": 0.002}}, {{"id": "pinion", "inertia": 0.01}},
           {{"id": "pump", "inertia": 0.05}}],
 "shafts": [{{"id": "crank", "from": "engine", "to": "bull", "stiffness": 2e5, "damping": 20}},
            {{"id": "mesh", "from": "rim", "to": "pinion", "stiffness": 5e4, "damping": 1{}}},
            {{"id": "pump_shaft", "from": "pinion", "to": "pump", "stiffness": 2e3, "damping": 0.5}}],
 "gears": [{{"id": "g", "from": "bull", "to": "rim", "speed_ratio": 2.0}}],
 "excitations": [{{"disc": "engine", "order": 2, "amplitude": 300}}],
 "operating": {{"reference_disc": "engine", "speed_min_rpm": 500, "speed_max_rpm": 1500,
                "rated_speed_rpm": 700, "load_disc": "pump"}}}})",
                     mesh_extra);
}

SimulateResult steady(const models::Model& model) {
  SimulateOptions o;
  o.speed = 700 * M_PI / 30;
  o.cycle_tolerance = 1e-6;
  o.time_domain.relative_tolerance = 1e-7;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  return run_simulate(model, o);
}

/// Same model, same integrator: only the integration of the interpolated characteristic
/// differs (rtol 1e-7 → 1e-5 of the half-ranges).
constexpr double kSame = 1e-5;

TEST(NonlinearCoupling, CharacteristicInItsLinearRangeEqualsTheLinearModel) {
  // Table with slope k = 5e4 N·m/rad over ±10° (the response stays within ±1°).
  const double k = 5e4;
  const std::string table =
      fmt::format(R"(, "characteristic": {{"twist_deg": [-10, 0, 10], "torque_nm": [{}, 0, {}]}})",
                  -k * 10 * kDeg, k * 10 * kDeg);
  const models::Model linear = testing::model_from_json(geared(""));
  const models::Model tabulated = testing::model_from_json(geared(table));
  const SimulateResult a = steady(linear), b = steady(tabulated);
  EXPECT_NE(b.solver.counts.jacobian_evaluations, a.solver.counts.jacobian_evaluations);
  const ForcedResult fd = run_forced(linear, {700 * M_PI / 30});
  for (std::size_t i = 0; i < linear.shafts.size(); ++i) {
    EXPECT_NEAR(b.shafts[i].vibratory_torque, a.shafts[i].vibratory_torque,
                kSame * a.shafts[i].vibratory_torque);
    // And the frequency domain (0.1 %, as test_time_domain).
    EXPECT_NEAR(b.shafts[i].vibratory_torque, fd.shafts[i].vibratory_torque[0],
                1e-3 * fd.shafts[i].vibratory_torque[0]);
  }
}

TEST(GearBacklash, VanishingBacklashEqualsTheLinearMeshAndBacklashMakesItHammer) {
  // 1e-6° of play: the dead zone shifts the torque by k·b/2 = 4e-7 N·m, nothing measurable.
  const models::Model linear = testing::model_from_json(geared(""));
  const models::Model tiny = testing::model_from_json(geared(R"(, "backlash_deg": 1e-6)"));
  const SimulateResult a = steady(linear), b = steady(tiny);
  for (std::size_t i = 0; i < linear.shafts.size(); ++i) {
    EXPECT_NEAR(b.shafts[i].vibratory_torque, a.shafts[i].vibratory_torque,
                1e-4 * a.shafts[i].vibratory_torque);
  }
  // 1° of play with no mean load on the pump: the teeth separate and hit again, the mesh torque
  // swings far beyond the linear response (measured ×5); a regression guard of the effect.
  SimulateOptions o;
  o.speed = 700 * M_PI / 30;
  o.duration = 2.0;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  const SimulateResult c =
      run_simulate(testing::model_from_json(geared(R"(, "backlash_deg": 1.0)")), o);
  EXPECT_GT(c.shafts[1].vibratory_torque, 3.0 * a.shafts[1].vibratory_torque);
}

/// Undamped two-disc free vibration through a nonlinear shaft; energy
/// E = ½ΣJθ̇² + V(Δθ), V = ∫T dΔθ in closed form for the piecewise-linear law.
double free_vibration_energy_drift(const std::string& shaft_keys,
                                   const std::function<double(double)>& potential) {
  const std::string text = fmt::format(R"({{"torsim": 1, "name": "two discs",
    "discs": [{{"id": "a", "inertia": 2}}, {{"id": "b", "inertia": 3}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", "stiffness": 6e4{}}}]}})",
                                       shaft_keys);
  const models::Model model = testing::model_from_json(text);
  ShaftLineSystem system(model, {}, SpeedProfile{10.0, 0.0}, 10.0);
  const double twist0 = 2.0 * kDeg;
  const std::vector<double> y0{0.6 * twist0, 0.0, -0.4 * twist0, 0.0};  // J1·θ1 + J2·θ2 = 0
  auto energy = [&](std::span<const double> y) {
    return 0.5 * (2 * y[1] * y[1] + 3 * y[3] * y[3]) + potential(y[0] - y[2]);
  };
  integrators::IntegratorOptions o;
  o.relative_tolerance = 1e-9;
  o.absolute_tolerance = {1e-12, 1e-10, 1e-12, 1e-10};
  integrators::Integrator integrator(system, 0.0, y0, o);
  const double e0 = energy(y0);
  integrator.advance_to(0.5);  // ≈ 14 periods of the linear two-disc mode (28 Hz)
  return std::abs(energy(integrator.state()) - e0) / e0;
}

/// BDF with rtol 1e-9 over ~14 periods, with kinks in the force law: 1e-5 of E.
constexpr double kEnergy = 1e-5;

TEST(NonlinearEnergy, UndampedFreeVibrationConservesEnergy) {
  // Stiffening: slope k up to 1°, 3k beyond.
  const double k = 6e4, d1 = 1.0 * kDeg;
  const std::string table = fmt::format(
      R"(, "characteristic": {{"twist_deg": [-5, -1, 0, 1, 5], "torque_nm": [{}, {}, 0, {}, {}]}})",
      -k * d1 - 3 * k * 4 * kDeg, -k * d1, k * d1, k * d1 + 3 * k * 4 * kDeg);
  auto stiffening = [&](double x) {
    const double a = std::abs(x);
    return a <= d1 ? 0.5 * k * a * a
                   : 0.5 * k * d1 * d1 + k * d1 * (a - d1) + 1.5 * k * std::pow(a - d1, 2);
  };
  EXPECT_LT(free_vibration_energy_drift(table, stiffening), kEnergy);
  // Backlash 1°: V = ½k(|Δθ| − b/2)² outside the dead zone.
  const double half = 0.5 * kDeg;
  auto play = [&](double x) {
    return std::abs(x) <= half ? 0.0 : 0.5 * k * std::pow(std::abs(x) - half, 2);
  };
  EXPECT_LT(free_vibration_energy_drift(R"(, "backlash_deg": 1.0)", play), kEnergy);
}

TEST(TransientEvents, RampedStepOnAnOscillatorPeaksAtItsClosedForm) {
  // Disc J = 1 on k = 1e4 to ground (ω = 100 rad/s), torque ramped 0 → T0 over τ = 10 ms at
  // t = 0.2 s, then held. Closed form after the ramp: x = T0/k·[1 − sin(ωτ/2)/(ωτ/2)·cos(…)],
  // so the shaft-torque peak is T0·(1 + sin(ωτ/2)/(ωτ/2)) = 1.95885·T0 (ωτ/2 = 0.5).
  const double t0 = 500.0, tau = 0.01;
  const std::string text = fmt::format(R"({{"torsim": 1, "name": "step",
    "discs": [{{"id": "d", "inertia": 1}}],
    "shafts": [{{"id": "s", "from": "d", "to": "ground", "stiffness": 1e4}}],
    "excitations": [{{"disc": "d", "order": 1, "amplitude": 0}}],
    "events": [{{"disc": "d", "start_s": 0.2, "time_s": [0, {}], "torque_nm": [0, {}]}}]}})",
                                       tau, t0);
  const models::Model model = testing::model_from_json(text);
  SimulateOptions o;
  o.speed = 50.0;
  o.duration = 1.0;
  o.time_domain.relative_tolerance = 1e-8;
  const SimulateResult r = run_simulate(model, o);
  const double x = 0.5 * 100.0 * tau;
  const double expected = t0 * (1 + std::sin(x) / x);
  // 256 samples per revolution at 50 rad/s: the sampled peak is low by ≤ (ω·Δt)²/8 = 1e-4.
  EXPECT_NEAR(r.shafts[0].peak_torque, expected, 2e-4 * expected);
  // Events need a duration.
  o.duration = 0;
  EXPECT_THROW(run_simulate(model, o), InputError);
}

void expect_input_error(const std::string& text, const std::string& path) {
  try {
    testing::model_from_json(text);
    FAIL() << "expected InputError at " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.json_path(), path) << e.what();
  }
}

TEST(NonlinearKeys, LoaderRejectsBadCharacteristicsBacklashAndEvents) {
  expect_input_error(
      geared(R"(, "characteristic": {"twist_deg": [-1, 0, 1], "torque_nm": [-5, 0, -1]})"),
      "/shafts/1/characteristic/torque_nm/2");
  expect_input_error(
      geared(R"(, "characteristic": {"twist_deg": [-1, 0, 1], "torque_nm": [-5, 1, 6]})"),
      "/shafts/1/characteristic/torque_nm");
  expect_input_error(geared(R"(, "backlash_deg": -1)"), "/shafts/1/backlash_deg");
  const std::string event = R"({"torsim": 1, "name": "e", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 1e4}],
    "events": [{"disc": "d", "start_s": 0, "time_s": [0.1, 0.2], "torque_nm": [0, 1]}]})";
  expect_input_error(event, "/events/0/time_s/0");
  const std::string unknown = R"({"torsim": 1, "name": "e", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 1e4}],
    "events": [{"disc": "x", "start_s": 0, "time_s": [0, 0.2], "torque_nm": [0, 1]}]})";
  expect_input_error(unknown, "/events/0/disc");
}

}  // namespace
}  // namespace torsim::engine
