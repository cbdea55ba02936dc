/// Verification of the transient assessment of passages (engine/assessment/passage.hpp,
/// engine/jobs/passage_case.hpp) on a single-degree-of-freedom line: the M68 τ_T ratio of a
/// run-up and a run-down through resonance against the same ratio from an independent RK4
/// integration (tests/support/sdof_rk4.hpp) with τ_T and W_p written out by hand, and a slow
/// passage against the steady-state forced peak of the closed-form frequency response.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/time/time_domain.hpp"
#include "engine/assessment/passage.hpp"
#include "engine/jobs/passage_case.hpp"
#include "tests/support/sample_models.hpp"
#include "tests/support/sdof_rk4.hpp"

namespace torsim::engine {
namespace {

// SDOF: J = 1 kg·m², k = 1e4 N·m/rad → ω_n = 100 rad/s (954.93 rpm); T = F·cos φ at the disc,
// order 1, F = 1 N·m; ζ = 2 %: c = 2ζ·√(kJ) = 4 N·m·s/rad.
constexpr double kJ = 1.0, kK = 1e4, kF = 1.0, kOmegaN = 100.0, kZeta = 0.02;
const double kC = 2 * kZeta * std::sqrt(kK * kJ);
// Rated speed 1.5·ω_n: the resonance lies at λ = 0.667, below M68's 0.8.
constexpr double kRated = 1.5 * kOmegaN;

std::string sdof() {
  return fmt::format(R"({{"torsim": 1, "name": "sdof", "discs": [{{"id": "d", "inertia": {}}}],
    "shafts": [{{"id": "s", "from": "d", "to": "ground", "stiffness": {}, "damping": {}}}],
    "excitations": [{{"disc": "d", "order": 1, "amplitude": {}}}]}})",
                     kJ, kK, kC, kF);
}

/// M68 on shaft s checked at the limit's diameter d (solid).
models::LimitsSpec m68_limits(double tensile_strength_mpa, double diameter_mm) {
  models::LimitsSpec l;
  models::ShaftLimit s;
  s.rule = models::ShaftRule::kIacsM68;
  s.tensile_strength = tensile_strength_mpa * 1e6;
  s.ck = 1.0;
  s.diameter = diameter_mm * 1e-3;
  l.shafts["s"] = s;
  return l;
}

/// By hand (docs/references.md §1.3, IACS UR M68): C_D = 0.35 + 0.93·d^−0.2 (d mm),
/// τ_C = (σ_B + 160)/18·C_K·C_D·(3 − 2λ²) for λ < 0.9, τ_T = 1.7·τ_C/√C_K (C_K = 1) for
/// λ <= 0.8 [Pa]; NaN above.
double tau_t_by_hand(double sigma_b_mpa, double d_mm, double lambda) {
  if (lambda > 0.8) return std::nan("");
  const double cd = 0.35 + 0.93 * std::pow(d_mm, -0.2);
  return 1.7 * (sigma_b_mpa + 160) / 18 * cd * (3 - 2 * lambda * lambda) * 1e6;
}

/// W_p of a solid round section, π·d³/16 [m³].
double solid_modulus(double d_mm) {
  return M_PI * std::pow(d_mm * 1e-3, 3) / 16;
}

RunupOptions ramp(double from, double to, double eta) {
  RunupOptions o;
  o.from = from;
  o.to = to;
  o.rate = eta * kOmegaN * kOmegaN;  // η = α/ω_n²
  o.time_domain.relative_tolerance = 1e-7;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;  // the RK4's linear model
  return o;
}

struct Reference {
  double ratio = -1, speed = 0, time = 0;
};

/// The worst τ/τ_T over the RK4 revolutions with λ <= 0.8, its mean speed and mid time.
Reference rk4_reference(const RunupOptions& o, double sigma_b, double d_mm) {
  const double alpha = o.to > o.from ? o.rate : -o.rate;
  const double t_end = (o.to - o.from) / alpha;
  // RK4 at dt = 2e-5 s (ω·dt <= 3e-3: local error ~ (ω dt)^5, far below the checks).
  const testing::SdofRevolutions ref =
      testing::sdof_rk4_revolutions({kJ, kK, kC, kF}, o.from, alpha, t_end, 2e-5);
  Reference best;
  double t0 = 0;
  for (std::size_t i = 0; i < ref.half_range.size(); ++i) {
    const double t1 = t0 + 2 * M_PI / ref.mean_speed[i];
    const double ratio = ref.half_range[i] / solid_modulus(d_mm) /
                         tau_t_by_hand(sigma_b, d_mm, ref.mean_speed[i] / kRated);
    if (ratio > best.ratio) best = {ratio, ref.mean_speed[i], 0.5 * (t0 + t1)};
    t0 = t1;
  }
  return best;
}

/// Run-up 0.6 → 1.4 ω_n and run-down 1.4 → 0.6 ω_n at η = 1e-3 (λ 0.4 → 0.93: the windows
/// above λ = 0.8 are not evaluated).
struct Passages {
  std::vector<PassageSeries> series;
  std::vector<RunupOptions> options;
};

