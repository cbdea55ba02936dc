/// `torsim run`'s transient assessment of the passages (docs/run.md "Passages",
/// docs/assessment.md "Passages in the time domain") on a single-degree-of-freedom line with a
/// resonance at λ = 0.667: the run-up and, with a barred range, the run-down are assessed
/// against M68 τ_T, counted in the verdict and written to results.json; their ratio agrees with
/// an independent RK4 integration of the same ramps (tests/support/sdof_rk4.hpp) with τ_T and
/// W_p by hand.

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/output/assessment_json.hpp"
#include "models/core/units.hpp"
#include "tests/support/sample_models.hpp"
#include "tests/support/sdof_rk4.hpp"

namespace torsim::engine {
namespace {

// J = 1 kg·m², k = 1e4 N·m/rad (ω_n = 100 rad/s, 954.9 rpm), c = 4 N·m·s/rad (ζ = 2 %),
// torque F·cos φ at the disc. Continuous range 573–1432.394 rpm, rated 1432.394 rpm
// (150 rad/s): the resonance at λ = 0.667. M68 at d = 10 mm, σ_B = 400 MPa, C_K = 1:
// C_D = 0.35 + 0.93·10^−0.2 = 0.9368, τ_C(0.667) = 560/18·0.9368·(3 − 2·0.667²) = 61.5 MPa,
// τ_T = 1.7·τ_C = 104.6 MPa. The steady peak torque F/(2ζ√(1 − ζ²)) = 25.01·F gives
// τ = 16·25.01·F/(π·0.01³) = 127.4·F MPa: above τ_C for F >= 0.5 (a barred range), above τ_T for
// F >= 0.83.
constexpr double kJ = 1.0, kK = 1e4, kC = 4.0;
constexpr double kFromRpm = 573.0, kRatedRpm = 1432.394;
constexpr double kSigmaB = 400.0, kD = 10.0;

std::string scenario(double amplitude) {
  return fmt::format(R"({{"torsim": 1, "name": "sdof passage",
    "discs": [{{"id": "d", "inertia": {}}}],
    "shafts": [{{"id": "s", "from": "d", "to": "ground", "stiffness": {}, "damping": {}}}],
    "excitations": [{{"disc": "d", "order": 1, "amplitude": {}}}],
    "operating": {{"reference_disc": "d", "speed_min_rpm": {}, "speed_max_rpm": {},
                   "rated_speed_rpm": {}}},
    "limits": {{"shafts": {{"s": {{"rule": "iacs-m68", "tensile_strength_mpa": {},
                                   "diameter_mm": {}}}}}}},
    "analyses": {{"speed_step_rpm": 2}}}})",
                     kJ, kK, kC, amplitude, kFromRpm, kRatedRpm, kRatedRpm, kSigmaB, kD);
}

/// τ_T by hand (docs/references.md §1.3) at d = 10 mm, σ_B = 400 MPa, C_K = 1 [Pa]; NaN above
/// λ = 0.8.
double tau_t(double lambda) {
  if (lambda > 0.8) return std::nan("");
  const double cd = 0.35 + 0.93 * std::pow(kD, -0.2);
  return 1.7 * (kSigmaB + 160) / 18 * cd * (3 - 2 * lambda * lambda) * 1e6;
}

/// The worst τ/τ_T of the RK4 revolutions of the ramp from → to at the run's default rate (the
/// passage range in 20 s), W_p = π·d³/16.
double rk4_ratio(double amplitude, bool up) {
  const double lo = units::rpm_to_rad_per_s(kFromRpm), hi = units::rpm_to_rad_per_s(kRatedRpm);
  const double rate = (hi - lo) / 20.0;
  const testing::SdofRevolutions ref = testing::sdof_rk4_revolutions(
      {kJ, kK, kC, amplitude}, up ? lo : hi, up ? rate : -rate, 20.0, 2e-5);
  const double wp = M_PI * std::pow(kD * 1e-3, 3) / 16;
  const double rated = units::rpm_to_rad_per_s(kRatedRpm);
  double worst = 0;
  for (std::size_t i = 0; i < ref.half_range.size(); ++i) {
    const double q = ref.half_range[i] / wp / tau_t(ref.mean_speed[i] / rated);
    if (q > worst) worst = q;  // NaN (λ > 0.8) never is
  }
  return worst;
}

/// CVODE at the run's default tolerance with the actual excitation angle (cos(φ + x) adds
/// non-resonant orders of relative size x ≈ 4e-3 rad at the peak) against the linear RK4: 1e-3.
constexpr double kAgreement = 1e-3;

const Check* find(const std::vector<Check>& checks, const std::string& kind) {
  for (const Check& c : checks) {
    if (c.kind == kind) return &c;
  }
  return nullptr;
}

