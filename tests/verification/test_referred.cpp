/// The referred (equivalent) system of models/referred.hpp: equivalent lengths of stepped shafts
/// at a reference diameter (Tiwari's course notes, "System with a Stepped Shaft", eq. 20) and
/// geared lines referred to the reference speed by s² (the notes' "Geared Systems",
/// eqs. 37-41: K_e = K/n², I_e = I/n² with n = 1/s). Every expected value is computed by hand in
/// the comment next to it, or by an independent route (series springs, the modes of an
/// equivalent gearless chain).

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/modes/modes.hpp"
#include "models/model.hpp"
#include "models/referred.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using models::Model;
using models::ReferredSystem;

/// Identities that hold up to floating-point rounding.
constexpr double kRounding = 1e-12;
/// Two eigen solutions of algebraically equal systems (different matrices, same spectrum).
constexpr double kSameSpectrum = 1e-9;
constexpr double kPi = std::numbers::pi;
constexpr double kG = 80e9;  // [Pa], the scenario default shear_modulus

void expect_rel(double actual, double expected, double tol, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tol * std::abs(expected))
      << what << ": got " << fmt::format("{:.15g}", actual) << ", expected "
      << fmt::format("{:.15g}", expected);
}

/// I_p = π(d_o⁴ − d_i⁴)/32, written here independently of models/shaft_geometry.
double ip(double d_o, double d_i) {
  return kPi * (std::pow(d_o, 4) - std::pow(d_i, 4)) / 32.0;
}

/// Shaft keys of the stepped hollow shaft below (sections in mm).
constexpr const char* kSteppedSections = R"("sections": [
    {"length_mm": 400, "outer_diameter_mm": 100},
    {"length_mm": 300, "outer_diameter_mm": 80, "inner_diameter_mm": 40},
    {"length_mm": 200, "outer_diameter_mm": 120, "inner_diameter_mm": 60}])";

std::string stepped_shaft_model(const std::string& extra) {
  return fmt::format(R"({{"torsim": 1, "name": "stepped",
    "discs": [{{"id": "a", "inertia": 1}}, {{"id": "b", "inertia": 2}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", {}{}}}]}})",
                     kSteppedSections, extra);
}

TEST(Referred, EquivalentLengthOfASteppedHollowShaft) {
  // d_ref = 100 mm (the first section's outer diameter); l_e = Σ l_i·d_ref⁴/(d_o⁴ − d_i⁴):
  //   400 mm · 100⁴/100⁴                         = 400 mm
  //   300 mm · 100⁴/(80⁴ − 40⁴)  = 300 · 1e8/(4.096e7 − 2.56e6) = 300 · 1e8/3.84e7
  //                              = 300 · 2.6041667             = 781.25 mm
  //   200 mm · 100⁴/(120⁴ − 60⁴) = 200 · 1e8/(2.0736e8 − 1.296e7) = 200 · 1e8/1.944e8
  //                              = 200 · 0.51440329            = 102.880658 mm
  //   l_e = 400 + 781.25 + 102.880658 = 1284.130658 mm.
  const Model m = testing::model_from_json(stepped_shaft_model(""));
  const ReferredSystem r = models::referred_system(m);
  ASSERT_TRUE(r.shafts[0].equivalent_length && r.shafts[0].reference_diameter);
  EXPECT_NEAR(*r.shafts[0].reference_diameter, 0.100, kRounding);
  EXPECT_NEAR(*r.shafts[0].equivalent_length, 1.284130658, 1e-9);
  // A solid shaft of d_ref and length l_e has the shaft's stiffness: G·I_p(d_ref)/l_e equals the
  // series springs 1/k = Σ l_i/(G·I_p,i) (Tiwari eq. 20, computed here with ip() above) and the
  // stiffness the model derived.
  const double series =
      1.0 / (0.4 / (kG * ip(0.1, 0)) + 0.3 / (kG * ip(0.08, 0.04)) + 0.2 / (kG * ip(0.12, 0.06)));
  const double from_le = kG * ip(0.1, 0) / *r.shafts[0].equivalent_length;
  expect_rel(from_le, series, kRounding, "G·I_p(d_ref)/l_e vs series springs");
  expect_rel(m.shafts[0].stiffness, series, kRounding, "model's stiffness vs series springs");
  // No gear: s = 1 and nothing changes by referring.
  EXPECT_EQ(r.shafts[0].speed_ratio, 1.0);
  EXPECT_EQ(r.shafts[0].stiffness_referred, m.shafts[0].stiffness);
}

TEST(Referred, FeShaftEquivalentLengthIsFromItsSectionsNotItsElements) {
  // The same shaft as FE shaft with 7 elements: the same l_e (1284.130658 mm, above), and its
  // distributed inertia ρ·Σ I_p,i·l_i enters the referred inertia (s = 1 here).
  const Model fe = testing::model_from_json(
      stepped_shaft_model(R"(, "distributed_inertia": true, "elements": 7)"));
  const ReferredSystem r = models::referred_system(fe);
  ASSERT_TRUE(r.shafts[0].equivalent_length);
  EXPECT_NEAR(*r.shafts[0].equivalent_length, 1.284130658, 1e-9);
  const double rho_ip_l = 7850 * (ip(0.1, 0) * 0.4 + ip(0.08, 0.04) * 0.3 + ip(0.12, 0.06) * 0.2);
  expect_rel(r.shafts[0].inertia_referred, rho_ip_l, kRounding, "ρ·I_p·L");
  expect_rel(r.total_inertia, 1.0 + 2.0 + rho_ip_l, kRounding, "Σ referred inertia");
  expect_rel(r.total_inertia, fe.total_inertia(), kRounding, "Model::total_inertia()");
}

TEST(Referred, CrankThrowAndGivenStiffnessHaveNoEquivalentLength) {
  // Only shafts with sections have an equivalent length: a crank throw (Carter's formula, its own
  // equivalent length at the journal is models::crank_throw_equivalent_length) and a given
  // stiffness have none; both are still referred.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "throw",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 1}],
    "shafts": [{"id": "throw", "from": "a", "to": "b", "crank_throw": {"formula": "carter",
                "journal_diameter_mm": 150, "journal_length_mm": 90, "pin_diameter_mm": 130,
                "pin_length_mm": 80, "web_thickness_mm": 40, "web_width_mm": 220,
                "crank_radius_mm": 105}},
               {"id": "given", "from": "b", "to": "c", "stiffness": 1e6}]})");
  const ReferredSystem r = models::referred_system(m);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_FALSE(r.shafts[s].equivalent_length) << m.shafts[s].id;
    EXPECT_FALSE(r.shafts[s].reference_diameter) << m.shafts[s].id;
    EXPECT_EQ(r.shafts[s].stiffness_referred, m.shafts[s].stiffness) << m.shafts[s].id;
  }
}