Passages both_passages(const models::Model& model) {
  Passages p;
  p.options = {ramp(0.6 * kOmegaN, 1.4 * kOmegaN, 1e-3), ramp(1.4 * kOmegaN, 0.6 * kOmegaN, 1e-3)};
  p.series.push_back(passage_series(model, run_runup(model, p.options[0]), "run-up"));
  p.series.push_back(passage_series(model, run_runup(model, p.options[1]), "run-down"));
  return p;
}

TEST(PassageM68, RatioOfRunUpAndRunDownAgreesWithAnIndependentRk4AndTheHandFormula) {
  const models::Model model = testing::model_from_json(sdof());
  const Passages p = both_passages(model);
  // Two limits: d = 9 mm, σ_B = 400 MPa exceeds τ_T; σ_B = 900 MPa does not (τ_T ∝ σ_B + 160).
  for (const double sigma_b : {400.0, 900.0}) {
    const double d = 9.0;
    const PassageAssessment a = assess_passages(m68_limits(sigma_b, d), p.series, kRated);
    ASSERT_EQ(a.checks.size(), 1u);
    ASSERT_EQ(a.points.size(), 2u);
    const Reference up = rk4_reference(p.options[0], sigma_b, d);
    const Reference down = rk4_reference(p.options[1], sigma_b, d);
    // CVODE at rtol 1e-7 against RK4 agree to 1e-4 of the peak per revolution
    // (test_runup.cpp); the ratio divides both by the same τ_T at the same mean speed.
    constexpr double kAgreement = 2e-4;
    EXPECT_EQ(a.points[0].direction, "run-up");
    EXPECT_NEAR(a.points[0].ratio, up.ratio, kAgreement * up.ratio);
    EXPECT_NEAR(a.points[0].speed, up.speed, 1e-9 * up.speed);
    EXPECT_NEAR(a.points[0].time, up.time, 1e-6 * up.time);
    EXPECT_EQ(a.points[1].direction, "run-down");
    EXPECT_NEAR(a.points[1].ratio, down.ratio, kAgreement * down.ratio);
    EXPECT_NEAR(a.points[1].speed, down.speed, 1e-9 * down.speed);
    // The stress compared: the half-range per window over W_p (π d³/16), with the point's τ_T.
    EXPECT_NEAR(a.points[0].allowable, tau_t_by_hand(sigma_b, d, a.points[0].speed / kRated),
                1e-12 * a.points[0].allowable);
    EXPECT_NEAR(a.points[0].actual, a.points[0].ratio * a.points[0].allowable,
                1e-12 * a.points[0].actual);
    // The check is the worse of the two passages, with its speed, time and direction.
    const Check& c = a.checks[0];
    const std::size_t w = a.points[0].ratio >= a.points[1].ratio ? 0 : 1;
    EXPECT_EQ(c.kind, "m68_transient_passage");
    EXPECT_EQ(c.passage, a.points[w].direction);
    EXPECT_DOUBLE_EQ(c.worst_ratio, a.points[w].ratio);
    EXPECT_DOUBLE_EQ(c.at_speed, a.points[w].speed);
    EXPECT_DOUBLE_EQ(c.at_time, a.points[w].time);
    EXPECT_EQ(c.speed_range, "passage");
    const double expected = std::max(up.ratio, down.ratio);
    if (sigma_b == 400.0) {
      ASSERT_GT(expected, 1.1);  // the scenario is meant to fail clearly
      EXPECT_FALSE(c.pass);
    } else {
      ASSERT_LT(expected, 0.9);
      EXPECT_TRUE(c.pass);
    }
    // Every evaluated window lies at λ <= 0.8.
    for (const PassagePoint& pt : a.points) EXPECT_LE(pt.speed / kRated, 0.8);
  }
}

