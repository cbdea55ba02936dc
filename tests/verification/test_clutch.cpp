/// Verification of the friction clutch of the time domain (scenario key `clutches`,
/// docs/time-domain.md "Clutch"): slip times and dissipated energies of two rigid inertias
/// against their closed forms (constant capacity, free and driven; linear ramps, as a ramp time
/// and as a table), stick that holds below the capacity and breaks away above it after a
/// lock-up, the peak shaft torque after lock-up on an elastic line against its free vibration,
/// the analytic Jacobian and Newton solve of the clutch states, the JSON result and the input
/// errors.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/analysis/time/time_domain.hpp"
#include "engine/output/results_json.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/input/scenario_loader.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

/// Two discs "a" (J1, initial speed w0) and "b" (J2, at rest) joined by the clutch shaft "cl"
/// (the engaged clutch's k = 1e8 N·m/rad and c = 1e4 N·m·s/rad, ζ ≈ 0.18 of the stuck mode for
/// J_eq = 7.5 kg·m²); `clutch` is the rest of the clutch entry, `extra` more top-level keys.
std::string two_discs(double j1, double j2, double w0, const std::string& clutch,
                      const std::string& extra = "") {
  return fmt::format(R"({{"torsim": 1, "name": "clutch",
    "discs": [{{"id": "a", "inertia": {}}}, {{"id": "b", "inertia": {}}}],
    "shafts": [{{"id": "cl", "from": "a", "to": "b", "stiffness": 1e8, "damping": 1e4}}],
    "initial": {{"speeds_rad_s": {{"a": {}}}}},
    "clutches": [{{"shaft": "cl", {}}}]{}}})",
                     j1, j2, w0, clutch, extra);
}

SimulateOptions run_for(double duration, std::ostream* csv = nullptr) {
  SimulateOptions o;
  o.speed = 0;  // driven by the clutch only: no prescribed rotation
  o.duration = duration;
  o.csv = csv;
  o.initial = InitialState::kScenario;
  o.time_domain.relative_tolerance = 1e-9;
  return o;
}

