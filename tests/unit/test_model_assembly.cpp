/// Unit tests of build_model(): derived values, gear constraint transformation, condensation
/// bookkeeping and topology facts (models/assembly.cpp).

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/support/sample_models.hpp"

namespace torsim::models {
namespace {

constexpr double kRoundoff = 1e-12;

TEST(ModelAssembly, TwoDiscMatrices) {
  // M = diag(J1, J2), K = k[1 −1; −1 1] (Tiwari eq. 11).
  const Model m = testing::model_from_json(testing::two_disc(2.0, 3.0, 5e5));
  ASSERT_EQ(m.dof_count, 2);
  EXPECT_DOUBLE_EQ(m.mass.coeff(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(m.mass.coeff(1, 1), 3.0);
  EXPECT_DOUBLE_EQ(m.stiffness.coeff(0, 0), 5e5);
  EXPECT_DOUBLE_EQ(m.stiffness.coeff(0, 1), -5e5);
  EXPECT_EQ(m.rigid_body_modes, 1);
  EXPECT_DOUBLE_EQ(m.total_inertia(), 5.0);
  EXPECT_EQ(m.load_disc, 1);  // farthest from the reference disc "a"
}

TEST(ModelAssembly, ThrowInertiaFromEngineData) {
  // J = J_crank + m_rot r² + ½ m_rec r² (Tiwari, reciprocating machines) with r = 0.105 m:
  // 0.6 + 12·0.011025 + 0.5·8.5·0.011025 = 0.77915625 kg·m².
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "e",
    "discs": [{"id": "c1"}, {"id": "c2"}, {"id": "fw", "inertia": 20}],
    "shafts": [{"id": "a", "from": "c1", "to": "c2", "stiffness": 3e6},
               {"id": "b", "from": "c2", "to": "fw", "stiffness": 5e6}],
    "engine": {"throws": ["c1", "c2"], "firing_order": [1, 2], "bore_mm": 170, "stroke_mm": 210,
               "conrod_length_mm": 420, "crank_inertia": 0.6, "rotating_mass": 12, "reciprocating_mass": 8.5,
               "tangential_harmonics": [{"order": 0.5, "amplitude_bar": 1}]}})");
  EXPECT_NEAR(m.discs[0].inertia, 0.77915625, kRoundoff);
  EXPECT_TRUE(m.discs[1].is_throw);
  EXPECT_FALSE(m.discs[2].is_throw);
  EXPECT_EQ(m.reference_disc, 0);  // first throw
  EXPECT_EQ(m.load_disc, 2);       // farthest from the throws
}

TEST(ModelAssembly, GearEliminatesTheDrivenWheel) {
  // Pinion p drives wheel w at speed_ratio 1/3 (w turns 3× slower, opposite sense):
  // θ_w = −θ_p/3, so the group has one coordinate and J_ref = J_p + J_w/9 (Tiwari eq. 41).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "g",
    "discs": [{"id": "engine", "inertia": 1}, {"id": "p", "inertia": 0.1}, {"id": "w", "inertia": 0.9},
              {"id": "prop", "inertia": 90}],
    "shafts": [{"id": "s1", "from": "engine", "to": "p", "stiffness": 1e6},
               {"id": "s2", "from": "w", "to": "prop", "stiffness": 9e6}],
    "gears": [{"id": "g", "from": "p", "to": "w", "speed_ratio": 0.3333333333333333}]})");
  EXPECT_EQ(m.dof_count, 3);
  EXPECT_NEAR(m.stations[2].speed_factor, -1.0 / 3.0, kRoundoff);
  EXPECT_NEAR(m.stations[3].speed_factor, -1.0 / 3.0, kRoundoff);
  EXPECT_EQ(m.stations[1].dof, m.stations[2].dof);
  EXPECT_NEAR(m.stations[2].dof_factor, -1.0 / 3.0, kRoundoff);
  const int g = m.stations[1].dof;
  EXPECT_NEAR(m.mass.coeff(g, g), 0.1 + 0.9 / 9.0, kRoundoff);
  // s2 referred: k/9 on the group's diagonal plus s1's k; coupling to prop: −(−1/3)·k = +k/3.
  EXPECT_NEAR(m.stiffness.coeff(g, g), 1e6 + 9e6 / 9.0, 1e-6);
  EXPECT_NEAR(m.stiffness.coeff(g, m.stations[3].dof), 9e6 / 3.0, 1e-6);
  // Total inertia referred to the engine: 1 + 0.1 + 0.9/9 + 90/9.
  EXPECT_NEAR(m.total_inertia(), 11.2, 1e-12);
}

