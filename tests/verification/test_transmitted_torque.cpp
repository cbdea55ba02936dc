/// Verification of the time domain's transmitted torque (engine/analysis/time/time_domain.hpp,
/// ShaftLineSystem::outputs; docs/time-domain.md "Transmitted torque"): T = k·Δθ + c·Δθ̇ + the
/// element's share of the loss-factor damping, against the frequency domain's
/// (k(1 + iη) + iωc)·Δθ̂ of a two-disc line driven by one harmonic, whose Δθ̂ is solved in closed
/// form here (not by torsim's forced response): a viscous coupling (c only), a rubber coupling
/// with relative damping ψ (η = ψ/2π = 0.16) and a viscous damper of stiffness 0, at the
/// prescribed excitation angle (the linear model of the frequency domain).

#include <cmath>
#include <complex>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using Complex = std::complex<double>;
using models::Model;

// The line: disc a (J_a), excited by A·cos(φ); "viscous" a → b (k1, c1); "rubber" b → ground
// (k2, η); "damper" a → ground (stiffness 0, c3).
constexpr double kJa = 1.0, kJb = 0.5;
constexpr double kK1 = 2e5, kC1 = 60.0;
constexpr double kK2 = 4e4, kEta = 0.16;
constexpr double kC3 = 15.0;
constexpr double kAmplitude = 100.0;

std::string line_json() {
  return fmt::format(R"({{"torsim": 1, "name": "couplings",
    "discs": [{{"id": "a", "inertia": {}}}, {{"id": "b", "inertia": {}}}],
    "shafts": [
      {{"id": "viscous", "from": "a", "to": "b", "stiffness": {}, "damping": {}}},
      {{"id": "rubber", "from": "b", "to": "ground", "stiffness": {}, "relative_damping": {:.17g}}},
      {{"id": "damper", "from": "a", "to": "ground", "stiffness": 0, "damping": {}}}],
    "excitations": [{{"disc": "a", "order": 1, "amplitude": {}}}],
    "operating": {{"reference_disc": "a", "speed_min_rpm": 300, "speed_max_rpm": 3000,
                  "rated_speed_rpm": 1500}},
    "limits": {{"couplings": {{"viscous": {{"tkw_nm": 1e4}}, "rubber": {{"tkw_nm": 1e4}}}}}}}})",
                     kJa, kJb, kK1, kC1, kK2, 2.0 * M_PI * kEta, kC3, kAmplitude);
}

/// Frequency-domain amplitudes |T̂| of the three shafts at ω: (K + iH − ω²M + iωC)θ̂ = F̂ with
/// F̂ = (A, 0) (docs/notation.md; the 2 × 2 system solved directly), then per shaft
/// T̂ = (k(1 + iη) + iωc)·Δθ̂ (transmitted) and k·Δθ̂ (elastic).
struct Expected {
  double transmitted[3];
  double elastic[3];
};

Expected closed_form(double w) {
  Eigen::Matrix2cd z;
  const Complex k1(kK1, w * kC1), k2(kK2 * 1.0, kK2 * kEta), k3(0.0, w * kC3);
  z << k1 + k3 - w * w * kJa, -k1, -k1, k1 + k2 - w * w * kJb;
  const Eigen::Vector2cd theta = z.partialPivLu().solve(Eigen::Vector2cd(kAmplitude, 0.0));
  const Complex twist[3] = {theta[0] - theta[1], theta[1], theta[0]};
  const Complex dynamic[3] = {k1, k2, k3};
  const double stiffness[3] = {kK1, kK2, 0.0};
  Expected e{};
  for (int i = 0; i < 3; ++i) {
    e.transmitted[i] = std::abs(dynamic[i] * twist[i]);
    e.elastic[i] = stiffness[i] * std::abs(twist[i]);
  }
  return e;
}

/// Natural frequency of mode 1 (the discs on the rubber coupling), undamped.
double first_natural_frequency() {
  Eigen::Matrix2d k, m;
  k << kK1, -kK1, -kK1, kK1 + kK2;
  m << kJa, 0, 0, kJb;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> eig(k, m);
  return std::sqrt(eig.eigenvalues()[0]);
}

/// The coupling limits of line_json() (its transmitted torques are reported).
std::set<std::string> line_couplings() {
  return models::limited_couplings(testing::study_from_json(line_json()).limits);
}

