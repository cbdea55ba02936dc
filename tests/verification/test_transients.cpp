/// Verification of event-only transients and initial states of the time domain
/// (engine/analysis/time/time_domain.hpp, scenario keys `events` and `initial`): a line without
/// engine and excitations runs `simulate --duration` without a speed, and a scenario can start from
/// given disc angles and speeds. Closed forms of the single-degree-of-freedom oscillator J θ̈ + c θ̇
/// + k θ = T(t): step response and free decay.

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/time/time_domain.hpp"
#include "models/core/errors.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

/// Integration at rtol 1e-8 against closed forms: the error of the sampled, parabola-refined
/// peak (32 samples per period: ≈ (2π/32)⁴/24 ≈ 6e-5 of the amplitude) dominates.
constexpr double kPeak = 2e-4;
/// CSV values carry 6 significant digits.
constexpr double kCsv = 2e-5;

/// J = 1 kg·m² on k = 1e4 N·m/rad to ground (ω_n = 100 rad/s) with viscous c = 2ζ√(kJ), ζ = 0.05.
std::string sdof(const std::string& extra) {
  return R"({"torsim": 1, "name": "sdof",
    "discs": [{"id": "d", "inertia": 1.0}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 1e4, "damping": 10}])" +
         extra + "}";
}

SimulateOptions transient(double duration, std::ostream* csv = nullptr) {
  SimulateOptions o;
  o.duration = duration;
  o.csv = csv;
  o.time_domain.relative_tolerance = 1e-8;
  return o;
}

TEST(EventTransient, StepResponseOfAnOscillatorWithoutSpeed) {
  // A step of T0 = 500 N·m at 10 ms (ramped over 1 µs, ω_n·1 µs = 1e-4: its effect on the peak
  // is of order (1e-4)² and below). Closed form: the spring torque peaks at
  // T0·(1 + exp(−ζπ/√(1 − ζ²))) = 500·(1 + exp(−0.157276)) = 500·1.854469 = 927.2339 N·m.
  const models::Model m = testing::model_from_json(sdof(R"(,
    "events": [{"disc": "d", "start_s": 0.01, "time_s": [0, 1e-6], "torque_nm": [0, 500]}])"));
  SimulateOptions o = transient(0.2);
  o.initial = InitialState::kRest;
  const SimulateResult r = run_simulate(m, o);
  EXPECT_EQ(r.speed, 0.0);
  EXPECT_EQ(r.cycles, 0);
  EXPECT_DOUBLE_EQ(r.duration, 0.2);
  const double zeta = 10.0 / (2.0 * std::sqrt(1e4));
  const double expected =
      500.0 * (1.0 + std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)));
  EXPECT_NEAR(expected, 927.2339, 1e-4);
  EXPECT_NEAR(r.shafts[0].peak_torque, expected, kPeak * expected);
  // 32 samples per period of ω_n (the exact highest frequency of one disc).
  EXPECT_NEAR(r.sample_interval, 2 * std::numbers::pi / (32 * 100.0), 1e-15);
}

TEST(EventTransient, FreeDecayFromAnInitialAngle) {
  // θ(0) = 0.02 rad, θ̇(0) = 0: θ(t) = θ0·e^{−ζω t}(cos ω_d t + ζ/√(1−ζ²)·sin ω_d t), the spring
  // torque k·θ in the CSV at every sample. An event of zero torque makes it a transient run.
  std::stringstream csv;
  const models::Model m = testing::model_from_json(sdof(R"(,
    "events": [{"disc": "d", "start_s": 0, "time_s": [0, 1], "torque_nm": [0, 0]}],
    "initial": {"angles_rad": {"d": 0.02}})"));
  SimulateOptions o = transient(0.3, &csv);
  o.initial = InitialState::kScenario;
  run_simulate(m, o);
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);
  const double wn = 100, zeta = 0.05, wd = wn * std::sqrt(1 - zeta * zeta);
  int rows = 0;
  while (std::getline(in, line)) {
    double t = 0, torque = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &t, &torque), 2);
    const double theta = 0.02 * std::exp(-zeta * wn * t) *
                         (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    ASSERT_NEAR(torque, 1e4 * theta, kCsv * 1e4 * 0.02) << "t = " << t;
    ++rows;
  }
  EXPECT_GT(rows, 150);
}

