/// Unit tests of assess_passages (engine/assessment/passage.hpp) on series given by hand: every
/// expected number is written out from the formulas of docs/assessment.md.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/assessment/passage.hpp"
#include "engine/output/assessment_json.hpp"
#include "models/core/errors.hpp"

namespace torsim::engine {
namespace {

constexpr double kRated = 100.0;  // [rad/s]

/// τ_T by hand at σ_B = 440 MPa, C_K = 1 (docs/references.md §1.3):
/// 1.7·(440 + 160)/18·C_D(d)·(3 − 2λ²) MPa, C_D = 0.35 + 0.93·d_mm^−0.2.
double tau_t(double d_mm, double lambda) {
  const double cd = 0.35 + 0.93 * std::pow(d_mm, -0.2);
  return 1.7 * 600.0 / 18 * cd * (3 - 2 * lambda * lambda) * 1e6;
}

double modulus(double d_mm, double di_mm) {
  const double d = d_mm * 1e-3, di = di_mm * 1e-3;
  return M_PI * (std::pow(d, 4) - std::pow(di, 4)) / (16 * d);
}

models::LimitsSpec limits() {
  models::LimitsSpec l;
  models::ShaftLimit s;
  s.rule = models::ShaftRule::kIacsM68;
  s.tensile_strength = 440e6;
  l.shafts["s"] = s;
  models::CouplingLimit c;
  c.tkmax = 1000.0;
  l.couplings["k"] = c;
  return l;
}

/// Three windows at λ = 0.5, 0.7, 0.9; shaft s with two sections (Ø100 solid, Ø110/80), each
/// with its own torque; coupling k with a peak |T| per window.
PassageSeries passage(const std::string& direction, double scale) {
  PassageSeries p;
  p.direction = direction;
  p.speeds = {50.0, 70.0, 90.0};
  p.times = {1.0, 2.0, 3.0};
  PassageShaft s;
  s.series.vibratory_torque = {0, 0, 0};  // not used without diameter_mm
  SectionSeries a, b;
  a.where = {"section 1 (D 100 mm)", 0.100, 0.0, 0};
  a.vibratory_torque = {10e3 * scale, 12e3 * scale, 90e3 * scale};
  b.where = {"section 2 (D 110 mm, d 80 mm)", 0.110, 0.080, 1};
  b.vibratory_torque = {10e3 * scale, 11e3 * scale, 90e3 * scale};
  s.series.sections = {a, b};
  p.shafts["s"] = s;
  PassageShaft k;
  k.series.vibratory_torque = {0, 0, 0};
  k.peak_torque = {400 * scale, 1100 * scale, 300 * scale};
  k.transmitted = true;
  p.shafts["k"] = k;
  return p;
}

TEST(PassageChecks, WorstSectionWindowAndPassageWithLambdaAboveTransientEndIgnored) {
  const std::vector<PassageSeries> ps{passage("run-up", 1.0), passage("run-down", 1.2)};
  const PassageAssessment a = assess_passages(limits(), ps, kRated);
  ASSERT_EQ(a.checks.size(), 2u);
  ASSERT_EQ(a.points.size(), 4u);
  // M68, run-up: window 3 (λ = 0.9 > 0.8) is not evaluated although its torque is 7× larger.
  // Window 2 (λ = 0.7): section 1 τ = 12e3/W_p(100), section 2 τ = 11e3/W_p(110/80), each over
  // its own τ_T(d).
  const double r1 = 12e3 / modulus(100, 0) / tau_t(100, 0.7);
  const double r2 = 11e3 / modulus(110, 80) / tau_t(110, 0.7);
  const double up = std::max(r1, r2);
  const PassagePoint& m_up = a.points[0];
  EXPECT_EQ(m_up.kind, "m68_transient_passage");
  EXPECT_EQ(m_up.direction, "run-up");
  EXPECT_NEAR(m_up.ratio, up, 1e-12 * up);
  EXPECT_DOUBLE_EQ(m_up.speed, 70.0);
  EXPECT_DOUBLE_EQ(m_up.time, 2.0);
  EXPECT_EQ(m_up.section, r2 > r1 ? "section 2 (D 110 mm, d 80 mm)" : "section 1 (D 100 mm)");
  // The run-down has 1.2× the torques: the check is its worst window.
  const Check& m = a.checks[0];
  EXPECT_EQ(m.passage, "run-down");
  EXPECT_NEAR(m.worst_ratio, 1.2 * up, 1e-12 * up);
  EXPECT_DOUBLE_EQ(m.at_time, 2.0);
  EXPECT_EQ(m.pass, 1.2 * up <= 1.0);
  // T_Kmax: the largest |T| per window over T_Kmax = 1000 N·m at every λ: 1100·1.2/1000.
  const Check& k = a.checks[1];
  EXPECT_EQ(k.kind, "coupling_peak_torque_passage");
  EXPECT_EQ(k.element, "k");
  EXPECT_NEAR(k.worst_ratio, 1.32, 1e-12);
  EXPECT_FALSE(k.pass);
  EXPECT_EQ(k.passage, "run-down");
  EXPECT_DOUBLE_EQ(k.at_speed, 70.0);
  EXPECT_NE(k.note.find("transmitted torque"), std::string::npos);
  // JSON: the worst window per check and passage, stresses in MPa.
  const auto j = passages_to_json(a)["windows"];
  ASSERT_EQ(j.size(), 4u);
  EXPECT_NEAR(j[0]["stress_mpa"].get<double>(), m_up.actual * 1e-6, 1e-12);
  EXPECT_DOUBLE_EQ(j[3]["torque_nm"].get<double>(), 1320.0);
  EXPECT_DOUBLE_EQ(j[3]["allowable_nm"].get<double>(), 1000.0);
}

TEST(PassageChecks, NoWindowAtOrBelowLambdaPointEightIsNotEvaluatedAndPasses) {
  PassageSeries p = passage("run-up", 1.0);
  p.speeds = {85.0, 90.0, 95.0};
  const PassageAssessment a = assess_passages(limits(), std::vector<PassageSeries>{p}, kRated);
  EXPECT_TRUE(std::isnan(a.points[0].ratio));
  EXPECT_TRUE(a.checks[0].pass);
  EXPECT_NE(a.checks[0].note.find("no window"), std::string::npos);
}

TEST(PassageChecks, ALimitedShaftWithoutSeriesIsAnInputError) {
  PassageSeries p = passage("run-up", 1.0);
  p.shafts.erase("k");
  EXPECT_THROW(assess_passages(limits(), std::vector<PassageSeries>{p}, kRated), InputError);
}

}  // namespace
}  // namespace torsim::engine
