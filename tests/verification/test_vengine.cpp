/// \file
/// Verification of V-engines (several banks; models/engine_cylinders.hpp,
/// excitation/engine_excitation.hpp) against hand computations and closed forms:
///  - the throw resultants of one order: the phasor sum of the throw's cylinders, T̂_q·Σ e^{−iqδ}
///    (docs/references.md §4.6, §4.7), for a 90° V4 and for the shipped V12;
///  - the reciprocating inertia torque of a bank-B cylinder: the in-line slider crank (written out
///    here, docs/references.md §4.1) at the crank angle less its TDC angle, and its first- and
///    second-order harmonics from the series of §4.2;
///  - a V-engine whose bank B has bank A's timing (bank angle 0) excites exactly twice the
///    single-bank engine;
///  - misfire by name: "B3" and "A3" differ, each the hand phasor sum less that cylinder;
///  - the time domain against the frequency domain on the V12 at one speed (viscous damping, the
///    pattern of tests/verification/test_time_domain.cpp).

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/units.hpp"
#include "models/model.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using cplx = std::complex<double>;
using Json = nlohmann::json;
constexpr double kDeg = units::kDegToRad;
constexpr double kPi = units::kPi;

/// Phasor sums and products of exact inputs: only rounding separates program and hand.
constexpr double kRounding = 1e-12;
/// §4.2's table gives the inertia-torque coefficients to 6 digits (±5e-7 absolute on values
/// of 0.06–0.5): relative 1e-5 holds them.
constexpr double kTableDigits = 1e-5;
/// Time domain against frequency domain, viscous damping: the project's agreement goal
/// (tests/verification/test_time_domain.cpp kAgreement, 0.1 %).
constexpr double kAgreement = 1e-3;

/// 90° V4, four-stroke, throws t1 (0°) and t2 (180°): A1 0°, A2 540°, B1 450°, B2 270°
/// (B = throw + 90° mod 360°). Bore 100 mm, stroke 100 mm (r = 0.05 m, A_p = 7.853982e-3 m²),
/// con-rod 200 mm (λ = 0.25). Gas torque by two tangential harmonics, no reciprocating mass
/// (the inertia torque is tested on its own below).
const char* const kV4 = R"({"torsim": 1, "name": "V4",
  "discs": [{"id": "t1", "inertia": 0.03}, {"id": "t2", "inertia": 0.03},
            {"id": "fw", "inertia": 5.0}],
  "shafts": [{"id": "s12", "from": "t1", "to": "t2", "stiffness": 2e6},
             {"id": "s2f", "from": "t2", "to": "fw", "stiffness": 1e6}],
  "engine": {"throws": ["t1", "t2"],
             "banks": [{"name": "A", "angle_deg": 0}, {"name": "B", "angle_deg": 90}],
             "firing_angles_deg": {"A1": 0, "A2": 540, "B1": 450, "B2": 270},
             "bore_mm": 100, "stroke_mm": 100, "conrod_length_mm": 200,
             "tangential_harmonics": [{"order": 0.5, "amplitude_bar": 2.0, "phase_deg": 30},
                                      {"order": 1, "amplitude_bar": 3.0}]},
  "operating": {"reference_disc": "t1", "speed_min_rpm": 1000, "speed_max_rpm": 2000,
                "rated_speed_rpm": 1500}})";

std::string v12_text() {
  return testing::read_file(testing::source_dir() + "/scenarios/genset_v12_gas.json");
}

/// The load of reference order q on disc d.
cplx load_at(const std::vector<excitation::OrderLoad>& loads, double q, int d) {
  for (const excitation::OrderLoad& l : loads) {
    if (std::abs(l.order - q) < 1e-12) return l.disc_torque[static_cast<std::size_t>(d)];
  }
  ADD_FAILURE() << "order " << q << " missing";
  return {};
}

void expect_phasor(cplx actual, cplx expected, double tolerance, const std::string& what) {
  EXPECT_NEAR(actual.real(), expected.real(), tolerance * std::abs(expected)) << what;
  EXPECT_NEAR(actual.imag(), expected.imag(), tolerance * std::abs(expected)) << what;
}

int cylinder_number(const models::Model& m, const std::string& name) {
  for (const models::CylinderData& c : m.cylinders) {
    if (c.name == name) return c.number;
  }
  ADD_FAILURE() << "no cylinder " << name;
  return 0;
}