/// A geared line: a(2) –k1– b(1) ⟨mesh 2.5, reverses⟩ c(0.5) –k2– d(3) ⟨mesh 4, keeps the sense⟩
/// e(0.2) –k3– f(5); reference a. `fe` makes k3 an FE shaft (sections, distributed inertia).
std::string geared_chain(bool fe) {
  const std::string k3 = fe ? R"("sections": [{"length_mm": 500, "outer_diameter_mm": 60},
                           {"length_mm": 300, "outer_diameter_mm": 50, "inner_diameter_mm": 20}],
              "distributed_inertia": true, "elements": 5)"
                            : R"("stiffness": 2e5)";
  return fmt::format(R"({{"torsim": 1, "name": "geared",
    "discs": [{{"id": "a", "inertia": 2}}, {{"id": "b", "inertia": 1}}, {{"id": "c", "inertia": 0.5}},
              {{"id": "d", "inertia": 3}}, {{"id": "e", "inertia": 0.2}}, {{"id": "f", "inertia": 5}}],
    "shafts": [{{"id": "k1", "from": "a", "to": "b", "stiffness": 1e6}},
               {{"id": "k2", "from": "c", "to": "d", "stiffness": 4e5}},
               {{"id": "k3", "from": "e", "to": "f", {}}}],
    "gears": [{{"id": "g1", "from": "b", "to": "c", "speed_ratio": 2.5}},
              {{"id": "g2", "from": "d", "to": "e", "speed_ratio": 4, "reverses": false}}]}})",
                     k3);
}