TEST(EventTransient, InitialSpeedOfAFreeFreePairKeepsTheMomentum) {
  // Two discs (J 2 and 3 kg·m²) on a spring, no damping, no rotation; disc a starts at 1 rad/s,
  // disc b (not named) at rest.
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "pair",
    "discs": [{"id": "a", "inertia": 2.0}, {"id": "b", "inertia": 3.0}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 6e3}],
    "events": [{"disc": "a", "start_s": 0, "time_s": [0, 1], "torque_nm": [0, 0]}],
    "initial": {"speeds_rad_s": {"a": 1.0}}})");
  SimulateOptions o = transient(0.5);
  o.initial = InitialState::kScenario;
  const SimulateResult r = run_simulate(m, o);
  // Cyclic irregularity is undefined at rest (no mean speed): NaN, written as null.
  EXPECT_TRUE(std::isnan(r.discs[1].cyclic_irregularity));
  // The twist r = θ_a − θ_b obeys r̈ = −ω² r, ω² = k(1/J_a + 1/J_b) = 6e3·5/6 = 5000, with
  // r(0) = 0, ṙ(0) = 1 rad/s: r = sin(ωt)/ω, so the spring torque peaks at k/ω = 84.8528 N·m.
  const double w = std::sqrt(6e3 * (1.0 / 2 + 1.0 / 3));
  const double expected = 6e3 / w;
  EXPECT_NEAR(expected, 84.8528, 1e-4);
  EXPECT_NEAR(r.shafts[0].peak_torque, expected, kPeak * expected);
}

TEST(EventTransient, InitialStateCompletesFeNodesAndZeroInertiaDiscsStatically) {
  // Disc a (named, 0.01 rad) — a 4-element FE shaft of two sections — hub (inertia 0, not
  // named) — spring 2e5 — disc b (not named: at rest). The FE inner nodes and the hub take their
  // static positions between a and b: every element of the path carries the same torque,
  // k_series·0.01 with 1/k_series = Σ 1/k_e (statics of a series chain; k_e from the model).
  // With the FE shaft in full: to rounding of the sparse solve (1e-9). Craig–Bampton reduced
  // (modal coordinates 0: the constraint modes are the same static shape), the output recovery
  // adds R_a·q̈, the omitted modes' quasi-static response to the inertia loads of the initial
  // acceleration (the spring pulls the line at t = 0): measured up to 4.6e-5, bounded 1e-4.
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "static start",
    "discs": [{"id": "a", "inertia": 2.0}, {"id": "hub", "inertia": 0}, {"id": "b", "inertia": 3.0}],
    "shafts": [{"id": "line", "from": "a", "to": "hub", "distributed_inertia": true, "elements": 4,
                "sections": [{"length_mm": 600, "outer_diameter_mm": 60},
                             {"length_mm": 400, "outer_diameter_mm": 80, "inner_diameter_mm": 40}]},
               {"id": "spring", "from": "hub", "to": "b", "stiffness": 2e5}],
    "events": [{"disc": "a", "start_s": 0, "time_s": [0, 1], "torque_nm": [0, 0]}],
    "initial": {"angles_rad": {"a": 0.01}}})");
  double flexibility = 0;
  for (const models::Element& e : m.elements) flexibility += 1.0 / e.k;
  const double expected = 0.01 / flexibility;
  for (const bool reduce : {false, true}) {
    TimeDomainOptions td;
    td.fe_reduction = reduce;
    ShaftLineSystem system(m, td, SpeedProfile{0.0, 0.0}, 1e4);  // outputs() works in its scratch
    std::vector<double> y0, scale;
    system.steady_state(y0, scale);
    system.initial_state(y0, scale);
    // Signals: element torques, then disc angles (ShaftLineSystem::outputs); ẏ from rhs().
    std::vector<double> signals(system.signal_count());
    system.outputs(0.0, y0.data(), nullptr, signals);
    const double* torque = signals.data();
    const double* angle = torque + m.elements.size();
    EXPECT_NEAR(angle[0], 0.01, 1e-15);
    EXPECT_EQ(angle[2], 0.0);
    const double tolerance = reduce ? 1e-4 : 1e-9;
    for (std::size_t e = 0; e < m.elements.size(); ++e) {
      EXPECT_NEAR(torque[e], expected, tolerance * expected)
          << "element " << e << ", reduced " << reduce;
    }
  }
}