/// The last row of a CSV history, by column name.
double last_value(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  std::istringstream h(header), row(last);
  std::string cell, value;
  while (std::getline(h, cell, ',')) {
    std::getline(row, value, ',');
    if (cell == name) return std::stod(value);
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(Clutch, FreeInertiasConstantCapacityLockUpTimeAndEnergyAreTheClosedForms) {
  // Two free rigid inertias J1 = 10, J2 = 30 kg·m², Δω₀ = 100 rad/s, capacity T_c = 5000 N·m from
  // t_on = 10 ms (docs/research/transients.md §4, derived again): while slipping J1·ω̇1 = −T_c,
  // J2·ω̇2 = +T_c, so Δω̇ = −T_c(1/J1 + 1/J2) = −T_c/J_eq, J_eq = J1J2/(J1 + J2) = 7.5 kg·m²:
  //   t_s = J_eq·Δω₀/T_c = 7.5·100/5000 = 0.15 s (lock-up at 0.16 s);
  //   ω_f = (J1ω₁₀ + J2ω₂₀)/(J1 + J2) = 1000/40 = 25 rad/s (momentum);
  //   E = ∫T_c·Δω dt = ½J_eqΔω₀² = 37 500 J.
  // The model's own departures, all bounded: the slip torque is T_c + c_reg·|ṡ| with c_reg·|ṡ| <=
  // 1e-6·T_c (t_s shorter by <= 1.5e-7 s); the spring and damper of the engaged clutch take
  // T_c²/k = 0.25 J of E (½T_c²/k stored at the lock-up, as much lost in the damper while the
  // spring took up T_c, docs/time-domain.md); the open clutch's drag c_reg·w before t_on
  // (<= 5e-5·100²·0.01 = 5e-3 J).
  std::ostringstream csv;
  const models::Model m =
      testing::model_from_json(two_discs(10, 30, 100, R"("torque_capacity_nm": 5000,
                                                            "engagement_start_s": 0.01)"));
  const SimulateResult r = run_simulate(m, run_for(0.4, &csv));
  ASSERT_EQ(r.clutches.size(), 1u);
  const ClutchHistory& c = r.clutches[0];
  EXPECT_NEAR(c.first_lock_up, 0.16, 1e-6);
  EXPECT_EQ(c.slip_phases, 1);
  EXPECT_FALSE(c.slipping_at_end);
  EXPECT_NEAR(c.dissipated_energy, 37500.0 - 0.25, 0.05);
  EXPECT_NEAR(c.capacity, 5000.0, 0.0);
  // The first slipping sample's: at most one sample interval h (2π/(32·√(2k/J1)) = 4.4e-5 s)
  // after t_on, where Δω has dropped by T_c/J_eq·h = 0.029 rad/s.
  EXPECT_LE(c.max_slip_speed, 100.0);
  EXPECT_GE(c.max_slip_speed, 100.0 - 5000.0 / 7.5 * 4.4e-5);
  // The stuck oscillation after the lock-up (ζ ≈ 0.18 at 580 Hz) has decayed at 0.4 s.
  EXPECT_NEAR(units::rpm_to_rad_per_s(last_value(csv.str(), "speed_a_rpm")), 25.0, 1e-6);
  EXPECT_NEAR(units::rpm_to_rad_per_s(last_value(csv.str(), "speed_b_rpm")), 25.0, 1e-6);
  EXPECT_NEAR(last_value(csv.str(), "clutch_cl_slip_rpm"), 0.0, 1e-6);
  EXPECT_NEAR(last_value(csv.str(), "clutch_cl_energy_j"), c.dissipated_energy, 1e-3);
  // The peak clutch torque is the slip torque T_c (the stuck torque of free inertias is 0).
  EXPECT_NEAR(c.peak_torque, 5000.0, 0.01);
}

TEST(Clutch, DrivenAtConstantSpeedSlipTimeIsJ2OmegaOverTc) {
  // J1 = 3e7 kg·m² at Ω = 100 rad/s stands for a drive at constant speed (its speed drops by
  // J2·Ω/J1 = 1e-4 rad/s); J2 = 30 from rest, T_c = 5000 N·m from t = 0:
  //   t_s = J2·Ω/T_c·J1/(J1 + J2) = 0.6 s·(1 − 1e-6) = 0.5999994 s,
  //   E = ½J_eqΩ² = ½·30·100²·(1 − 1e-6) = 149 999.85 J (as much as J2's kinetic energy gain,
  //   the drive supplies twice that), less T_c²/k = 0.25 J (above).
  const models::Model m =
      testing::model_from_json(two_discs(3e7, 30, 100, R"("torque_capacity_nm": 5000)"));
  const SimulateResult r = run_simulate(m, run_for(0.8));
  ASSERT_EQ(r.clutches.size(), 1u);
  EXPECT_NEAR(r.clutches[0].first_lock_up, 0.5999994, 2e-6);
  EXPECT_NEAR(r.clutches[0].dissipated_energy, 149999.85 - 0.25, 0.2);
  EXPECT_EQ(r.clutches[0].slip_phases, 1);
}

TEST(Clutch, LinearCapacityRampSlipTimeFromTheIntegralOfTheCapacity) {
  // T_c(τ) = T_max·τ/t_r (τ from the start of the engagement), then T_max. Lock-up when the
  // capacity's impulse ∫T_c dτ equals J_eq·Δω₀:
  //   within the ramp (J_eqΔω₀ <= T_max·t_r/2): T_max·t_s²/(2t_r) = J_eqΔω₀,
  //     t_s = √(2·J_eq·Δω₀·t_r/T_max);
  //   after it: T_max·t_r/2 + T_max·(t_s − t_r) = J_eqΔω₀, t_s = t_r/2 + J_eqΔω₀/T_max.
  // Driven (J1 = 3e7 at 100 rad/s, J2 = 30, J_eq = 30·(1 − 1e-6)), T_max = 5000, t_r = 2 s:
  // J_eqΔω₀ = 3000 <= 5000 N·m·s, t_s = √(2·3000·2/5000)·(1 − 5e-7) = 1.5491926 s; the same ramp
  // as a table (0, 1, 2 s → 0, 0.5, 1) gives the same.
  const double within = std::sqrt(2.0 * 3000.0 * 2.0 / 5000.0) * (1 - 5e-7);
  EXPECT_NEAR(within, 1.5491926, 1e-7);
  for (const char* ramp :
       {R"("engagement_time_s": 2)",
        R"("engagement_profile": {"time_s": [0, 1, 2], "fraction": [0, 0.5, 1]})"}) {
    const models::Model m = testing::model_from_json(
        two_discs(3e7, 30, 100, std::string(R"("torque_capacity_nm": 5000, )") + ramp));
    const SimulateResult r = run_simulate(m, run_for(1.8));
    EXPECT_NEAR(r.clutches[0].first_lock_up, within, 2e-6) << ramp;
  }
  // Free (J1 = 10, J2 = 30, Δω₀ = 100, T_max = 5000) with t_r = 0.2 s from 10 ms: J_eqΔω₀ = 750 >
  // T_max·t_r/2 = 500, so t_s = 0.1 + 750/5000 = 0.25 s (docs/research/transients.md §4: 0.250 s),
  // and E = ½J_eqΔω₀² = 37 500 J still, less ½T_c²/k = 0.125 J, the spring's energy at the
  // lock-up: the ramp charges the spring quasi-statically (its damper takes
  // c·(T_max/(k·t_r))²·t_r = 1.25e-4 J, not the ½T_c²/k of a step).
  const models::Model m = testing::model_from_json(two_discs(10, 30, 100, R"(
      "torque_capacity_nm": 5000, "engagement_start_s": 0.01, "engagement_time_s": 0.2)"));
  const SimulateResult r = run_simulate(m, run_for(0.4));
  EXPECT_NEAR(r.clutches[0].first_lock_up - r.clutches[0].engagement_start, 0.25, 1e-6);
  EXPECT_NEAR(r.clutches[0].dissipated_energy, 37500.0 - 0.125, 0.05);
}

TEST(Clutch, StickHoldsBelowTheCapacityAndBreaksAwayAboveIt) {
  // After the free lock-up of the first test (0.16 s, 25 rad/s), a braking torque T_ev at b from
  // 0.3 s, ramped over 20 ms (12 periods of the stuck mode, √(k/J_eq) = 3651 rad/s, ζ = 0.18).
  // Stuck, the pair decelerates as one body, ω̇ = T_ev/(J1 + J2), and the clutch must transmit the
  // torque that decelerates J1: T = −J1·T_ev/(J1 + J2).
  //   T_ev = −8000 N·m: T = 2000 N·m < T_c = 5000 N·m, it holds (one slip phase, T = 2000 at the
  //   end);
  //   T_ev = −24000 N·m: T would be 6000 > T_c: it breaks away when −J1·T_ev(t)/40 reaches
  //   5000, at T_ev = −20000 N·m, 0.3 s + (20000/24000)·20 ms = 0.3166667 s, plus the stuck
  //   mode's lag behind a ramp, 2ζ/ω_n = 1.0e-4 s: at t_b = 0.3167667 s; then it slips on at
  //   T = T_c: ω̇1 = −T_c/J1 = −500, ω̇2 = (T_c + T_ev)/J2, so the slip speed's rate is
  //   ẇ = −500 − 166.67 − T_ev/30: 40000·(t − 0.3) − 666.67 on the ramp (4.0 at t_b), 133.33
  //   rad/s² after it (0.32 s): w(0.5) = ½·(4.0 + 133.33)·(0.32 − t_b) + 133.33·0.18 = 24.222.
  for (const double brake : {-8000.0, -24000.0}) {
    std::ostringstream csv;
    const models::Model m = testing::model_from_json(
        two_discs(10, 30, 100, R"("torque_capacity_nm": 5000, "engagement_start_s": 0.01)",
                  fmt::format(R"(, "events": [{{"disc": "b", "start_s": 0.3, "time_s": [0, 0.02, 1],
                                     "torque_nm": [0, {0}, {0}]}}])",
                              brake)));
    const SimulateResult r = run_simulate(m, run_for(0.5, &csv));
    const ClutchHistory& c = r.clutches[0];
    EXPECT_NEAR(c.first_lock_up, 0.16, 1e-6);
    if (brake == -8000.0) {
      EXPECT_EQ(c.slip_phases, 1);
      EXPECT_FALSE(c.slipping_at_end);
      EXPECT_NEAR(last_value(csv.str(), "clutch_cl_torque_nm"), 2000.0, 0.5);
      EXPECT_NEAR(last_value(csv.str(), "clutch_cl_slip_rpm"), 0.0, 1e-3);
    } else {
      EXPECT_EQ(c.slip_phases, 2);
      EXPECT_TRUE(c.slipping_at_end);
      EXPECT_DOUBLE_EQ(c.last_lock_up, c.first_lock_up);  // the second phase does not end
      EXPECT_NEAR(last_value(csv.str(), "clutch_cl_torque_nm"), 5000.0, 0.01);
      const double slip = 0.5 * (4.0 + 400.0 / 3.0) * (0.32 - 0.3167667) + 400.0 / 3.0 * 0.18;
      EXPECT_NEAR(units::rpm_to_rad_per_s(last_value(csv.str(), "clutch_cl_slip_rpm")), slip,
                  1e-3 * slip);
    }
  }
}