TEST(Referred, GearedLineIsReferredBySpeedRatioSquared) {
  const Model m = testing::model_from_json(geared_chain(true));
  ASSERT_EQ(m.reference_disc, 0);
  const ReferredSystem r = models::referred_system(m);
  // s: a, b 1; c, d −2.5 (the mesh g1 reverses); e, f −2.5·4 = −10 (g2 keeps the sense).
  const std::vector<double> s = {1, 1, -2.5, -2.5, -10, -10};
  const std::vector<double> j = {2, 1, 0.5, 3, 0.2, 5};
  // J·s²: 2, 1, 0.5·6.25 = 3.125, 3·6.25 = 18.75, 0.2·100 = 20, 5·100 = 500.
  const std::vector<double> js2 = {2, 1, 3.125, 18.75, 20, 500};
  for (std::size_t d = 0; d < 6; ++d) {
    EXPECT_NEAR(r.discs[d].speed_ratio, s[d], kRounding) << m.discs[d].id;
    EXPECT_NEAR(r.discs[d].inertia_referred, js2[d], kRounding * js2[d]) << m.discs[d].id;
    EXPECT_NEAR(r.discs[d].inertia_referred, j[d] * s[d] * s[d], kRounding * js2[d]);
  }
  // k·s²: k1 1e6·1; k2 4e5·6.25 = 2.5e6; k3 (sections) k3·100.
  EXPECT_NEAR(r.shafts[0].stiffness_referred, 1e6, kRounding * 1e6);
  EXPECT_NEAR(r.shafts[1].stiffness_referred, 2.5e6, kRounding * 2.5e6);
  EXPECT_NEAR(r.shafts[1].speed_ratio, -2.5, kRounding);
  EXPECT_NEAR(r.shafts[2].speed_ratio, -10, kRounding);
  const double k3 = 1.0 / (0.5 / (kG * ip(0.06, 0)) + 0.3 / (kG * ip(0.05, 0.02)));
  expect_rel(r.shafts[2].stiffness_referred, 100 * k3, kRounding, "k3·s²");
  // l_e of k3 at d_ref = 60 mm: 500 + 300·60⁴/(50⁴ − 20⁴) = 500 + 300·1.296e7/(6.25e6 − 1.6e5)
  //   = 500 + 300·2.1280788 = 1138.42365 mm (not referred: no s²).
  EXPECT_NEAR(*r.shafts[2].equivalent_length, 1.13842365, 1e-8);
  // Its distributed inertia referred: ρ·I_p·L·s² = 100·7850·(I_p1·0.5 + I_p2·0.3).
  const double rho_ip_l = 7850 * (ip(0.06, 0) * 0.5 + ip(0.05, 0.02) * 0.3);
  expect_rel(r.shafts[2].inertia_referred, 100 * rho_ip_l, kRounding, "k3 inertia·s²");
  // Σ J·s² = 2 + 1 + 3.125 + 18.75 + 20 + 500 + 100·ρ·I_p·L = Model::total_inertia().
  expect_rel(r.total_inertia, 544.875 + 100 * rho_ip_l, kRounding, "Σ referred inertia");
  expect_rel(r.total_inertia, m.total_inertia(), kRounding, "Model::total_inertia()");
  // Rows: each disc followed by the shafts from it.
  const std::vector<std::string> rows = {"a", "k1", "b", "c", "k2", "d", "e", "k3", "f"};
  ASSERT_EQ(r.rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto k = static_cast<std::size_t>(r.rows[i].index);
    EXPECT_EQ(r.rows[i].is_disc ? m.discs[k].id : m.shafts[k].id, rows[i]);
  }
}

TEST(Referred, EquivalentGearlessChainHasTheGearedModelsFrequencies) {
  // Independent route: the geared model's modes come from the mesh-constraint transformation
  // (models/model.hpp); the equivalent chain has no gear: rigid meshes join the wheels into one
  // disc, every inertia J·s², every stiffness k·s² (taken from referred_system).
  const Model geared = testing::model_from_json(geared_chain(false));
  const ReferredSystem r = models::referred_system(geared);
  const auto& d = r.discs;
  const std::string chain =
      fmt::format(R"({{"torsim": 1, "name": "equivalent",
    "discs": [{{"id": "A", "inertia": {}}}, {{"id": "BC", "inertia": {}}},
              {{"id": "DE", "inertia": {}}}, {{"id": "F", "inertia": {}}}],
    "shafts": [{{"id": "k1", "from": "A", "to": "BC", "stiffness": {}}},
               {{"id": "k2", "from": "BC", "to": "DE", "stiffness": {}}},
               {{"id": "k3", "from": "DE", "to": "F", "stiffness": {}}}]}})",
                  d[0].inertia_referred, d[1].inertia_referred + d[2].inertia_referred,
                  d[3].inertia_referred + d[4].inertia_referred, d[5].inertia_referred,
                  r.shafts[0].stiffness_referred, r.shafts[1].stiffness_referred,
                  r.shafts[2].stiffness_referred);
  const Model equivalent = testing::model_from_json(chain);
  expect_rel(equivalent.total_inertia(), geared.total_inertia(), kRounding, "total inertia");
  const ModesResult a = compute_modes(geared, ModesOptions{});
  const ModesResult b = compute_modes(equivalent, ModesOptions{});
  ASSERT_EQ(a.modes.size(), 4u);
  ASSERT_EQ(b.modes.size(), 4u);
  for (std::size_t i = 1; i < 4; ++i) {
    expect_rel(a.modes[i].omega, b.modes[i].omega, kSameSpectrum, fmt::format("mode {}", i + 1));
  }
}

