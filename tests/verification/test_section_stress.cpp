/// Verification of the section stresses (models/section_stress.hpp) and of their use: every
/// section of a shaft is checked with its own geometry, by the forced response, the time domain
/// and the assessment alike (M68 with each section's own C_D). The model is a shaft of a 100 mm
/// solid section and a 110/80 mm hollow one: the hollow section has the smaller section modulus
/// though its outer diameter is larger, so "the section of smallest outer diameter" (what the
/// assessment took before) under-reports the stress by 4.3 %.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/assessment/assessment.hpp"
#include "models/section_stress.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

constexpr double kPi = std::numbers::pi;
/// Hand values quoted to 7 significant digits.
constexpr double kHand = 1e-6;
/// The same double-precision formula evaluated on two routes: rounding only.
constexpr double kExact = 1e-12;
/// Time domain against the frequency domain at rtol 1e-6 (tests/verification/test_time_domain.cpp).
constexpr double kTimeDomain = 1e-3;

/// Two discs on a stepped shaft (500 mm of Ø100 solid, then 500 mm of Ø110/80 hollow; steel),
/// free-free, driven at the engine end by orders 3 and 6, with an M68 limit (no diameter_mm:
/// every section is checked) or an allowable stress.
std::string stepped(const std::string& limit, bool fe) {
  return R"({"torsim": 1, "name": "stepped",
    "discs": [{"id": "engine", "inertia": 40, "damping": 60}, {"id": "load", "inertia": 25}],
    "shafts": [{"id": "line", "from": "engine", "to": "load", "damping": 300,)" +
         std::string(fe ? R"("distributed_inertia": true, "elements": 6,)" : "") +
         R"("sections": [{"length_mm": 500, "outer_diameter_mm": 100},
                      {"length_mm": 500, "outer_diameter_mm": 110, "inner_diameter_mm": 80}]}],
    "excitations": [{"disc": "engine", "order": 3, "amplitude": 1500},
                    {"disc": "engine", "order": 6, "amplitude": 500, "phase_deg": 30}],
    "operating": {"reference_disc": "engine", "speed_min_rpm": 400, "speed_max_rpm": 1000,
                  "rated_speed_rpm": 900, "load_disc": "load"},
    "limits": {"shafts": {"line": )" +
         limit + "}}}";
}

const std::string kM68 = R"({"rule": "iacs-m68", "tensile_strength_mpa": 600, "ck": 0.9})";

TEST(SectionStress, ModulusAndStressOfSolidAndHollowSections) {
  // W_p = π(D⁴ − d⁴)/(16 D): Ø100 solid π·1e-4/1.6 = 1.963495e-4 m³; Ø110/80:
  // 0.11⁴ − 0.08⁴ = 1.4641e-4 − 4.096e-5 = 1.0545e-4, π·1.0545e-4 = 3.312809e-4,
  // /1.76 = 1.882278e-4 m³; τ at 10 kN·m: 1e4/1.882278e-4 = 53.12711 MPa.
  EXPECT_NEAR(section_modulus(0.1, 0.0), 1.963495e-4, kHand * 1.963495e-4);
  EXPECT_NEAR(section_modulus(0.11, 0.08), 1.882278e-4, kHand * 1.882278e-4);
  EXPECT_NEAR(nominal_shear_stress(1e4, 0.11, 0.08), 53.12711e6, kHand * 53.12711e6);
}

TEST(SectionStress, LumpedShaftTakesItsWeakestSectionNotItsThinnest) {
  const models::Model m = testing::model_from_json(stepped(kM68, false));
  const std::vector<StressSection> s = stress_sections(m, 0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].label, "section 2 (D 110 mm, d 80 mm)");
  const std::vector<double> factor = element_stress_factors(m);
  ASSERT_EQ(factor.size(), 1u);
  EXPECT_NEAR(factor[0], 1.0 / section_modulus(0.11, 0.08), kExact * factor[0]);
}