SimulateResult simulate(const Model& model, double w, double hysteretic_frequency) {
  SimulateOptions o;
  o.time_domain.limited_couplings = line_couplings();
  o.speed = w;
  o.cycle_tolerance = 1e-6;
  o.time_domain.relative_tolerance = 1e-8;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  o.time_domain.hysteretic_frequency = hysteretic_frequency;
  return run_simulate(model, o);
}

TEST(TransmittedTorque, ReportedForDampedCouplingsWithLimitsAndViscousDampers) {
  // Both couplings have coupling limits, the damper has stiffness 0 (docs/notation.md).
  const Model model = testing::model_from_json(line_json());
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    EXPECT_TRUE(reports_transmitted_torque(model, s, line_couplings())) << model.shafts[s].id;
  }
  // shaftline80: every shaft is damped, none has coupling limits or stiffness 0: none. With
  // limits on its flexible coupling that one; not the FE line shaft (70 elements, not lumped).
  nlohmann::json j = nlohmann::json::parse(
      testing::read_file(testing::source_dir() + "/bench/models/shaftline80.json"));
  const Model plain = testing::model_from_json(j.dump());
  for (std::size_t s = 0; s < plain.shafts.size(); ++s)
    EXPECT_FALSE(reports_transmitted_torque(plain, s, {})) << plain.shafts[s].id;
  j["limits"]["couplings"]["flexible_coupling"] = {{"tkw_nm", 5000}};
  j["limits"]["couplings"]["line_shaft"] = {{"tkw_nm", 5000}};
  const Model limited = testing::model_from_json(j.dump());
  const std::set<std::string> couplings =
      models::limited_couplings(testing::study_from_json(j.dump()).limits);
  for (std::size_t s = 0; s < limited.shafts.size(); ++s) {
    EXPECT_EQ(reports_transmitted_torque(limited, s, couplings),
              limited.shafts[s].id == "flexible_coupling")
        << limited.shafts[s].id;
  }
}

TEST(TransmittedTorque, NonlinearShaftKeepsItsCharacteristicPlusItsDamping) {
  // A shaft with backlash b (dead zone ±b/2, then k): T = k·(Δθ − b/2) + c·Δθ̇ at a state set
  // by hand (hand value: 1e4·(0.03 − π/360) + 5·3 = 227.73 N·m; elastic part 212.73 N·m).
  const Model model = testing::model_from_json(R"({"torsim": 1, "name": "play",
    "discs": [{"id": "a", "inertia": 1.0}, {"id": "b", "inertia": 2.0}],
    "shafts": [{"id": "play", "from": "a", "to": "b", "stiffness": 1e4, "backlash_deg": 1,
                "damping": 5}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 10}],
    "operating": {"speed_min_rpm": 300, "speed_max_rpm": 3000, "rated_speed_rpm": 1500},
    "limits": {"couplings": {"play": {"tkmax_nm": 1e4}}}})");
  TimeDomainOptions options;
  options.limited_couplings = {"play"};  // its "limits"
  ShaftLineSystem system(model, options, SpeedProfile{100.0, 0.0}, 100.0);
  ASSERT_EQ(system.transmitted_shafts(), std::vector<int>{0});
  const std::vector<double> y{0.03, 2.0, 0.0, -1.0};  // (q_a, q̇_a, q_b, q̇_b)
  std::vector<double> signals(system.signal_count());
  system.outputs(0.0, y.data(), nullptr, signals);
  const double elastic = 1e4 * (0.03 - M_PI / 360.0);
  EXPECT_NEAR(signals[0], elastic, 1e-9 * elastic);
  EXPECT_NEAR(signals[1 + 2 * 2], elastic + 5.0 * 3.0, 1e-9 * elastic);
}

