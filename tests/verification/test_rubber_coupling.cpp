/// Verification of elastic couplings from catalogue data (models/coupling_tables.hpp): the
/// stiffness and ψ against frequency per order in the forced scan, the natural frequency at
/// the stiffness of its own frequency, the thermal fixed point T = T_amb + R_th·P(T) and the
/// damping power against the energy dissipated per cycle, each against a closed form or a hand
/// computation written out here.

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "models/core/errors.hpp"
#include "tests/support/input_errors.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using Complex = std::complex<double>;
using models::Model;

constexpr double kPi = std::numbers::pi;
/// Closed forms on one- and two-disc systems: rounding only.
constexpr double kExact = 1e-10;

ForcedOptions options(double speed, std::vector<double> orders) {
  ForcedOptions o;
  o.speeds = {speed};
  o.orders = std::move(orders);
  return o;
}

/// Torque `amplitude` at station 0 for every order.
LoadFunction load_on_disc0(double amplitude) {
  return [amplitude](double, Eigen::MatrixXcd& torque) {
    for (Eigen::Index k = 0; k < torque.cols(); ++k) torque(0, k) += amplitude;
  };
}

// The coupling of these tests: C_Tdyn 2e5 / 3e5 / 4e5 N·m/rad at 5 / 20 / 50 Hz, ψ 0.8 / 1.1 at
// 5 / 50 Hz (linear in between, end values outside).
const char* kCurves = R"("dynamic_stiffness_vs_frequency": {"frequency_hz": [5, 20, 50],
                           "stiffness": [2e5, 3e5, 4e5]},
  "relative_damping_vs_frequency": {"frequency_hz": [5, 50], "psi": [0.8, 1.1]})";

/// The hand interpolation of those curves.
double k_of(double f) {
  if (f <= 5) return 2e5;
  if (f <= 20) return 2e5 + (f - 5) / 15 * 1e5;
  if (f <= 50) return 3e5 + (f - 20) / 30 * 1e5;
  return 4e5;
}
double psi_of(double f) {
  return f <= 5 ? 0.8 : f >= 50 ? 1.1 : 0.8 + (f - 5) / 45 * 0.3;
}

std::string sdof(const std::string& extra = "") {
  return fmt::format(R"({{"torsim": 1, "name": "sdof", "discs": [{{"id": "d", "inertia": 20}}],
    "shafts": [{{"id": "c", "from": "d", "to": "ground", {}{}}}]}})",
                     kCurves, extra);
}

TEST(RubberCoupling, TwoDiscNaturalFrequencyAtItsOwnStiffness) {
  // Free-free J1 = 20, J2 = 30 on k(f): ω² = k(f)·(J1 + J2)/(J1·J2) = k(f)/12. With f in
  // [20, 50] Hz, k = a + b·f, a = 3e5 − 20·b, b = 1e5/30 per Hz, so 12·(2πf)² = a + b·f:
  // f = (b + √(b² + 4·c·a))/(2c), c = 48π² (closed form of the fixed point f = f_n(k(f))).
  const Model m = testing::model_from_json(fmt::format(
      R"({{"torsim": 1, "name": "two", "discs": [{{"id": "a", "inertia": 20}},
         {{"id": "b", "inertia": 30}}], "shafts": [{{"id": "c", "from": "a", "to": "b", {}}}]}})",
      kCurves));
  const double b = 1e5 / 30, a = 3e5 - 20 * b, c = 48 * kPi * kPi;
  const double f = (b + std::sqrt(b * b + 4 * c * a)) / (2 * c);
  ASSERT_GT(f, 20.0);  // inside the linear piece used
  ASSERT_LT(f, 50.0);
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    ModesOptions o;
    o.method = method;
    const ModesResult r = compute_modes(m, o);
    ASSERT_EQ(r.modes.size(), 2u);
    // Iterated to 1e-9 relative (kCouplingModeTolerance): the error of the fixed point is
    // below that times the contraction factor (< 1).
    EXPECT_NEAR(r.modes[1].omega / (2 * kPi), f, 1e-8 * f);
  }
  // The nominal model (10 Hz: k = 2e5 + 5/15·1e5) gives ω² = k/12: not the iterated value.
  ModesOptions nominal;
  nominal.nominal_couplings = true;
  const double k10 = 2e5 + 5.0 / 15 * 1e5;
  EXPECT_NEAR(compute_modes(m, nominal).modes[1].omega, std::sqrt(k10 / 12), kExact * 1e3);
}