TEST(VEngineThrowResultants, V4HandPhasorSums) {
  // Hand computation (docs/references.md §4.6: cylinder j's order-q torque T̂_q e^{−iqδ_j}; a
  // throw carries the sum over its cylinders). Tangential harmonic torque T_q = p_q·A_p·r:
  //   A_p·r = π/4·0.1²·0.05 = 3.9269908e-4 m³
  //   order 0.5: T = 2 bar → 2e5·3.9269908e-4 = 78.539816 N·m at phase 30°
  //   order 1:   T = 3 bar → 117.80972 N·m at phase 0°
  // Throw 1 (A1 δ = 0°, B1 δ = 450°):
  //   q = 0.5: e^{i30°}(1 + e^{−i225°}) = e^{i30°}(0.29289 + 0.70711i):
  //            |1 + e^{−i225°}| = 2|cos 112.5°| = 0.76537, arg 67.5° → 60.112 N·m at 97.5°
  //   q = 1:   1 + e^{−i450°} = 1 − i → √2·117.80972 = 166.6081 N·m at −45°
  // Throw 2 (A2 δ = 540°, B2 δ = 270°):
  //   q = 0.5: e^{−i270°} + e^{−i135°} = i + (−0.70711 − 0.70711i) = −0.70711 + 0.29289i:
  //            0.76537 at 157.5°, +30° → 60.112 N·m at 187.5° (= −172.5°)
  //   q = 1:   e^{−i540°} + e^{−i270°} = −1 + i → 166.6081 N·m at 135°
  const models::Model m = testing::model_from_json(kV4);
  const excitation::EngineExcitation e(m);
  ASSERT_EQ(e.cylinder_count(), 4);
  const double ar = kPi / 4 * 0.1 * 0.1 * 0.05;
  const double t05 = 2e5 * ar, t1 = 3e5 * ar;
  const double half = 2 * std::abs(std::cos(112.5 * kDeg));  // |1 + e^{−i225°}|
  const std::vector<excitation::OrderLoad> loads =
      e.harmonic_loads(1500 * kPi / 30, std::vector<int>{});
  expect_phasor(load_at(loads, 0.5, 0), std::polar(t05 * half, 97.5 * kDeg), kRounding,
                "throw 1, order 0.5");
  expect_phasor(load_at(loads, 1.0, 0), std::polar(t1 * std::sqrt(2.0), -45 * kDeg), kRounding,
                "throw 1, order 1");
  expect_phasor(load_at(loads, 0.5, 1), std::polar(t05 * half, 187.5 * kDeg), kRounding,
                "throw 2, order 0.5");
  expect_phasor(load_at(loads, 1.0, 1), std::polar(t1 * std::sqrt(2.0), 135 * kDeg), kRounding,
                "throw 2, order 1");
  // The numbers written out above, to their digits.
  EXPECT_NEAR(std::abs(load_at(loads, 0.5, 0)), 60.112, 1e-3);
  EXPECT_NEAR(std::abs(load_at(loads, 1.0, 1)), 166.6081, 1e-4);
  // torsim excitation's per-throw table is the same load (ThrowHarmonics).
  const excitation::ThrowHarmonics th =
      e.throw_harmonics(1500 * kPi / 30, std::vector<int>{}, m.throw_discs);
  ASSERT_EQ(th.orders.front(), 0.5);
  EXPECT_EQ(th.total[1][0], load_at(loads, 0.5, 1));
  EXPECT_EQ(th.total[0][1], load_at(loads, 1.0, 0));
}