TEST(PassageRun, SteadyPeakBelowTauTThePassagesAreAssessedAndReported) {
  const RunJobResults r = testing::run_job_without_files(scenario(0.7), true);
  // The steady state: τ_T not exceeded (127.4·0.7 = 89 MPa < 104.6), τ_C is: a barred range.
  const Check* steady = find(r.assessment.checks, "m68_transient");
  ASSERT_NE(steady, nullptr);
  EXPECT_TRUE(steady->pass);
  EXPECT_NEAR(steady->worst_ratio, 127.4 * 0.7 / 104.6, 0.01);
  ASSERT_FALSE(r.assessment.barred_ranges.empty());
  // Both passages run and assessed.
  ASSERT_TRUE(r.rundown.has_value());
  ASSERT_TRUE(r.passage.has_value());
  ASSERT_EQ(r.passage->points.size(), 2u);
  const double up = rk4_ratio(0.7, true), down = rk4_ratio(0.7, false);
  EXPECT_NEAR(r.passage->points[0].ratio, up, kAgreement * up);
  EXPECT_NEAR(r.passage->points[1].ratio, down, kAgreement * down);
  // Below the steady-state ratio (a damped passage never reaches the steady peak).
  EXPECT_LT(std::max(up, down), steady->worst_ratio);
  const Check* c = find(r.passage->checks, "m68_transient_passage");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->pass);
  EXPECT_DOUBLE_EQ(c->worst_ratio,
                   std::max(r.passage->points[0].ratio, r.passage->points[1].ratio));
  EXPECT_TRUE(r.verdict.pass());
  EXPECT_NE(r.verdict.headline().find("normal firing and the passages"), std::string::npos)
      << r.verdict.headline();
  // results.json: the check with its passage and time, and each passage's worst window.
  const auto checks = passages_to_json(*r.passage)["checks"];
  bool written = false;
  for (const auto& j : checks) {
    if (j["kind"] != "m68_transient_passage") continue;
    written = true;
    EXPECT_EQ(j["passage"], c->passage);
    EXPECT_DOUBLE_EQ(j["at_time_s"].get<double>(), c->at_time);
    EXPECT_EQ(j["speed_range"], "passage");
  }
  EXPECT_TRUE(written);
  const auto points = passages_to_json(*r.passage)["windows"];
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1]["passage"], "run-down");
  EXPECT_NEAR(points[0]["stress_mpa"].get<double>(),
              points[0]["ratio"].get<double>() * points[0]["allowable_mpa"].get<double>(), 1e-9);
}

TEST(PassageRun, PassageAboveTauTFailsTheVerdict) {
  const RunJobResults r = testing::run_job_without_files(scenario(1.5), true);
  ASSERT_TRUE(r.passage.has_value());
  const double up = rk4_ratio(1.5, true), down = rk4_ratio(1.5, false);
  ASSERT_GT(std::max(up, down), 1.1);  // meant to fail clearly
  const Check* c = find(r.passage->checks, "m68_transient_passage");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
  EXPECT_NEAR(c->worst_ratio, std::max(up, down), kAgreement * std::max(up, down));
  EXPECT_FALSE(r.verdict.pass());
  bool listed = false;
  for (const VerdictFailure& f : r.verdict.failures)
    listed = listed || (f.kind == "m68_transient_passage" && f.element == "s" &&
                        f.case_name == kPassageCaseName);
  EXPECT_TRUE(listed);
}

TEST(PassageRun, WithoutABarredRangeOnlyTheRunUpIsAssessed) {
  // F = 0.2: τ = 25 MPa < τ_C = 61.5 MPa, no barred range, no run-down.
  const RunJobResults r = testing::run_job_without_files(scenario(0.2), true);
  EXPECT_TRUE(r.assessment.barred_ranges.empty());
  EXPECT_FALSE(r.rundown.has_value());
  ASSERT_TRUE(r.passage.has_value());
  ASSERT_EQ(r.passage->points.size(), 1u);
  EXPECT_EQ(r.passage->points[0].direction, "run-up");
  const double up = rk4_ratio(0.2, true);
  EXPECT_NEAR(r.passage->points[0].ratio, up, kAgreement * up);
}

TEST(PassageRun, TorsimRunWritesThePassagesToResultsJsonAndTheReport) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("torsim_passage_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.json") << scenario(1.5);
  const testing::CommandResult run =
      testing::run_torsim("run " + (dir / "scenario.json").string() + " --out " +
                          (dir / "out").string() + " --no-plots");
  // Exit 0: done, a failed check without --strict (docs/run.md "Exit codes").
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const nlohmann::json j =
      nlohmann::json::parse(testing::read_file((dir / "out" / "results.json").string()));
  ASSERT_TRUE(j.contains("rundown"));
  EXPECT_FALSE(j["rundown"]["speeds_rpm"].empty());
  const nlohmann::json& passages = j["assessment"]["passages"]["windows"];
  ASSERT_EQ(passages.size(), 2u);
  EXPECT_EQ(passages[0]["passage"], "run-up");
  EXPECT_EQ(passages[1]["passage"], "run-down");
  const double worst =
      std::max(passages[0]["ratio"].get<double>(), passages[1]["ratio"].get<double>());
  EXPECT_NEAR(worst, std::max(rk4_ratio(1.5, true), rk4_ratio(1.5, false)), kAgreement * worst);
  bool failed = false;
  for (const nlohmann::json& f : j["verdict"]["failures"])
    failed = failed || (f["kind"] == "m68_transient_passage" && f["case"] == kPassageCaseName);
  EXPECT_TRUE(failed);
  const std::string html = testing::read_file((dir / "out" / "report.html").string());
  EXPECT_NE(html.find("Transient assessment of the passages"), std::string::npos);
  EXPECT_NE(html.find("run-down"), std::string::npos);
  if (!std::getenv("TORSIM_KEEP_TEST_OUTPUT")) fs::remove_all(dir);
}

}  // namespace
}  // namespace torsim::engine