TEST(RubberCoupling, ForcedAmplitudePerOrderAtItsOwnFrequency) {
  // J = 20 on the coupling to ground, T̂ = 1000 N·m at orders 1, 2, 3 of Ω = 2π·12 rad/s
  // (f = 12, 24, 36 Hz): θ̂_q = T̂/(k_q(1 + iη_q) − ω_q²J), k_q = k(f_q), η_q = ψ(f_q)/2π.
  // Damping power per order P_q = ½ω_q·η_q·k_q·|θ̂_q|² = (π·η_q·k_q·|θ̂_q|², the energy per
  // cycle) × f_q.
  // Both methods (the coupling to ground is a point term of the transfer matrices).
  const Model m = testing::model_from_json(sdof());
  const double speed = 2 * kPi * 12;
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(speed, {1, 2, 3});
    o.method = method;
    const ForcedResult r = compute_forced(m, o, load_on_disc0(1000));
    for (int q = 1; q <= 3; ++q) {
      const double f = 12.0 * q, w = 2 * kPi * f;
      const double k = k_of(f), eta = psi_of(f) / (2 * kPi);
      const Complex theta = 1000.0 / Complex(k - w * w * 20, eta * k);
      EXPECT_NEAR(r.discs[0].order_amplitude(0, q - 1), std::abs(theta), kExact * std::abs(theta));
      EXPECT_NEAR(r.shafts[0].order_torque(0, q - 1), k * std::abs(theta),
                  kExact * k * std::abs(theta));
      const double per_cycle = kPi * eta * k * std::norm(theta);
      EXPECT_NEAR(r.shafts[0].order_power(0, q - 1), per_cycle * f, kExact * per_cycle * f);
    }
  }
}

TEST(RubberCoupling, ConstantCurvesEqualThePlainCouplingOnEverySolverPath) {
  // Curves with one point are constants: the per-order machinery must give the plain
  // coupling's results (k = 3e5, ψ = 0.9) on the tree path, on the dense path of modal
  // damping and on the sparse LU of a looped line.
  const std::string plain = R"("stiffness": 3e5, "relative_damping": 0.9)";
  const std::string curves = R"("dynamic_stiffness_vs_frequency": {"frequency_hz": [10],
    "stiffness": [3e5]}, "relative_damping_vs_frequency": {"frequency_hz": [10], "psi": [0.9]})";
  for (const char* extra : {"", R"(, "modal_damping_ratio": 0.02)", "loop"}) {
    const bool loop = std::string(extra) == "loop";
    const auto text = [&](const std::string& coupling) {
      return fmt::format(
          R"({{"torsim": 1, "name": "three"{}, "discs": [{{"id": "a", "inertia": 2}},
            {{"id": "b", "inertia": 3}}, {{"id": "c", "inertia": 1}}], "shafts": [
            {{"id": "s1", "from": "a", "to": "b", {}}},
            {{"id": "s2", "from": "b", "to": "c", "stiffness": 1e6, "loss_factor": 0.01}}{}]}})",
          loop ? "" : extra, coupling,
          loop ? R"(, {"id": "s3", "from": "c", "to": "a", "stiffness": 5e5})" : "");
    };
    const Model a = testing::model_from_json(text(plain));
    const Model b = testing::model_from_json(text(curves));
    ForcedOptions o = options(300.0, {0.5, 1, 1.5, 2, 3});
    o.speeds = {100.0, 300.0, 700.0};
    const ForcedResult ra = compute_forced(a, o, load_on_disc0(500));
    const ForcedResult rb = compute_forced(b, o, load_on_disc0(500));
    for (std::size_t s = 0; s < ra.shafts.size(); ++s) {
      for (Eigen::Index v = 0; v < 3; ++v) {
        const double x = ra.shafts[s].vibratory_torque[v];
        EXPECT_NEAR(rb.shafts[s].vibratory_torque[v], x, kExact * x) << extra << " shaft " << s;
        const double p = ra.shafts[s].dissipated_power[v];
        EXPECT_NEAR(rb.shafts[s].dissipated_power[v], p, kExact * p + 1e-300) << extra;
      }
    }
  }
}

