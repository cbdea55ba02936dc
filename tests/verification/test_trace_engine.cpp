/// Verification of the whole frequency-domain chain on an engine excited by a measured cylinder
/// pressure trace: scenarios/genset_mwm6_trace.json (the MWM trace of
/// scenarios/data/mwm6_pressure.csv in bar, scaled by mwm6_peak_pressure.csv), loaded
/// through the scenario loader, then excitation, forced response and Campbell.

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/campbell.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/jobs/study_options.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/errors.hpp"
#include "models/input/scenario_loader.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

constexpr double kPi = std::numbers::pi;

models::Scenario trace_scenario() {
  return models::load_scenario(testing::source_dir() + "/scenarios/genset_mwm6_trace.json");
}

models::Model trace_model() {
  return models::build_model(trace_scenario());
}

double rpm(double n) {
  return n * kPi / 30.0;
}

TEST(TraceEngine, MeanTorqueIsTheIndicatedWorkOfTheRawTrace) {
  // docs/references.md §4.4: a four-stroke cylinder's mean torque is W_i/(4π), W_i = ∮(p − p_cc)
  // dV. Reference: W_i by the trapezoidal rule on the CSV itself (MPa), V(θ) = A·x(θ) with the
  // exact piston stroke x = r(1 − cos θ) + l(1 − √(1 − (r/l)² sin² θ)), the crankcase term
  // integrating to zero over the cycle; the loader's trace is scaled by the peak-pressure table
  // (the part above the crankcase pressure), recomputed below from the table.
  const models::Model model = trace_model();
  const excitation::LineExcitation line(model);
  ASSERT_TRUE(line.engine().has_value());
  const double p_cc = 1e5;
  const double bore = 0.105, r = 0.137 / 2, l = 0.207, area = kPi * bore * bore / 4;
  std::istringstream csv(
      testing::read_file(testing::source_dir() + "/scenarios/data/mwm6_pressure.csv"));
  std::vector<double> angle, pressure;
  for (std::string row; std::getline(csv, row);) {
    const auto semi = row.find(';');
    angle.push_back(std::stod(row.substr(0, semi)) * kPi / 180);
    pressure.push_back(std::stod(row.substr(semi + 1)) * 1e6);
  }
  // The trace's θ = 360° is firing TDC; the piston position only depends on θ mod 2π.
  auto volume = [&](double theta) {
    const double s = std::sin(theta);
    return area * (r * (1 - std::cos(theta)) + l * (1 - std::sqrt(1 - (r / l) * (r / l) * s * s)));
  };
  // ∮ p dV as Σ ½(p_i + p_{i+1})(V_{i+1} − V_i) on the linear interpolant's nodes is only
  // second-order accurate; refine each interval into 64 sub-steps of the interpolated p.
  double work = 0.0, peak = 0.0;
  for (std::size_t i = 0; i + 1 < angle.size(); ++i) {
    for (int j = 0; j < 64; ++j) {
      const double t0 = angle[i] + (angle[i + 1] - angle[i]) * j / 64.0;
      const double t1 = angle[i] + (angle[i + 1] - angle[i]) * (j + 1) / 64.0;
      const double p0 = pressure[i] + (pressure[i + 1] - pressure[i]) * j / 64.0;
      const double p1 = pressure[i] + (pressure[i + 1] - pressure[i]) * (j + 1) / 64.0;
      work += 0.5 * (p0 + p1 - 2 * p_cc) * (volume(t1) - volume(t0));
    }
    peak = std::max({peak, pressure[i], pressure[i + 1]});
  }
  // The loader scales the part above p_cc by s = (p_peak,table(n) − p_cc)/(max p − p_cc)
  // (excitation/cylinder.hpp), p_peak,table linear in n between the rows of
  // mwm6_peak_pressure.csv (MPa): recomputed here from the CSV, then T_mean = s·W_i/(4π).
  std::istringstream table(
      testing::read_file(testing::source_dir() + "/scenarios/data/mwm6_peak_pressure.csv"));
  std::vector<double> table_rpm, table_peak;
  for (std::string row; std::getline(table, row);) {
    const auto semi = row.find(';');
    table_rpm.push_back(std::stod(row.substr(0, semi)));
    table_peak.push_back(std::stod(row.substr(semi + 1)) * 1e6);
  }
  const excitation::EngineExcitation& engine = *line.engine();
  for (double n : {1000.0, 1500.0, 1800.0}) {
    std::size_t i = 0;
    while (i + 2 < table_rpm.size() && table_rpm[i + 1] < n) ++i;
    const double f = (n - table_rpm[i]) / (table_rpm[i + 1] - table_rpm[i]);
    const double p_peak = table_peak[i] + f * (table_peak[i + 1] - table_peak[i]);
    const double scale = (p_peak - p_cc) / (peak - p_cc);
    const excitation::CylinderHarmonics h = engine.cylinder_harmonics(rpm(n));
    EXPECT_NEAR(h.gas_scale, scale, 1e-6 * scale) << n << " rpm";
    // 2e-4: the 64-fold refined trapezoid on the piecewise-linear trace (the loader's own
    // integral is an FFT of 4096 samples of the same interpolant).
    EXPECT_NEAR(h.mean_torque, scale * work / (4 * kPi), 2e-4 * scale * work / (4 * kPi))
        << n << " rpm";
  }
}