TEST(EventTransient, GearConnectedDiscsNeedConsistentInitialValues) {
  // a drives b through a 2:1 gear (ω_b = 2 ω_a, opposite sense): b's initial angle must be
  // −2 × a's. Given +2 × instead: bad input naming /initial/angles_rad/b.
  const std::string text = R"({"torsim": 1, "name": "geared",
    "discs": [{"id": "a", "inertia": 2.0}, {"id": "b", "inertia": 0.5}, {"id": "c", "inertia": 1}],
    "shafts": [{"id": "s", "from": "b", "to": "c", "stiffness": 6e3}],
    "gears": [{"id": "g", "from": "a", "to": "b", "speed_ratio": 2}],
    "events": [{"disc": "a", "start_s": 0, "time_s": [0, 1], "torque_nm": [0, 0]}],
    "initial": {"angles_rad": {"a": 0.01, "b": 0.02}}})";
  try {
    testing::model_from_json(text);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/initial/angles_rad/"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.02"), std::string::npos) << e.what();
  }
  std::string good = text;
  good.replace(good.find("\"b\": 0.02"), 9, "\"b\": -0.02");
  EXPECT_NO_THROW(testing::model_from_json(good));
}

/// A geared spring–inertia train (after Modelica.Mechanics.Rotational.Examples.First: J1 = 1
/// driven, a 10:1 reduction, J2 = 2, spring 1e4 N·m/rad, J3 = 3 with a damper of 10 N·m·s/rad to
/// ground) driven by a sine torque of 10 N·m at 5 Hz given as an event (piecewise linear, 200
/// points per period), turning at `rpm` with a negligible generic excitation (1e-6 N·m) so that
/// the actual-angle mode applies.
models::Model geared_sine_train() {
  std::string times, torques;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    times += fmt::format("{}{:.6g}", k ? ", " : "", t);
    torques += fmt::format("{}{:.12g}", k ? ", " : "", 10 * std::sin(2 * std::numbers::pi * 5 * t));
  }
  return testing::model_from_json(R"({"torsim": 1, "name": "geared train",
    "discs": [{"id": "j1", "inertia": 1}, {"id": "j2", "inertia": 2},
              {"id": "j3", "inertia": 3, "damping": 10}],
    "shafts": [{"id": "spring", "from": "j2", "to": "j3", "stiffness": 1e4}],
    "gears": [{"id": "gear", "from": "j1", "to": "j2", "speed_ratio": 0.1}],
    "excitations": [{"disc": "j1", "order": 1, "amplitude": 1e-6}],
    "events": [{"disc": "j1", "start_s": 0, "time_s": [)" +
                                  times + "], \"torque_nm\": [" + torques + R"(]}],
    "operating": {"reference_disc": "j1", "speed_min_rpm": 100, "speed_max_rpm": 1000,
                  "rated_speed_rpm": 600}})");
}

TEST(EventTransient, EventResponseDoesNotDependOnTheNumericalGovernor) {
  // With the excitation negligible, the event response at actual crank angles must be the
  // linear (prescribed-angle) one: before, the weak governor of the actual-angle mode acted on
  // the rigid-body motion the event causes (+12.6 % on such a train's peak at 600 rpm).
  // Tolerance 1e-3 (issue requirement 0.1 %); both at rtol 1e-8.
  const models::Model m = geared_sine_train();
  for (const double rpm : {150.0, 600.0}) {
    SimulateOptions o = transient(2.0);
    o.speed = rpm * std::numbers::pi / 30;
    o.time_domain.excitation_angle = ExcitationAngle::kActual;
    const SimulateResult actual = run_simulate(m, o);
    o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
    const SimulateResult linear = run_simulate(m, o);
    const double p = linear.shafts[0].peak_torque;
    EXPECT_NEAR(actual.shafts[0].peak_torque, p, 1e-3 * p) << rpm << " rpm";
  }
}

TEST(EventTransient, EventOnlyRunNeedsADuration) {
  const models::Model m = testing::model_from_json(sdof(R"(,
    "events": [{"disc": "d", "start_s": 0.01, "time_s": [0, 1e-3], "torque_nm": [0, 500]}])"));
  EXPECT_THROW(run_simulate(m, SimulateOptions{}), InputError);
}

}  // namespace
}  // namespace torsim::engine