TEST(Clutch, PeakShaftTorqueAfterLockUpIsTheFreeVibrationStartedThere) {
  // A drive at constant speed (J1 = 1e9 kg·m² at Ω = 30 rad/s), the clutch (k_c = 1e9 N·m/rad,
  // c_c = 1.8e4 N·m·s/rad, stiff and damped), the driven hub J2 = 2 and, on the undamped shaft
  // k_s = 5e3 N·m/rad, J3 = 8 kg·m², both at rest. Capacity ramp T_c = r·t, r = 1e5 N·m/s.
  // Independent computation (the twist x = θ2 − θ3 from rest under the torque r·t at J2):
  //   x'' + ω_n²x = r·t/J2, ω_n² = k_s(J2 + J3)/(J2·J3):  x = r/(J2ω_n²)·(t − sin(ω_n t)/ω_n),
  //   v = ẋ = r/(J2ω_n²)·(1 − cos ω_n t); J2's speed ω2 = r·t²/(2(J2 + J3)) + J3/(J2 + J3)·v.
  // Lock-up at ω2(t_s) = Ω (first root, bisection below). Then J2 turns at Ω and J3 swings on
  // k_s: x'' = −(k_s/J3)·x from (x0, v0), amplitude √(x0² + (v0/ω3)²), ω3 = √(k_s/J3), if the
  // clutch holds (its torque is then k_s·x, below T_c(t) = r·t: one slip phase, checked). Here
  // t_s ≈ 0.041 s and the swing after the lock-up, ≈ 5.8e3 N·m, is 2.6 × the largest |k_s·x|
  // while slipping: the lock-up sets the peak. Departures: J1's speed drops by
  // (J2 + J3)·Ω/J1 = 3e-7 rad/s; the clutch's compliance k_s/k_c = 5e-6.
  const double j2 = 2, j3 = 8, ks = 5e3, omega = 30, rate = 1e5;
  const double wn = std::sqrt(ks * (j2 + j3) / (j2 * j3)), w3 = std::sqrt(ks / j3);
  const double amp = rate / (j2 * wn * wn);
  auto twist = [&](double t) { return amp * (t - std::sin(wn * t) / wn); };
  auto rate_of_twist = [&](double t) { return amp * (1 - std::cos(wn * t)); };
  auto hub_speed = [&](double t) {
    return rate * t * t / (2 * (j2 + j3)) + j3 / (j2 + j3) * rate_of_twist(t);
  };
  double lo = 0, hi = 0;
  for (double t = 0; hub_speed(t) < omega; t += 1e-5) lo = t, hi = t + 1e-5;
  for (int i = 0; i < 60; ++i) (hub_speed(0.5 * (lo + hi)) < omega ? lo : hi) = 0.5 * (lo + hi);
  const double ts = 0.5 * (lo + hi);
  double slipping_peak = 0;
  for (double t = 0; t < ts; t += 1e-6) slipping_peak = std::max(slipping_peak, ks * twist(t));
  const double x0 = twist(ts), v0 = rate_of_twist(ts);
  const double locked_peak = ks * std::sqrt(x0 * x0 + v0 * v0 / (w3 * w3));
  ASSERT_GT(locked_peak, 1.01 * slipping_peak);  // the lock-up sets the peak
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "lockup",
    "discs": [{"id": "drive", "inertia": 1e9}, {"id": "hub", "inertia": 2},
              {"id": "load", "inertia": 8}],
    "shafts": [{"id": "cl", "from": "drive", "to": "hub", "stiffness": 1e9, "damping": 1.8e4},
               {"id": "s", "from": "hub", "to": "load", "stiffness": 5e3}],
    "initial": {"speeds_rad_s": {"drive": 30}},
    "clutches": [{"shaft": "cl", "torque_capacity_nm": 1e5, "engagement_time_s": 1}]})");
  const SimulateResult r = run_simulate(m, run_for(0.4));
  ASSERT_EQ(r.clutches.size(), 1u);
  EXPECT_NEAR(r.clutches[0].first_lock_up, ts, 1e-5);
  EXPECT_EQ(r.clutches[0].slip_phases, 1);
  EXPECT_NEAR(r.shafts[1].peak_torque, locked_peak, 1e-3 * locked_peak);
  EXPECT_GT(r.shafts[1].peak_time, ts);
}