TEST(VEngineThrowResultants, V12OrderOnePointFiveOnThrowOne) {
  // scenarios/genset_v12_gas.json, order 1.5 (gas only: the inertia torque has integer orders,
  // §4.2). One cylinder: p = 10.581 bar at −81.7°, A_p·r = π/4·0.19²·0.11 = 3.1188e-3 m³ →
  // T = 10.581e5·3.1188e-3 = 3300.0 N·m. Throw 1 carries A1 (δ = 0°) and B1 (δ = 420°, position
  // 8 of the firing order × 60°): 1 + e^{−i·1.5·420°} = 1 + e^{−i630°} = 1 + i → √2 at +45°.
  // Throw resultant: 4666.9 N·m at −81.7° + 45° = −36.7°.
  const models::Model m = testing::model_from_json(v12_text());
  const excitation::EngineExcitation e(m);
  const double ar = kPi / 4 * 0.19 * 0.19 * 0.11;
  const cplx single = std::polar(10.581e5 * ar, -81.7 * kDeg);
  const std::vector<excitation::OrderLoad> loads =
      e.harmonic_loads(1500 * kPi / 30, std::vector<int>{});
  expect_phasor(load_at(loads, 1.5, m.throw_discs[0]), single * cplx(1, 1), kRounding,
                "throw 1, order 1.5");
  EXPECT_NEAR(std::abs(load_at(loads, 1.5, m.throw_discs[0])), 4666.9, 0.1);
  EXPECT_NEAR(std::arg(load_at(loads, 1.5, m.throw_discs[0])) / kDeg, -36.7, 1e-9);
  // Order 3 (and 9), the majors of each bank, cancel on every throw of a 60° V: the two
  // cylinders differ by 60° + k·360°, 3·60° = 180°.
  for (int t = 0; t < 6; ++t) {
    EXPECT_LT(std::abs(load_at(loads, 3.0, m.throw_discs[static_cast<std::size_t>(t)])),
              kRounding * std::abs(load_at(loads, 1.5, m.throw_discs[0])))
        << "throw " << t + 1;
  }
}

// ---- reciprocating inertia torque of a bank-B cylinder ---------------------------------------

/// The in-line slider crank written out (docs/references.md §4.1), θ from the cylinder's TDC:
/// x' = r(sin θ + λ sin θ cos θ / S), x'' = r(cos θ + λ(cos 2θ + λ² sin⁴θ)/S³),
/// S = √(1 − λ² sin²θ); T_i = −m ω² x'' x'.
double inline_inertia_torque(double theta, double m, double r, double l, double w) {
  const double lam = r / l, s = std::sin(theta), c = std::cos(theta);
  const double root = std::sqrt(1 - lam * lam * s * s);
  const double v = r * (s + lam * s * c / root);
  const double a =
      r * (c + lam * (std::cos(2 * theta) + lam * lam * s * s * s * s) / (root * root * root));
  return -m * w * w * a * v;
}

TEST(VEngineInertiaTorque, BankBCylinderIsTheInlineOneAtItsOwnTdc) {
  // 45° V4 with reciprocating mass only (gas harmonics of amplitude 0): B1 fires at 405°, its
  // TDC at 45° (throw 1 at 0° + bank 45°); B2 at 225° (throw 2 at 180° + 45°).
  Json j = Json::parse(kV4);
  j["engine"]["banks"][1]["angle_deg"] = 45;
  j["engine"]["firing_angles_deg"] = {{"A1", 0}, {"A2", 540}, {"B1", 405}, {"B2", 225}};
  j["engine"]["reciprocating_mass"] = 1.5;
  j["engine"]["tangential_harmonics"] = {{{"order", 1}, {"amplitude_bar", 0}}};
  const models::Model m = testing::model_from_json(j.dump());
  const excitation::EngineExcitation e(m);
  const double mr = 1.5, r = 0.05, l = 0.2, w = 1500 * kPi / 30;
  std::vector<double> torque(4);
  for (int i = 0; i < 72; ++i) {
    const double phi = i * 5.0 * kDeg;  // crank angle of cylinder 1 (A1)
    e.evaluate_cylinders(phi, w, std::vector<int>{}, torque);
    // Instantaneous: B1 = in-line closed form at φ − 45° (its own TDC), = A1 shifted by 45°.
    const double expected = inline_inertia_torque(phi - 45 * kDeg, mr, r, l, w);
    EXPECT_NEAR(torque[2], expected, kRounding * mr * r * r * w * w) << "φ = " << i * 5 << "°";
    EXPECT_NEAR(torque[0], inline_inertia_torque(phi, mr, r, l, w), kRounding * mr * r * r * w * w);
  }
  // Harmonics, §4.2 table at λ = 0.25: T_i/(m r² ω²) = 0.063506 sin θ − 0.500130 sin 2θ + …,
  // θ from the cylinder's TDC. As Re(T̂ e^{iqθ}): −a sin qθ → T̂ = i·a. Referred to φ_ref with
  // δ_B1 = 405°: T̂_q·e^{−iq·405°}. Throw 1 (A1 + B1):
  //   q = 1: −i·0.063506·(1 + e^{−i405°}) = −i·0.063506·(1.70711 − 0.70711i)
  //   q = 2: +i·0.500130·(1 + e^{−i810°}) = i·0.500130·(1 − i) = 0.500130·(1 + i)
  // (q = 1: +0.063506 sin θ → T̂ = −i·0.063506.)
  const double scale = mr * r * r * w * w;
  const std::vector<excitation::OrderLoad> loads = e.harmonic_loads(w, std::vector<int>{});
  const cplx q1 = cplx(0, -0.063506) * (1.0 + std::polar(1.0, -405 * kDeg)) * scale;
  const cplx q2 = 0.500130 * cplx(1, 1) * scale;
  expect_phasor(load_at(loads, 1.0, 0), q1, kTableDigits, "throw 1, order 1");
  expect_phasor(load_at(loads, 2.0, 0), q2, kTableDigits, "throw 1, order 2");
}