TEST(RubberCoupling, ThermalFixedPointByHandBisection) {
  // J = 20 on the coupling, one order at 12 Hz, T̂ = 3000 N·m. Thermal: R_th = 0.05 K/W,
  // T_amb = 40 °C, φ_C 1 → 0.6 and φ_ψ 1 → 0.7 from 20 to 100 °C. P(T) = ½ω·η(T)k(T)|θ̂(T)|²,
  // θ̂ = T̂/(k(T)(1 + iη(T)) − ω²J), k(T) = k(12 Hz)·φ_C(T), η(T) = ψ(12 Hz)·φ_ψ(T)/2π. The fixed
  // point T* = T_amb + R·P(T*) by bisection of g(T) = T_amb + R·P(T) − T here.
  const Model m = testing::model_from_json(sdof(R"(, "thermal": {
      "thermal_resistance_k_per_w": 0.05, "ambient_temperature_c": 40,
      "stiffness_factor_vs_temperature": {"temperature_c": [20, 100], "factor": [1.0, 0.6]},
      "relative_damping_factor_vs_temperature": {"temperature_c": [20, 100], "factor": [1.0, 0.7]}})"));
  const double w = 2 * kPi * 12, amp = 3000;
  const auto factor = [](double t_c, double at100) {
    return t_c <= 20 ? 1.0 : t_c >= 100 ? at100 : 1.0 + (t_c - 20) / 80 * (at100 - 1.0);
  };
  const auto power = [&](double t_c) {
    const double k = k_of(12) * factor(t_c, 0.6);
    const double eta = psi_of(12) * factor(t_c, 0.7) / (2 * kPi);
    const Complex theta = amp / Complex(k - w * w * 20, eta * k);
    return 0.5 * w * eta * k * std::norm(theta);
  };
  const auto g = [&](double t_c) { return 40 + 0.05 * power(t_c) - t_c; };
  double lo = 40, hi = 1000;  // g(40) > 0 (P > 0); g(1000) < 0 (P bounded by the end factors)
  ASSERT_GT(g(lo), 0);
  ASSERT_LT(g(hi), 0);
  for (int i = 0; i < 200; ++i) (g(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  const double t_star = 0.5 * (lo + hi);
  ASSERT_GT(t_star, 45.0);  // the heat matters: several kelvin above ambient
  // The iteration stops at |G(T) − T| < 0.01 K (kThermalTolerance) and reports G(T),
  // G = T_amb + R·P: |G(T) − T*| <= L/(1 − L)·0.01 K with L = |G'(T*)| (a contraction
  // here; L by central difference).
  const double lip =
      std::abs((g(t_star + 0.01) + t_star + 0.01 - g(t_star - 0.01) - t_star + 0.01) / 0.02);
  ASSERT_LT(lip, 1.0);
  const double bound = lip / (1 - lip) * kThermalTolerance + 1e-9;
  // Both methods: the transfer matrices' own response heats the coupling.
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(w, {1});
    o.method = method;
    const ForcedResult r = compute_forced(m, o, load_on_disc0(amp));
    ASSERT_EQ(r.shafts[0].temperature.size(), 1);
    EXPECT_NEAR(r.shafts[0].temperature[0] - 273.15, t_star, bound);
    EXPECT_GE(r.shafts[0].thermal_iterations[0], 2);
    // One damping-power formula: the reported temperature is T_amb + R_th times the reported
    // dissipated power (the P_KW check's power).
    EXPECT_NEAR(r.shafts[0].temperature[0], 313.15 + 0.05 * r.shafts[0].dissipated_power[0], 1e-9);
  }
}

TEST(RubberCoupling, ThermalRunawayToTheEndOfTheFactorCurves) {
  // The coupling of ThermalFixedPointByHandBisection at 10 Hz (below its resonance: the
  // softening coupling approaches it as it heats), φ_C 1 → 0.5 and φ_ψ 1 → 0.8 from 20 to
  // 100 °C, R_th = 0.05 K/W, T̂ = 3000 N·m. r(T) = T_amb + R·P(T) − T stays positive from T_amb to
  // 100 °C (checked below on a 0.01 K grid: the heat grows faster than the temperature), and
  // above 100 °C the factors are their end values, so P is constant there and the only fixed
  // point is T* = T_amb + R·P(≥ 100 °C), in closed form. (The relaxed iteration before the root
  // search halved its step on every growing residual and stopped 60 K short, exit 3.)
  const Model m = testing::model_from_json(sdof(R"(, "thermal": {
      "thermal_resistance_k_per_w": 0.05, "ambient_temperature_c": 40,
      "stiffness_factor_vs_temperature": {"temperature_c": [20, 100], "factor": [1.0, 0.5]},
      "relative_damping_factor_vs_temperature": {"temperature_c": [20, 100], "factor": [1.0, 0.8]}})"));
  const double w = 2 * kPi * 10, amp = 3000;
  const auto power = [&](double t_c) {
    const double x = std::clamp((t_c - 20) / 80, 0.0, 1.0);
    const double k = k_of(10) * (1.0 - 0.5 * x);
    const double eta = psi_of(10) * (1.0 - 0.2 * x) / (2 * kPi);
    const Complex theta = amp / Complex(k - w * w * 20, eta * k);
    return 0.5 * w * eta * k * std::norm(theta);
  };
  for (double t_c = 40; t_c <= 100; t_c += 0.01) ASSERT_GT(40 + 0.05 * power(t_c) - t_c, 0);
  const double t_star = 40 + 0.05 * power(100);
  ASSERT_GT(t_star, 150.0);  // far above the end of the curves
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(w, {1});
    o.method = method;
    const ForcedResult r = compute_forced(m, o, load_on_disc0(amp));
    // The reported T_amb + R·P(T) at a T above 100 °C is T* itself.
    EXPECT_NEAR(r.shafts[0].temperature[0] - 273.15, t_star, kExact * t_star);
  }
}