TEST(Clutch, ResultJsonAndSteadyStateWithoutDuration) {
  const models::Model m =
      testing::model_from_json(two_discs(10, 30, 100, R"("torque_capacity_nm": 5000,
                                                            "engagement_start_s": 0.01)"));
  const SimulateResult r = run_simulate(m, run_for(0.3));
  const nlohmann::json j = simulate_to_json(m, r, nullptr);
  const nlohmann::json& c = j["transient"]["clutches"][0];
  EXPECT_EQ(c["shaft"], "cl");
  EXPECT_DOUBLE_EQ(c["lock_up_s"].get<double>(), r.clutches[0].first_lock_up);
  EXPECT_DOUBLE_EQ(c["slip_time_s"].get<double>(), r.clutches[0].first_lock_up - 0.01);
  EXPECT_DOUBLE_EQ(c["dissipated_energy_j"].get<double>(), r.clutches[0].dissipated_energy);
  EXPECT_EQ(c["slip_phases"], 1);
  // Driven by the clutch only: a run needs a duration.
  SimulateOptions o = run_for(0);
  EXPECT_THROW(run_simulate(m, o), OptionError);
}

/// The analytic Jacobian of a line with a clutch against central differences, and the
/// structured Newton solve (block elimination of the extra states) against I − γJ: stuck with
/// the clutch's damper, slipping without it (with a damper the slipping Newton matrix keeps
/// the damper's c, docs/time-domain.md).
void check_clutch_jacobian(double damping, double extension) {
  const models::Model m = testing::model_from_json(fmt::format(R"({{"torsim": 1, "name": "jac",
    "discs": [{{"id": "a", "inertia": 5}}, {{"id": "b", "inertia": 2}}, {{"id": "c", "inertia": 1}}],
    "shafts": [{{"id": "s1", "from": "a", "to": "b", "stiffness": 3e5, "damping": {}}},
               {{"id": "s2", "from": "b", "to": "c", "stiffness": 1e5, "damping": 10}}],
    "clutches": [{{"shaft": "s1", "torque_capacity_nm": 100, "initial": "engaged"}}]}})",
                                                               damping));
  TimeDomainOptions td;
  ShaftLineSystem system(m, td, SpeedProfile{30.0, 0.0}, 100.0);
  const int n = system.size();
  ASSERT_EQ(n, 8);  // 3 discs, e and E
  std::vector<double> y(static_cast<std::size_t>(n)), f1(y.size()), f2(y.size());
  for (int i = 0; i < 6; ++i) y[static_cast<std::size_t>(i)] = 1e-3 * std::sin(1.0 + i);
  y[6] = extension;  // k·e = 3e5·e against the capacity 100 N·m
  y[7] = 12.0;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(n, n);
  system.jacobian(0.01, y.data(), [&](int r, int c, double v) { jac(r, c) += v; });
  const double h = 1e-9;
  double worst = 0;
  for (int j = 0; j < n; ++j) {
    std::vector<double> yp = y, ym = y;
    yp[static_cast<std::size_t>(j)] += h;
    ym[static_cast<std::size_t>(j)] -= h;
    system.rhs(0.01, yp.data(), f1.data());
    system.rhs(0.01, ym.data(), f2.data());
    for (int i = 0; i < n; ++i) {
      const double fd =
          (f1[static_cast<std::size_t>(i)] - f2[static_cast<std::size_t>(i)]) / (2 * h);
      worst = std::max(worst, std::abs(fd - jac(i, j)));
    }
  }
  // The law is piecewise linear (and bilinear in Ė): central differences within one piece are
  // exact but for rounding, |f|·1e-16/h relative to the largest entry.
  EXPECT_LT(worst, 1e-6 * jac.cwiseAbs().maxCoeff()) << "e = " << extension;
  for (const double gamma : {1e-5, 3e-3}) {
    system.newton_factor(0.01, y.data(), gamma);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) b[i] = std::cos(0.3 * i);
    Eigen::VectorXd x = b;
    system.newton_solve(x.data());
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n) - gamma * jac;
    EXPECT_LT((a * x - b).norm(), 1e-9 * (a.norm() * x.norm())) << "γ = " << gamma;
  }
}