TEST(TransmittedTorque, EquivalentViscousAtTheExcitationFrequencyIsTheFrequencyDomainExactly) {
  // With --hysteretic-frequency-hz at the excitation frequency the time-domain model
  // (c_eq = ηk/ω) is the frequency domain's k(1 + iη) at that frequency, so the transmitted
  // torques agree to the integration error. Measured at rtol 1e-8: −1.7e-6 at the resonance
  // ω1, ≤ 2.4e-7 at 0.6 ω1 and 2.5 ω1 (transmitted and elastic alike).
  const Model model = testing::model_from_json(line_json());
  const double w1 = first_natural_frequency();
  for (const double w : {w1, 0.6 * w1, 2.5 * w1}) {
    const SimulateResult r = simulate(model, w, w);
    ASSERT_TRUE(r.converged);
    const Expected e = closed_form(w);
    for (int i = 0; i < 3; ++i) {
      const ShaftSteady& s = r.shafts[static_cast<std::size_t>(i)];
      const std::string& id = model.shafts[static_cast<std::size_t>(i)].id;
      EXPECT_NEAR(s.transmitted_torque, e.transmitted[i], 5e-6 * e.transmitted[i])
          << id << " at ω/ω1 = " << w / w1;
      EXPECT_NEAR(s.vibratory_torque, e.elastic[i], 5e-6 * e.transmitted[i])
          << id << " at ω/ω1 = " << w / w1;
    }
  }
}

TEST(TransmittedTorque, ViscousDamperOfStiffnessZeroTransmitsItsDampingTorque) {
  // k = 0: the elastic torque is 0, the transmitted one c·|θ̇_a| = c·ω·|θ̂_a| (closed form).
  const Model model = testing::model_from_json(line_json());
  const double w = 0.6 * first_natural_frequency();
  const SimulateResult r = simulate(model, w, w);
  const ShaftSteady& damper = r.shafts[2];
  EXPECT_EQ(damper.vibratory_torque, 0.0);
  EXPECT_GT(damper.transmitted_torque, 0.0);
  const double expected = closed_form(w).transmitted[2];
  EXPECT_NEAR(damper.transmitted_torque, expected, 1e-6 * expected);
}

TEST(TransmittedTorque, ModalLossFactorShareMatchesTheHystereticTorqueAtResonance) {
  // The default (modal) representation of the loss factor. Its damping is viscous per mode
  // (c_r = η_r ω_r), so the element's share (8) is iηk·Δθ̂ weighted by ω/ω_r per mode: exact
  // for the resonant mode at its resonance, smaller below it, larger above it; in the
  // magnitude of k·Δθ + T_η (a quadrature part) that is second order, (η²/2)(ρ² − 1)
  // (docs/time-domain.md "Transmitted torque"). Measured at rtol 1e-8 against the closed
  // form (k(1 + iη) + iωc)·Δθ̂ (TD/FD − 1; the response itself carries the representation's
  // error of (2), the viscous coupling and the damper show it alone):
  //   ω1:       viscous −0.16 %, rubber −0.34 %, damper −0.10 %; the rubber's transmitted/
  //             elastic 1.011756 against |1 + iη| = 1.012719 (mode 2's quasi-static part
  //             weighted by ω1/ω2 = 0.19);
  //   0.6 ω1:   +0.52 %, −0.33 %, +0.63 %; rubber ratio 1.004477 (|1 + 0.6iη| = 1.004597);
  //   2.5 ω1:   +0.03 %, +2.66 %, +0.10 %; rubber ratio 1.042903 (mode 1 above its resonance
  //             damped 2.5 × the hysteretic value, as in the integrated model).
  const Model model = testing::model_from_json(line_json());
  const double w1 = first_natural_frequency();
  struct Case {
    double ratio, tolerance;
  };
  for (const Case c : {Case{1.0, 0.005}, Case{0.6, 0.01}, Case{2.5, 0.03}}) {
    const double w = c.ratio * w1;
    const SimulateResult r = simulate(model, w, 0.0);
    ASSERT_TRUE(r.converged);
    const Expected e = closed_form(w);
    for (int i = 0; i < 3; ++i) {
      const ShaftSteady& s = r.shafts[static_cast<std::size_t>(i)];
      EXPECT_NEAR(s.transmitted_torque, e.transmitted[i], c.tolerance * e.transmitted[i])
          << model.shafts[static_cast<std::size_t>(i)].id << " at ω/ω1 = " << c.ratio;
    }
    const ShaftSteady& rubber = r.shafts[1];
    const double ratio = rubber.transmitted_torque / rubber.vibratory_torque;
    if (c.ratio == 1.0) {
      EXPECT_NEAR(ratio, std::hypot(1.0, kEta), 1.5e-3);
    } else if (c.ratio == 0.6) {
      EXPECT_NEAR(ratio, std::hypot(1.0, 0.6 * kEta), 5e-4);
    }
  }
}

}  // namespace
}  // namespace torsim::engine