TEST(PassageM68, SlowPassageApproachesTheSteadyStatePeakRatio) {
  // η = α/ω_n² = 1e-5 with ζ = 2 %. Near resonance the response envelope A (x = Re(A·e^{iφ})),
  // in units of its steady peak, obeys dA/dτ = 1 − (1 + is)·A with τ = ζω_n·t and
  // s = (Ω − ω_n)/(ζω_n) = ε·τ, ε = η/ζ² = 0.025. Its quasi-static expansion
  // A = 1/(1+is) + ε·i/(1+is)³ − 3ε²/(1+is)⁵ + O(ε³) gives |A| = 1 − (s − 2ε)²/2 − ε²/2 near
  // s = 0: the passage's peak is 1 − ε²/2 of the steady one, 2ε·ζω_n above it. Two more terms of
  // the same order: (1) the ratio divides by τ_T(λ), which falls with speed, 1/τ_T ∝ 1 + β·s with
  // β = 4λ/(3 − 2λ²)·ζω_n/Ω_rated (λ = ω_n/Ω_rated); maximising |A|·(1 + βs) gives the steady
  // ratio at s = β and the passage's at s = 2ε + β, their quotient 1 − ε²/2 + 2βε; (2) the ramp
  // adds iJα to icΩ in the envelope equation (ẍ of x = Re(A·e^{iφ}) has iΩ̇·A), a damping
  // larger by Jα/(cω_n) = η/(2ζ) that lowers the peak by as much. Expected quotient
  // 1 − ε²/2 + 2βε − η/(2ζ) = 1 + 2.8e-4; allowed 1e-4 (O(ε³) = 1.6e-5, the non-resonant part,
  // the window of one revolution). Steady state: the closed-form frequency response
  // |T_s| = k·F/|k − JΩ² + icΩ| (the shaft torque), its ratio to τ_T(Ω/Ω_rated) maximised on a
  // grid of 1e-5·ω_n.
  const models::Model model = testing::model_from_json(sdof());
  const double sigma_b = 400.0, d = 10.0, eta = 1e-5;
  const RunupOptions o = ramp(0.9 * kOmegaN, 1.1 * kOmegaN, eta);
  const std::vector<PassageSeries> series{passage_series(model, run_runup(model, o), "run-up")};
  const PassageAssessment a = assess_passages(m68_limits(sigma_b, d), series, kRated);
  double steady = 0, steady_speed = 0;
  for (double w = 0.9 * kOmegaN; w <= 1.1 * kOmegaN; w += 1e-5 * kOmegaN) {
    const double torque = kK * kF / std::hypot(kK - kJ * w * w, kC * w);
    const double ratio = torque / solid_modulus(d) / tau_t_by_hand(sigma_b, d, w / kRated);
    if (ratio > steady) {
      steady = ratio;
      steady_speed = w;
    }
  }
  const double eps = eta / (kZeta * kZeta);
  const double lambda = kOmegaN / kRated;
  const double beta = 4 * lambda / (3 - 2 * lambda * lambda) * kZeta * kOmegaN / kRated;
  const double expected = steady * (1 - 0.5 * eps * eps + 2 * beta * eps - eta / (2 * kZeta));
  ASSERT_EQ(a.points.size(), 1u);
  EXPECT_NEAR(a.points[0].ratio, expected, 1e-4 * steady);
  // Windows are 2π/Ω·α = 6e-3 rad/s apart; the O(ε²) shift of the peak ~ε²·ζω_n = 2.5e-3 rad/s.
  EXPECT_NEAR(a.points[0].speed, steady_speed + 2 * eps * kZeta * kOmegaN,
              0.25 * eps * kZeta * kOmegaN);
}

TEST(PassageCoupling, PeakTransmittedTorqueOfRunUpAndRunDownAgreesWithAnIndependentRk4) {
  // The damped shaft as a coupling with T_Kmax = 20 N·m: per window the largest |k·x + c·x'|
  // (the transmitted torque, elastic plus damping; no mean torque on this line) over T_Kmax, at
  // every λ; the reference the largest over the RK4 steps of each revolution. The RK4's
  // step-wise maximum lies below the true one by up to (ω·dt)²/8 = 1e-6 relative, CVODE
  // agrees per revolution to 1e-4 of the peak (test_runup.cpp): 2e-4.
  const models::Model model = testing::model_from_json(sdof());
  // A limited coupling reports its transmitted torque (run's time_domain_options sets this from
  // limits.couplings).
  Passages p;
  for (const bool up : {true, false}) {
    RunupOptions o =
        up ? ramp(0.6 * kOmegaN, 1.4 * kOmegaN, 1e-3) : ramp(1.4 * kOmegaN, 0.6 * kOmegaN, 1e-3);
    o.time_domain.limited_couplings = {"s"};
    p.series.push_back(passage_series(model, run_runup(model, o), up ? "run-up" : "run-down"));
    p.options.push_back(o);
  }
  ASSERT_TRUE(p.series[0].shafts.at("s").transmitted);
  models::LimitsSpec limits;
  models::CouplingLimit c;
  c.tkmax = 20.0;
  limits.couplings["s"] = c;
  const PassageAssessment a = assess_passages(limits, p.series, kRated);
  ASSERT_EQ(a.points.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const RunupOptions& o = p.options[i];
    const double alpha = o.to > o.from ? o.rate : -o.rate;
    const testing::SdofRevolutions ref = testing::sdof_rk4_revolutions(
        {kJ, kK, kC, kF}, o.from, alpha, (o.to - o.from) / alpha, 2e-5);
    const auto top = std::max_element(ref.peak_transmitted.begin(), ref.peak_transmitted.end());
    const double expected = *top / 20.0;
    EXPECT_EQ(a.points[i].kind, "coupling_peak_torque_passage");
    EXPECT_NEAR(a.points[i].ratio, expected, 2e-4 * expected) << a.points[i].direction;
    const double speed =
        ref.mean_speed[static_cast<std::size_t>(top - ref.peak_transmitted.begin())];
    EXPECT_NEAR(a.points[i].speed, speed, 1e-9 * speed);
  }
  // The check: the worse passage, failed when its ratio is above 1.
  EXPECT_DOUBLE_EQ(a.checks[0].worst_ratio, std::max(a.points[0].ratio, a.points[1].ratio));
  EXPECT_EQ(a.checks[0].pass, a.checks[0].worst_ratio <= 1.0);
}

}  // namespace
}  // namespace torsim::engine