TEST(ClutchSystem, AnalyticJacobianAndNewtonSolveStuck) {
  check_clutch_jacobian(20, 1e-4);  // |k·e + c·w| ≈ 30 N·m < 100 N·m
}

TEST(ClutchSystem, AnalyticJacobianAndNewtonSolveSlipping) {
  check_clutch_jacobian(0, 1e-3);  // k·e = 300 N·m > 100 N·m
}

/// The error a scenario text gives, as "path: expected".
std::string input_error(const std::string& text) {
  try {
    models::parse_scenario(text, "s.json");
  } catch (const InputError& e) {
    return e.json_path() + ": " + e.expected();
  }
  return "accepted";
}

TEST(ClutchInput, BadKeysAreInputErrorsWithTheirPaths) {
  const std::string base = R"({"torsim": 1, "name": "x",
    "discs": [{"id": "a", "inertia": 5}, {"id": "b", "inertia": 2}, {"id": "c", "inertia": 2}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 3e5},
               {"id": "w", "from": "b", "to": "c", "stiffness": 3e5, "loss_factor": 0.1},
               {"id": "g", "from": "c", "to": "ground", "stiffness": 3e5}])";
  auto with = [&](const std::string& clutch) {
    const std::string e = input_error(base + R"(, "clutches": [)" + clutch + "]}");
    return e.substr(0, e.find(':'));
  };
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100})"), "accepted");
  EXPECT_EQ(with(R"({"shaft": "s", "friction": {"coefficient": 0.3, "clamp_force_n": 1e4,
                     "inner_radius_mm": 100, "outer_radius_mm": 150, "surfaces": 4},
                     "engagement_start_s": 1, "engagement_profile": {"time_s": [0, 0.5],
                     "fraction": [0.2, 1]}})"),
            "accepted");
  EXPECT_EQ(with(R"({"shaft": "x", "torque_capacity_nm": 100})"), "/clutches/0/shaft");
  EXPECT_EQ(with(R"({"shaft": "w", "torque_capacity_nm": 100})"), "/clutches/0/shaft");
  EXPECT_EQ(with(R"({"shaft": "g", "torque_capacity_nm": 100})"), "/clutches/0/shaft");
  EXPECT_EQ(with(R"({"shaft": "s"})"), "/clutches/0");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 0})"), "/clutches/0/torque_capacity_nm");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100, "friction": {}})"), "/clutches/0");
  EXPECT_EQ(with(R"({"shaft": "s", "friction": {"coefficient": 0.3, "clamp_force_n": 1e4,
                     "inner_radius_mm": 150, "outer_radius_mm": 100}})"),
            "/clutches/0/friction/outer_radius_mm");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100, "initial": "engaged",
                     "engagement_time_s": 1})"),
            "/clutches/0/engagement_time_s");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100, "initial": "half"})"),
            "/clutches/0/initial");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100, "engagement_time_s": 1,
                     "engagement_profile": {"time_s": [0, 1], "fraction": [0, 1]}})"),
            "/clutches/0/engagement_profile");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100,
                     "engagement_profile": {"time_s": [0.1, 1], "fraction": [0, 1]}})"),
            "/clutches/0/engagement_profile/time_s");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100,
                     "engagement_profile": {"time_s": [0, 1], "fraction": [0, 1.5]}})"),
            "/clutches/0/engagement_profile/fraction/1");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100,
                     "engagement_profile": {"time_s": [0, 1, 2], "fraction": [0, 1]}})"),
            "/clutches/0/engagement_profile/fraction");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100}, {"shaft": "s",
                     "torque_capacity_nm": 100})"),
            "/clutches/1/shaft");
  EXPECT_EQ(with(R"({"shaft": "s", "torque_capacity_nm": 100, "colour": 1})"),
            "/clutches/0/colour");
  // The friction data: T = N·μ·F·(r_o + r_i)/2 = 4·0.3·1e4·0.125 = 1500 N·m.
  const models::Scenario sc = models::parse_scenario(
      base + R"(, "clutches": [{"shaft": "s", "friction": {"coefficient": 0.3,
        "clamp_force_n": 1e4, "inner_radius_mm": 100, "outer_radius_mm": 150, "surfaces": 4}}]})",
      "s.json");
  EXPECT_NEAR(sc.clutches[0].capacity, 1500.0, 1e-9);
}

}  // namespace
}  // namespace torsim::engine