TEST(RubberCoupling, ThermalFixedPointBelowDoublePrecisionIsANumericalFailure) {
  // φ_ψ 1 → 0 from 20 to 100 °C: the damping power vanishes at 100 °C, so with R_th = 1e12 K/W
  // the fixed point lies within 60 K/(R_th·|dP/dT|) of 100 °C, where r(T) changes by more than
  // 0.01 K from one double to the next (ulp 5.7e-14 K at 373 K): no temperature meets
  // kThermalTolerance, and after kThermalMaxIterations solves the scan stops with a
  // NumericalError naming the coupling and the speed (exit 3), in both methods.
  const Model m = testing::model_from_json(sdof(R"(, "thermal": {
      "thermal_resistance_k_per_w": 1e12, "ambient_temperature_c": 40,
      "relative_damping_factor_vs_temperature": {"temperature_c": [20, 100], "factor": [1.0, 0.0]}})"));
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(2 * kPi * 12, {1});
    o.method = method;
    try {
      compute_forced(m, o, load_on_disc0(3000));
      ADD_FAILURE() << "expected a NumericalError";
    } catch (const NumericalError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("thermal iteration of coupling \"c\" did not converge at 720 rpm"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(fmt::format("after {} solves", kThermalMaxIterations)), std::string::npos)
          << what;
    }
  }
}