TEST(ModelAssembly, GearThatKeepsTheSenseOfRotation) {
  // The same train with "reverses": false (an idler or planetary stage): θ_w = +θ_p/3, so the
  // referred inertias and stiffnesses are those of the reversing gear (s² is the same) and only
  // the coupling across the gear changes sign: −(+1/3)·k = −k/3.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "g",
    "discs": [{"id": "engine", "inertia": 1}, {"id": "p", "inertia": 0.1}, {"id": "w", "inertia": 0.9},
              {"id": "prop", "inertia": 90}],
    "shafts": [{"id": "s1", "from": "engine", "to": "p", "stiffness": 1e6},
               {"id": "s2", "from": "w", "to": "prop", "stiffness": 9e6}],
    "gears": [{"id": "g", "from": "p", "to": "w", "speed_ratio": 0.3333333333333333,
               "reverses": false}]})");
  EXPECT_NEAR(m.stations[2].speed_factor, 1.0 / 3.0, kRoundoff);
  EXPECT_NEAR(m.stations[3].speed_factor, 1.0 / 3.0, kRoundoff);
  EXPECT_NEAR(m.stations[2].dof_factor, 1.0 / 3.0, kRoundoff);
  const int g = m.stations[1].dof;
  EXPECT_NEAR(m.mass.coeff(g, g), 0.1 + 0.9 / 9.0, kRoundoff);
  EXPECT_NEAR(m.stiffness.coeff(g, g), 1e6 + 9e6 / 9.0, 1e-6);
  EXPECT_NEAR(m.stiffness.coeff(g, m.stations[3].dof), -9e6 / 3.0, 1e-6);
  EXPECT_FALSE(m.gears[0].reverses);
}

TEST(ModelAssembly, ZeroInertiaDiscsAreCondensedAndCounted) {
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "z",
    "discs": [{"id": "a", "inertia": 1}, {"id": "mid", "inertia": 0}, {"id": "b", "inertia": 2}],
    "shafts": [{"id": "s1", "from": "a", "to": "mid", "stiffness": 1e6},
               {"id": "s2", "from": "mid", "to": "b", "stiffness": 2e6}]})");
  ASSERT_EQ(m.massless_dofs.size(), 1u);
  EXPECT_EQ(m.massless_dofs[0], 1);
  EXPECT_EQ(m.dynamic_dofs.size(), 2u);
}

TEST(ModelAssembly, RelativeDampingBecomesLossFactor) {
  // DIN 740: η = ψ/2π.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "psi",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 2}],
    "shafts": [{"id": "c", "from": "a", "to": "b", "stiffness": 1e5, "relative_damping": 1.0}]})");
  EXPECT_NEAR(m.shafts[0].loss_factor, 1.0 / (2.0 * std::numbers::pi), kRoundoff);
  EXPECT_NEAR(m.hysteretic.coeff(0, 1), -1e5 / (2.0 * std::numbers::pi), 1e-9);
}

TEST(ModelAssembly, FeShaftElementsFollowSectionLengths) {
  // 8 elements over sections of 1 m and 3 m: 2 + 6 (in proportion to length). Inner nodes
  // are stations 2..8; the shaft's inertia ρ·I_p·L appears in the total inertia, and the
  // shaft damping is spread as c_e = c·k_e/k.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "fe",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "damping": 10, "distributed_inertia": true, "elements": 8,
                "sections": [{"length_mm": 1000, "outer_diameter_mm": 100},
                             {"length_mm": 3000, "outer_diameter_mm": 100}]}]})");
  ASSERT_EQ(m.elements.size(), 8u);
  EXPECT_EQ(m.stations.size(), 2u + 7u);
  EXPECT_NEAR(m.elements[0].k, 80e9 * std::numbers::pi * 1e-4 / 32.0 / 0.5, 1e-3);  // l = 0.5 m
  EXPECT_NEAR(m.elements[7].k, 80e9 * std::numbers::pi * 1e-4 / 32.0 / 0.5, 1e-3);  // l = 3/6 m
  EXPECT_NEAR(m.elements[0].c, 10.0 * 8.0, 1e-9);  // k_e = 8k for 8 equal elements
  const double shaft_j = 7850.0 * std::numbers::pi * 1e-4 / 32.0 * 4.0;
  EXPECT_NEAR(m.shafts[0].inertia, shaft_j, 1e-12);
  EXPECT_NEAR(m.total_inertia(), 2.0 + shaft_j, 1e-12);
  EXPECT_NEAR(m.elements[3].flex_b, 0.5, 1e-12);  // 4 of 8 equal elements
}

TEST(ModelAssembly, FeShaftDefaultsToOneElementPerSection) {
  // distributed_inertia without "elements": one element per section, joined end to end
  // from "from" to "to" (regression: the default of 1 once ignored the section count).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "fe3",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "distributed_inertia": true,
                "sections": [{"length_mm": 1000, "outer_diameter_mm": 100}, {"length_mm": 500, "outer_diameter_mm": 120},
                             {"length_mm": 800, "outer_diameter_mm": 90}]}]})");
  ASSERT_EQ(m.elements.size(), 3u);
  EXPECT_EQ(m.shafts[0].element_count, 3);
  EXPECT_EQ(m.elements[0].a, 0);
  EXPECT_EQ(m.elements[1].a, m.elements[0].b);
  EXPECT_EQ(m.elements[2].a, m.elements[1].b);
  EXPECT_EQ(m.elements[2].b, 1);
  EXPECT_NEAR(m.elements[2].flex_b, 1.0, kRoundoff);
}

TEST(ModelAssembly, RigidBodyModesFromTopology) {
  // Free-free: one; grounded: none; two halves joined only by a viscous coupling: two.
  EXPECT_EQ(testing::model_from_json(testing::uniform_chain(3, 1, 1e5, false)).rigid_body_modes, 1);
  EXPECT_EQ(testing::model_from_json(testing::uniform_chain(3, 1, 1e5, true)).rigid_body_modes, 0);
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "visc",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 2}],
    "shafts": [{"id": "c", "from": "a", "to": "b", "stiffness": 0, "damping": 50}]})");
  EXPECT_EQ(m.rigid_body_modes, 2);
}

}  // namespace
}  // namespace torsim::models
