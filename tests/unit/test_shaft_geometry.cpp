/// Unit tests of the shaft and crank-throw stiffness formulas (models/shaft_geometry.hpp).

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/shaft_geometry.hpp"

namespace torsim::models {
namespace {

/// Closed-form values computed by hand to 9+ digits; the code must reproduce them to
/// rounding.
constexpr double kRoundoff = 1e-12;

TEST(ShaftGeometry, PolarMomentOfHollowSection) {
  // I_p = π(D⁴ − d⁴)/32 with D = 0.1 m, d = 0.05 m: π·(1e-4 − 6.25e-6)/32.
  EXPECT_NEAR(polar_moment(0.1, 0.05), std::numbers::pi * 9.375e-5 / 32.0, kRoundoff * 1e-5);
}

TEST(ShaftGeometry, SectionStiffnessOfTiwariExample1) {
  // Tiwari example 1: G = 0.8e11 Pa, d = 0.1 m, l = 0.6 m -> k = GJ/l = 1.30899694e6 N·m/rad
  // (the notes round it to 1.31e6).
  const ShaftSection s{0.6, 0.1, 0.0};
  EXPECT_NEAR(section_stiffness(s, 0.8e11) / 1308996.938995747, 1.0, kRoundoff);
}

TEST(ShaftGeometry, SeriesStiffnessOfSteppedShaft) {
  // Tiwari eq. (20): 1/k = Σ 1/k_i. Sections (1 m, Ø0.1) and (0.5 m, Ø0.2/0.1 hollow), G = 80e9:
  // k1 = 80e9·π·1e-4/32/1 = 785398.163; k2 = 80e9·π·(16e-4 − 1e-4)/32/0.5 = 23561944.9.
  const std::vector<ShaftSection> sections{{1.0, 0.1, 0.0}, {0.5, 0.2, 0.1}};
  const double k1 = 785398.16339744831;
  const double k2 = 23561944.901923449;
  EXPECT_NEAR(series_stiffness(sections, 80e9) / (1.0 / (1.0 / k1 + 1.0 / k2)), 1.0, kRoundoff);
  // ρ·I_p·L summed: 7850·(π·1e-4/32·1 + π·15e-4/32·0.5).
  EXPECT_NEAR(
      shaft_inertia(sections, 7850.0) / (7850.0 * std::numbers::pi * (1e-4 + 7.5e-4) / 32.0), 1.0,
      kRoundoff);
}

/// The crank throw of the docs/scenario-format.md example: D_j 150, L_j 90, D_p 130, L_p 80, h 40,
/// B 220, R 105 mm; G = 80e9 Pa.
CrankThrowGeometry contract_throw(CrankThrowFormula f) {
  CrankThrowGeometry g;
  g.formula = f;
  g.journal_diameter = 0.150;
  g.journal_length = 0.090;
  g.pin_diameter = 0.130;
  g.pin_length = 0.080;
  g.web_thickness = 0.040;
  g.web_width = 0.220;
  g.crank_radius = 0.105;
  return g;
}

TEST(ShaftGeometry, CarterEquivalentLength) {
  // docs/references.md §6, Carter: L_e = D_j⁴[(L_j + 0.8h)/D_j⁴ + 0.75 L_p/D_p⁴ + 1.5 R/(h B³)],
  // evaluated by hand (python): 0.41555636847533 m; k = Gπ D_j⁴/(32 L_e) = 9568083.9083 N·m/rad.
  const CrankThrowGeometry g = contract_throw(CrankThrowFormula::kCarter);
  EXPECT_NEAR(crank_throw_equivalent_length(g) / 0.41555636847533163, 1.0, kRoundoff);
  EXPECT_NEAR(crank_throw_stiffness(g, 80e9) / 9568083.908298016, 1.0, kRoundoff);
}

TEST(ShaftGeometry, CarterWithBores) {
  // Same throw with a 50 mm journal bore and 40 mm pin bore: L_e = 0.41804324579267 m,
  // k = 9511164.795 N·m/rad (hand evaluation of the same formula). Bores make the throw softer.
  CrankThrowGeometry g = contract_throw(CrankThrowFormula::kCarter);
  g.journal_bore = 0.05;
  g.pin_bore = 0.04;
  EXPECT_NEAR(crank_throw_stiffness(g, 80e9) / 9511164.795068977, 1.0, kRoundoff);
}

TEST(ShaftGeometry, KerWilsonEquivalentLength) {
  // docs/references.md §6, Ker Wilson: L_e = D_j⁴[(L_j + 0.4D_j)/D_j⁴ + (L_p + 0.4D_p)/D_p⁴
  //   + (R − 0.2(D_j + D_p))/(h B³)] = 0.44221447129562 m; k = 8991289.2053 N·m/rad.
  // The two formulas differ by 6 % here, inside their known ±10-20 % scatter.
  const CrankThrowGeometry g = contract_throw(CrankThrowFormula::kKerWilson);
  EXPECT_NEAR(crank_throw_equivalent_length(g) / 0.4422144712956169, 1.0, kRoundoff);
  EXPECT_NEAR(crank_throw_stiffness(g, 80e9) / 8991289.205326807, 1.0, kRoundoff);
}

}  // namespace
}  // namespace torsim::models