TEST(RubberCoupling, BadCatalogueDataIsRejected) {
  using testing::expect_rejected;
  expect_rejected(sdof(R"(, "stiffness": 1e5)"), "/shafts/0", "exactly one of", "2 of them");
  expect_rejected(R"({"torsim": 1, "name": "x", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "c", "from": "d", "to": "ground", "dynamic_stiffness_vs_frequency":
    {"frequency_hz": [5, 5], "stiffness": [1, 2]}}]})",
                  "/shafts/0/dynamic_stiffness_vs_frequency/frequency_hz/1", "strictly ascending",
                  "5");
  expect_rejected(R"({"torsim": 1, "name": "x", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "c", "from": "d", "to": "ground", "dynamic_stiffness_vs_frequency":
    {"frequency_hz": [5, 6], "stiffness": [1]}}]})",
                  "/shafts/0/dynamic_stiffness_vs_frequency/stiffness", "one per entry",
                  "an array of 1 element");
  expect_rejected(sdof(R"(, "relative_damping": 0.5)"), "/shafts/0/relative_damping_vs_frequency",
                  "not both", "");
  expect_rejected(sdof(R"(, "thermal": {"ambient_temperature_c": 40})"),
                  "/shafts/0/thermal/thermal_resistance_k_per_w", "", "");
  expect_rejected(
      R"({"torsim": 1, "name": "x", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "c", "from": "d", "to": "ground", "stiffness": 1e5}],
    "limits": {"couplings": {"c": {"max_temperature_c": 90}}}})",
      "/limits/couplings/c/max_temperature_c", "no \"thermal\" data", "90");
  expect_rejected(
      R"({"torsim": 1, "name": "x", "discs": [{"id": "d", "inertia": 1}],
    "shafts": [{"id": "c", "from": "d", "to": "ground", "stiffness": 1e5, "thermal":
      {"thermal_resistance_k_per_w": 0.1, "ambient_temperature_c": 40}}],
    "limits": {"couplings": {"c": {"max_temperature_c": 30}}}})",
      "/limits/couplings/c/max_temperature_c", "ambient temperature", "30");
}

TEST(RubberCoupling, VibratoryTorqueIsTheSynthesisOfEachOrdersOwnStiffness) {
  // J = 20 on a coupling to ground with k = 1e5 N·m/rad up to 10 Hz and 4e5 from 20 Hz
  // (nominal, at 10 Hz: 1e5), ψ = 0.5; orders 1 and 2 of Ω = 2π·10 rad/s (10 and 20 Hz). The
  // loads L_q = (k_q(1 + iη) − ω_q²J)·τ_q/k_q make the elastic torque phasors k_q·θ̂_q = τ_q =
  // 1000 and 500 N·m, so T(θ) = 1000·cos θ + 500·cos 2θ = 1000·(c² + c − ½), c = cos θ: largest
  // 1500 (c = 1), smallest −750 (c = −½), half-range 1125 N·m. (The nominal k times the angle's
  // samples, 1000·cos θ + 125·cos 2θ, has its smallest value at θ = π instead, where T = −500:
  // 1000 N·m.) Order 12, unloaded, only makes the synthesis sample finely (4 points per period
  // of the highest order), so that the samples alone decide where the extremes are.
  const Model m = testing::model_from_json(
      R"({"torsim": 1, "name": "sdof", "discs": [{"id": "d", "inertia": 20}],
    "shafts": [{"id": "c", "from": "d", "to": "ground", "relative_damping": 0.5,
      "dynamic_stiffness_vs_frequency": {"frequency_hz": [10, 20], "stiffness": [1e5, 4e5]}}]})");
  const double speed = 2 * kPi * 10, eta = 0.5 / (2 * kPi);
  const LoadFunction loads = [&](double, Eigen::MatrixXcd& torque) {
    const double k[2] = {1e5, 4e5}, tau[2] = {1000, 500};
    for (int q = 1; q <= 2; ++q) {
      const double w = q * speed;
      torque(0, q - 1) += Complex(k[q - 1] - w * w * 20, eta * k[q - 1]) * tau[q - 1] / k[q - 1];
    }
  };
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(speed, {1, 2, 12});
    o.method = method;
    const ForcedResult r = compute_forced(m, o, loads);
    EXPECT_NEAR(r.shafts[0].order_torque(0, 0), 1000.0, kExact * 1000);
    EXPECT_NEAR(r.shafts[0].order_torque(0, 1), 500.0, kExact * 500);
    EXPECT_EQ(r.shafts[0].order_torque(0, 2), 0.0);
    // The synthesis refines its extremes to rounding (engine/analysis/frequency/synthesis.hpp).
    EXPECT_NEAR(r.shafts[0].vibratory_torque[0], 1125.0, 1e-9 * 1125);
  }
}