/// The M68 ratios by hand from the forced torques: τ = T/W_p of each section against its own
/// τ_C(d) (C_D(100 mm) = 0.72030, C_D(110 mm) = 0.71327, references §1.3), the larger one.
TEST(SectionStress, AssessmentChecksEverySectionWithItsOwnSizeFactor) {
  const models::Model m = testing::model_from_json(stepped(kM68, false));
  const models::LimitsSpec limits = testing::study_from_json(stepped(kM68, false)).limits;
  std::vector<double> speeds;
  for (double rpm = 400; rpm <= 1000; rpm += 50) speeds.push_back(rpm * kPi / 30);
  const ForcedResult f = run_forced(m, speeds);
  const std::vector<MeanTorques> mean = compute_mean_torques(m, speeds);
  const double rated = 900 * kPi / 30;
  const Assessment a = assess(limits, {}, make_assessment_input(m, f, mean, rated));
  const models::ShaftLimit& l = limits.shafts.at("line");
  double worst = 0;
  int worst_section = -1;
  for (std::size_t v = 0; v < speeds.size(); ++v) {
    const double torque = f.shafts[0].vibratory_torque[static_cast<Eigen::Index>(v)];
    for (const auto& [d, di, index] : {std::tuple{0.1, 0.0, 0}, std::tuple{0.11, 0.08, 1}}) {
      const double ratio = nominal_shear_stress(torque, d, di) /
                           m68_continuous_limit({l.tensile_strength, l.ck, d}, speeds[v] / rated);
      if (ratio > worst) {
        worst = ratio;
        worst_section = index;
      }
    }
  }
  ASSERT_EQ(worst_section, 1);  // the hollow section governs (1.0431/0.71327 > 1/0.72030)
  const Check* c = nullptr;
  for (const Check& k : a.checks) {
    if (k.kind == "m68_continuous" && k.element == "line") c = &k;
  }
  ASSERT_NE(c, nullptr);
  // No barred range here (every ratio < 1), so the continuous check is over all speeds.
  ASSERT_LT(worst, 1.0);
  EXPECT_NEAR(c->worst_ratio, worst, kExact * worst);
  EXPECT_EQ(c->section, "section 2 (D 110 mm, d 80 mm)");
  // The stress the report plots is that section's, and it is the forced response's stress.
  const SectionStressSeries& plotted = a.section_stress.at("line");
  EXPECT_EQ(plotted.section, c->section);
  for (std::size_t v = 0; v < speeds.size(); ++v) {
    const double forced = f.shafts[0].stress[static_cast<Eigen::Index>(v)];
    EXPECT_NEAR(plotted.stress[v], forced, kExact * forced);
  }
  // M68 limit curves of the governing section (its own C_D).
  const LimitCurves& curves = a.limit_curves.at("line");
  EXPECT_NEAR(curves.tau_c[0],
              m68_continuous_limit({l.tensile_strength, l.ck, 0.11}, speeds[0] / rated),
              kExact * curves.tau_c[0]);
}

TEST(SectionStress, AllowableStressIsCheckedAtTheWeakestSection) {
  const std::string text = stepped(R"({"allowable_stress_mpa": 40})", false);
  const models::Model m = testing::model_from_json(text);
  const std::vector<double> speeds = {500 * kPi / 30, 800 * kPi / 30};
  const ForcedResult f = run_forced(m, speeds);
  const std::vector<MeanTorques> mean = compute_mean_torques(m, speeds);
  const Assessment a = assess(testing::study_from_json(text).limits, {},
                              make_assessment_input(m, f, mean, 900 * kPi / 30));
  double worst = 0;
  for (Eigen::Index v = 0; v < 2; ++v) {
    worst = std::max(worst, f.shafts[0].vibratory_torque[v] / section_modulus(0.11, 0.08) / 40e6);
  }
  for (const Check& k : a.checks) {
    if (k.kind != "allowable_stress") continue;
    EXPECT_NEAR(k.worst_ratio, worst, kExact * worst);
    EXPECT_EQ(k.section, "section 2 (D 110 mm, d 80 mm)");
  }
}

TEST(SectionStress, ExplicitLimitDiameterIsTheOnlyCheckedSection) {
  // diameter_mm in the limits: the user names the section to check (its label says so).
  const std::string text =
      stepped(R"({"rule": "iacs-m68", "tensile_strength_mpa": 600, "diameter_mm": 100})", false);
  const models::Model m = testing::model_from_json(text);
  const std::vector<double> speeds = {600 * kPi / 30};
  const ForcedResult f = run_forced(m, speeds);
  const std::vector<MeanTorques> mean = compute_mean_torques(m, speeds);
  const double rated = 900 * kPi / 30;
  const Assessment a =
      assess(testing::study_from_json(text).limits, {}, make_assessment_input(m, f, mean, rated));
  const double expected = nominal_shear_stress(f.shafts[0].vibratory_torque[0], 0.1, 0.0) /
                          m68_continuous_limit({600e6, 1.0, 0.1}, speeds[0] / rated);
  for (const Check& k : a.checks) {
    if (k.kind != "m68_continuous") continue;
    EXPECT_NEAR(k.worst_ratio, expected, kExact * expected);
    EXPECT_EQ(k.section, "limits diameter_mm (D 100 mm)");
  }
}

TEST(SectionStress, FeShaftSectionsCarryTheirOwnElementsTorques) {
  // FE shaft, 6 elements (3 per section, lengths in proportion): each section's torque is the
  // largest of its own elements' half-ranges; the shaft's stress the largest T_s/W_p,s; the
  // time domain's stress uses the same factors (agreement as its torques, kTimeDomain).
  const models::Model m = testing::model_from_json(stepped(kM68, true));
  const std::vector<double> speeds = {700 * kPi / 30};
  const ForcedResult f = run_forced(m, speeds);
  const ShaftResponse& s = f.shafts[0];
  ASSERT_EQ(s.section_torque.cols(), 2);
  EXPECT_NEAR(std::max(s.section_torque(0, 0), s.section_torque(0, 1)), s.vibratory_torque[0],
              kExact * s.vibratory_torque[0]);
  const double stress = std::max(s.section_torque(0, 0) / section_modulus(0.1, 0.0),
                                 s.section_torque(0, 1) / section_modulus(0.11, 0.08));
  EXPECT_NEAR(s.stress[0], stress, kExact * stress);

  SimulateOptions o;
  o.speed = speeds[0];
  o.cycle_tolerance = 1e-5;
  o.time_domain.relative_tolerance = 1e-6;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  o.time_domain.fe_reduction = false;
  const SimulateResult td = run_simulate(m, o);
  EXPECT_NEAR(td.shafts[0].stress, s.stress[0], kTimeDomain * s.stress[0]);
}

}  // namespace
}  // namespace torsim::engine