// ---- bank B with bank A's timing: twice the in-line engine -----------------------------------

TEST(VEngineTwoIdenticalBanks, ExciteExactlyTwiceTheSingleBankEngine) {
  // genset_6l.json (in-line six, firing order 1-5-3-6-2-4) and the same engine with a second
  // bank B at 0° whose cylinders fire with bank A's (B_j = A_j): each throw carries two equal
  // cylinders in phase, so every load is 2× the in-line one (T + T = 2T, exact in floating
  // point) and so is the mean torque. An independent path: the in-line engine has no banks.
  const std::string text = testing::read_file(testing::source_dir() + "/scenarios/genset_6l.json");
  Json j = Json::parse(text);
  j["engine"].erase("firing_order");
  j["engine"]["banks"] = {{{"name", "A"}, {"angle_deg", 0}}, {{"name", "B"}, {"angle_deg", 0}}};
  const double inline_deg[] = {0, 480, 240, 600, 120, 360};  // 1-5-3-6-2-4 at 120° steps
  const char* a_names[] = {"A1", "A2", "A3", "A4", "A5", "A6"};
  const char* b_names[] = {"B1", "B2", "B3", "B4", "B5", "B6"};
  for (int t = 0; t < 6; ++t) {
    j["engine"]["firing_angles_deg"][a_names[t]] = inline_deg[t];
    j["engine"]["firing_angles_deg"][b_names[t]] = inline_deg[t];
  }
  const models::Model single = testing::model_from_json(text);
  const models::Model twin = testing::model_from_json(j.dump());
  const excitation::EngineExcitation es(single), et(twin);
  for (double rpm : {1000.0, 1500.0}) {
    const double w = rpm * kPi / 30;
    const auto a = es.harmonic_loads(w, std::vector<int>{});
    const auto b = et.harmonic_loads(w, std::vector<int>{});
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].order, b[k].order);
      for (std::size_t d = 0; d < a[k].disc_torque.size(); ++d) {
        EXPECT_EQ(b[k].disc_torque[d], 2.0 * a[k].disc_torque[d]) << "order " << a[k].order;
      }
    }
    // The mean: a sum of 12 equal terms against twice a sum of 6 (rounding only).
    EXPECT_NEAR(et.mean_torque(w), 2.0 * es.mean_torque(w), kRounding * es.mean_torque(w));
  }
  // Time domain: the torque on each throw disc at any crank angle, 2×.
  std::vector<double> ta(single.discs.size()), tb(twin.discs.size());
  for (int i = 0; i < 36; ++i) {
    es.evaluate(i * 20.0 * kDeg, 150.0, ta);
    et.evaluate(i * 20.0 * kDeg, 150.0, tb);
    for (std::size_t d = 0; d < ta.size(); ++d) EXPECT_EQ(tb[d], 2.0 * ta[d]);
  }
}

// ---- misfire by name --------------------------------------------------------------------------