TEST(TraceEngine, ForcedEnergyBalanceAndMisfireOrders) {
  // Energy balance per order (input power of the harmonic torques = power dissipated by every
  // damper and loss factor) holds for any linear steady state; misfire of cylinder 1 raises the
  // 0.5th and 1st order torque in the crankshaft (docs/references.md §4.6: those orders cancel in
  // the vector sum of a 6-cylinder four-stroke engine with even firing, a missing cylinder does
  // not).
  const models::Model model = trace_model();
  const std::vector<double> speeds = {rpm(1200), rpm(1500)};
  const ForcedResult firing = run_forced(model, speeds);
  const ForcedResult misfire = run_forced(model, speeds, {.misfiring = std::vector<int>{1}});
  for (std::size_t v = 0; v < speeds.size(); ++v) {
    for (std::size_t k = 0; k < firing.orders.size(); ++k) {
      const auto vi = static_cast<Eigen::Index>(v), ki = static_cast<Eigen::Index>(k);
      EXPECT_NEAR(firing.input_power(vi, ki), firing.dissipated_power(vi, ki),
                  1e-9 * firing.input_power.row(vi).cwiseAbs().maxCoeff());
    }
  }
  // The throw shaft between cylinders 3 and 4 (index 4: damper, nose, throw12, throw23, throw34).
  const ShaftResponse& a = firing.shafts[4];
  const ShaftResponse& b = misfire.shafts[4];
  ASSERT_EQ(model.shafts[4].id, "throw34");
  const std::vector<double>& orders = firing.orders;
  int checked = 0;
  for (std::size_t k = 0; k < orders.size(); ++k) {
    if (orders[k] != 0.5 && orders[k] != 1.0) continue;
    const auto ki = static_cast<Eigen::Index>(k);
    for (Eigen::Index v = 0; v < 2; ++v) {
      // Firing: the 0.5th and 1st order phasors of six cylinders sum to ~0 at every throw, so
      // the residue is only from the crankshaft's elasticity (well below the misfire value).
      EXPECT_GT(b.order_torque(v, ki), 5.0 * a.order_torque(v, ki)) << "order " << orders[k];
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4);  // orders 0.5 and 1 at both speeds
}

TEST(TraceEngine, SixthOrderIsAMajorCriticalOfTheEngineMode) {
  // docs/references.md §4.6: for a 6-cylinder four-stroke engine with firing order 1-5-3-6-2-4 the
  // orders 3, 6, 9, 12 are major (all throws in phase). The engine mode (mode 4 of the eigen
  // solution, the first with its node in the crankshaft) crosses the 6th order at n = f·60/6.
  const models::Model model = trace_model();
  const CampbellResult c =
      run_campbell(model, campbell_options(models::study_of(trace_scenario()), "campbell"));
  const ModesResult m = compute_modes(model, ModesOptions{});
  ASSERT_GT(m.modes.size(), 3u);
  bool found = false;
  for (const CriticalSpeed& s : c.critical_speeds) {
    if (s.order != 6.0 || s.mode != 4) continue;
    found = true;
    EXPECT_TRUE(s.major);
    EXPECT_NEAR(s.speed, s.omega / 6.0, 1e-12 * s.speed);
    EXPECT_NEAR(s.omega, m.modes[3].omega, 1e-9 * s.omega);
  }
  EXPECT_TRUE(found);
}

TEST(HarmonicsEngine, MeanTorqueFromTheMeanIndicatedPressure) {
  // scenarios/genset_6l.json: bore 170 mm, stroke 210 mm, p_mi = 22 bar, four-stroke:
  // V_s = π/4·0.17²·0.21 = 4.76674e-3 m³, W_i = p_mi·V_s = 10486.8 J per cycle,
  // T_mean = W_i/(4π) = 834.488 N·m per cylinder (docs/references.md §4.4), 6 cylinders.
  const models::Model model = models::build_model(
      models::load_scenario(testing::source_dir() + "/scenarios/genset_6l.json"));
  const excitation::LineExcitation line(model);
  const double expected = 22e5 * kPi / 4 * 0.17 * 0.17 * 0.21 / (4 * kPi);
  EXPECT_NEAR(expected, 834.488, 1e-3);
  EXPECT_NEAR(line.engine()->mean_torque(rpm(1500)), 6 * expected, 1e-9 * expected);
  // A misfiring cylinder of a harmonics table has no gas torque (excitation/cylinder.hpp).
  EXPECT_NEAR(line.engine()->mean_torque(rpm(1500), std::vector<int>{2}), 5 * expected,
              1e-9 * expected);
}

TEST(HarmonicsEngine, MeanIndicatedPressureOnlyWithHarmonics) {
  std::string text =
      testing::read_file(testing::source_dir() + "/scenarios/genset_mwm6_trace.json");
  text.replace(text.find("\"cycle\""), 7, "\"mean_indicated_pressure_bar\": 20, \"cycle\"");
  try {
    (void)models::parse_scenario(text, "trace.json");
    FAIL() << "accepted mean_indicated_pressure_bar with a pressure trace";
  } catch (const InputError& e) {
    EXPECT_EQ(e.json_path(), "/engine/mean_indicated_pressure_bar");
  }
}

}  // namespace
}  // namespace torsim::engine