TEST(RubberCoupling, TwoDiscPerOrderClosedFormByBothMethods) {
  // Free-free J1 = 20 (a), J2 = 30 (b) on the catalogue coupling, T̂ = 1000 N·m on a at orders
  // 1, 2, 3 of Ω = 2π·12 rad/s (f = 12, 24, 36 Hz: three different pieces of the curves). Per
  // order k* = k_q(1 + iη_q), and the 2×2 balance [k* − ω²J1, −k*; −k*, k* − ω²J2]·θ̂ = [T̂, 0]
  // gives det = ω⁴J1J2 − ω²k*(J1 + J2), θ̂_a = (k* − ω²J2)·T̂/det, θ̂_b = k*·T̂/det; the coupling
  // torque k_q|θ̂_a − θ̂_b| and its damping power ½ω_q·η_q·k_q·|θ̂_a − θ̂_b|². The damped
  // transfer matrices (ForcedMethod::kTmm) carry the coupling per order as the matrix method.
  const Model m = testing::model_from_json(fmt::format(
      R"({{"torsim": 1, "name": "two", "discs": [{{"id": "a", "inertia": 20}},
         {{"id": "b", "inertia": 30}}], "shafts": [{{"id": "c", "from": "a", "to": "b", {}}}]}})",
      kCurves));
  const double speed = 2 * kPi * 12;
  for (ForcedMethod method : {ForcedMethod::kMatrix, ForcedMethod::kTmm}) {
    ForcedOptions o = options(speed, {1, 2, 3});
    o.method = method;
    const ForcedResult r = compute_forced(m, o, load_on_disc0(1000));
    for (int q = 1; q <= 3; ++q) {
      const double f = 12.0 * q, w = 2 * kPi * f;
      const double k = k_of(f), eta = psi_of(f) / (2 * kPi);
      const Complex ks(k, eta * k);
      const Complex det = w * w * w * w * 20.0 * 30.0 - w * w * ks * 50.0;
      const Complex ta = (ks - w * w * 30.0) * 1000.0 / det, tb = ks * 1000.0 / det;
      const auto i = static_cast<Eigen::Index>(q - 1);
      const char* name = method == ForcedMethod::kTmm ? "tmm" : "matrix";
      EXPECT_NEAR(r.discs[0].order_amplitude(0, i), std::abs(ta), kExact * std::abs(ta)) << name;
      EXPECT_NEAR(r.discs[1].order_amplitude(0, i), std::abs(tb), kExact * std::abs(tb)) << name;
      const double torque = k * std::abs(ta - tb);
      EXPECT_NEAR(r.shafts[0].order_torque(0, i), torque, kExact * torque) << name;
      const double power = 0.5 * w * eta * k * std::norm(ta - tb);
      EXPECT_NEAR(r.shafts[0].order_power(0, i), power, kExact * power) << name;
    }
  }
}

}  // namespace
}  // namespace torsim::engine