TEST(VEngineMisfire, B3AndA3DifferAndEachIsTheHandSumLessThatCylinder) {
  // V12, order 0.5 on throw 3 (gas only at half orders). One cylinder: 8.557 bar at −44.5°,
  // T = 8.557e5·A_p·r. A3 fires at 240° (position 5 × 60°), B3 at 660° (position 12):
  //   normal firing:  T·(e^{−i120°} + e^{−i330°})
  //   B3 misfiring:   T·e^{−i120°}       (a misfiring cylinder has no gas torque with
  //   A3 misfiring:   T·e^{−i330°}        tangential harmonics, excitation/cylinder.hpp)
  const models::Model m = testing::model_from_json(v12_text());
  const excitation::EngineExcitation e(m);
  const double w = 1500 * kPi / 30;
  const int a3 = cylinder_number(m, "A3"), b3 = cylinder_number(m, "B3");
  const int disc = m.throw_discs[2];
  const cplx t = std::polar(8.557e5 * (kPi / 4 * 0.19 * 0.19 * 0.11), -44.5 * kDeg);
  const cplx pa = std::polar(1.0, -0.5 * 240 * kDeg), pb = std::polar(1.0, -0.5 * 660 * kDeg);
  expect_phasor(load_at(e.harmonic_loads(w, std::vector<int>{}), 0.5, disc), t * (pa + pb),
                kRounding, "normal firing");
  expect_phasor(load_at(e.harmonic_loads(w, std::vector<int>{b3}), 0.5, disc), t * pa, kRounding,
                "B3 misfiring");
  expect_phasor(load_at(e.harmonic_loads(w, std::vector<int>{a3}), 0.5, disc), t * pb, kRounding,
                "A3 misfiring");
  // The other throws do not change.
  expect_phasor(load_at(e.harmonic_loads(w, std::vector<int>{b3}), 0.5, m.throw_discs[0]),
                load_at(e.harmonic_loads(w, std::vector<int>{}), 0.5, m.throw_discs[0]), kRounding,
                "throw 1 with B3 misfiring");
  // The forced response: the coupling torque with B3 misfiring is not that with A3 (the two
  // cylinders' half-order phasors differ by 0.5·420° = 210°), both above normal firing.
  const std::vector<double> speeds = {w};
  const ForcedResult fa = run_forced(m, speeds, {.misfiring = std::vector<int>{a3}});
  const ForcedResult fb = run_forced(m, speeds, {.misfiring = std::vector<int>{b3}});
  const ForcedResult fn = run_forced(m, speeds, {.misfiring = std::vector<int>{}});
  std::size_t coupling = 0;
  while (m.shafts[coupling].id != "flexible_coupling") ++coupling;
  const double ta = fa.shafts[coupling].vibratory_torque[0];
  const double tb = fb.shafts[coupling].vibratory_torque[0];
  EXPECT_GT(std::abs(ta - tb), 1e-3 * ta);
  EXPECT_GT(ta, fn.shafts[coupling].vibratory_torque[0]);
  EXPECT_GT(tb, fn.shafts[coupling].vibratory_torque[0]);
}

// ---- time domain against the frequency domain -------------------------------------------------

TEST(VEngineTimeDomain, V12SteadyStateAgreesWithFrequencyDomain) {
  // The V12 with its hysteretic damping (loss factors, ψ) replaced by viscous dampers of the
  // same order of magnitude (c ≈ η·k/ω at the modes), so that both domains model the same
  // damping exactly; at 1500 rpm the steady state of the 12 cylinders' gas and inertia torques
  // on the 6 throws against the phase-correct synthesis (the pattern of test_time_domain.cpp).
  Json j = Json::parse(v12_text());
  for (Json& s : j["shafts"]) {
    s.erase("loss_factor");
    s.erase("relative_damping");
    if (s["id"] == "flexible_coupling") {
      s["damping"] = 800.0;
    } else if (s["id"] != "viscous_damper") {
      s["damping"] = 1000.0;
    }
  }
  const models::Model m = testing::model_from_json(j.dump());
  SimulateOptions o;
  o.speed = 1500 * kPi / 30;
  o.cycle_tolerance = 1e-5;
  o.time_domain.relative_tolerance = 1e-6;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  const SimulateResult td = run_simulate(m, o);
  const ForcedResult fd = run_forced(m, {o.speed});
  ASSERT_TRUE(td.converged);
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const double expected = fd.shafts[i].vibratory_torque[0];
    if (expected == 0) continue;  // the viscous damper: no elastic torque
    EXPECT_NEAR(td.shafts[i].vibratory_torque, expected, kAgreement * expected) << m.shafts[i].id;
  }
  for (std::size_t d = 0; d < m.discs.size(); ++d) {
    const double expected = fd.discs[d].cyclic_irregularity[0];
    EXPECT_NEAR(td.discs[d].cyclic_irregularity, expected, kAgreement * expected) << m.discs[d].id;
  }
}

}  // namespace
}  // namespace torsim::engine