// Tiwari, "Torsional Vibrations of Rotor Systems" (course notes), Example 3 (Fig. 16-19,
// pp. ≈28-29): shaft A d = 50 mm, l = 0.75 m, disc I_A = 24/9.81 kg·m²; shaft B d = 40 mm,
// l = 1.0 m, I_B = 10/9.81; massless gears, B the reference, A at half B's speed (n = 2). The
// notes print K_Ae = K_A/n² = 1.6362×10⁴ N·m/rad, I_Ae = 24/4 = 6 "N·m²" (i.e. 6/9.81 kg·m²) and
// the equivalent length of shaft A at B's diameter l_Ae = G·J_B/K_Ae = 1.2288 m, and
// ω_n = 153.62 rad/s for the equivalent two-disc system (the model's 153.620171 rad/s:
// tests/validation/test_tiwari_examples.cpp).
TEST(Referred, TiwariExample3) {
  const auto shaft = [](const char* id, const char* from, const char* to, int l_mm, int d_mm) {
    return fmt::format(
        R"({{"id": "{}", "from": "{}", "to": "{}", "shear_modulus": 0.8e11,
            "sections": [{{"length_mm": {}, "outer_diameter_mm": {}}}]}})",
        id, from, to, l_mm, d_mm);
  };
  const Model m = testing::model_from_json(fmt::format(
      R"({{"torsim": 1, "name": "Tiwari Ex 3",
      "discs": [{{"id": "B", "inertia": {}}}, {{"id": "gB", "inertia": 0}},
                {{"id": "gA", "inertia": 0}}, {{"id": "A", "inertia": {}}}],
      "shafts": [{}, {}],
      "gears": [{{"id": "mesh", "from": "gB", "to": "gA", "speed_ratio": 0.5}}]}})",
      10.0 / 9.81, 24.0 / 9.81, shaft("sB", "B", "gB", 1000, 40), shaft("sA", "A", "gA", 750, 50)));
  const ReferredSystem r = models::referred_system(m);
  ASSERT_EQ(m.reference_disc, m.disc_index("B"));
  const auto a = static_cast<std::size_t>(m.disc_index("A"));
  EXPECT_NEAR(std::abs(r.discs[a].speed_ratio), 0.5, kRounding);
  // I_Ae = (24/9.81)/4 = 6/9.81 kg·m² (printed "6 Nm²").
  EXPECT_NEAR(r.discs[a].inertia_referred, 6.0 / 9.81, kRounding);
  // K_Ae = G·π·d_A⁴/(32·l_A)/4 = 65449.847/4 = 16362.46 (printed 1.6362×10⁴: to its 5 digits).
  EXPECT_NEAR(r.shafts[1].stiffness_referred, 1.6362e4, 0.5);
  // l_Ae = G·I_p(d_B)/K_Ae = 0.8e11·2.513e-7/16362.46 = 1.2288 m (printed 1.2288, exact here:
  // (d_B/d_A)⁴·l_A·n² = 0.4096·0.75·4 = 1.2288).
  EXPECT_NEAR(0.8e11 * ip(0.04, 0) / r.shafts[1].stiffness_referred, 1.2288, 1e-12);
  // The equivalent lengths proper (not referred): each shaft one section at its own diameter.
  EXPECT_NEAR(*r.shafts[1].equivalent_length, 0.75, kRounding);
  EXPECT_NEAR(*r.shafts[1].reference_diameter, 0.05, kRounding);
  EXPECT_NEAR(*r.shafts[0].equivalent_length, 1.0, kRounding);
  // Equivalent two-disc system (notes Fig. 19): I_B, I_Ae on K_e = (1/K_B + 1/K_Ae)⁻¹.
  const double ke =
      1.0 / (1.0 / r.shafts[0].stiffness_referred + 1.0 / r.shafts[1].stiffness_referred);
  const Model equivalent = testing::model_from_json(
      testing::two_disc(r.discs[0].inertia_referred, r.discs[a].inertia_referred, ke));
  expect_rel(compute_modes(equivalent, ModesOptions{}).modes[1].omega, 153.620171, 1e-6,
             "ω_n (printed 153.62)");
  expect_rel(r.total_inertia, m.total_inertia(), kRounding, "total inertia");
}

}  // namespace
}  // namespace torsim::engine
