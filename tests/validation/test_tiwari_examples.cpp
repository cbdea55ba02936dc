/// Validation against the worked Examples 1-6 of R. Tiwari, "Torsional Vibrations of Rotor
/// Systems", QIP short-course notes, IIT Guwahati 2008
/// (docs/references.md, Part A; "p. N" below is the slide number printed in the notes' footer,
/// slides before 29 carry no number).
///
/// Every example is modelled through scenario JSON, with geometry (d, l, G = 0.8e11 Pa) where the
/// notes give geometry, so the stiffness derivation k = G·π·d⁴/(32·l) is exercised too. The
/// expected numbers are the careful recomputation of the examples in
/// docs/validation-tiwari-examples.md (plain-python Jacobi eigen solver plus an independent
/// transfer-matrix root search, agreeing to 9 digits; hand-written solver, not part of the
/// repository), quoted here with the digits given there; the formula behind each number is stated
/// at its assertion. Where the notes print something else, the test says which printed number is
/// wrong and why.
///
/// Sign convention: torsim's mode shapes are physical angles of every station in its own
/// coordinates, and a gear mesh reverses the sense of rotation (GearSpec::speed_ratio =
/// ω_to/ω_from > 0, θ_to = −speed_ratio·θ_from along the mesh). The notes instead refer geared
/// shafts to the reference shaft without the reversal (as if an idler were fitted), so every
/// angle the notes print for a disc behind an odd number of meshes has the opposite sign in
/// torsim: notes' θ_geared ↔ torsim's −θ_geared.

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/modes/modes.hpp"
#include "models/model.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using models::Model;

/// The recomputed values of docs/validation-tiwari-examples.md are quoted to 9 significant digits
/// (shape ratios to 7), so they are good to 5e-7 relative at worst; the solvers are good to
/// ~1e-12. 1e-6 relative separates "right" from "any modelling or derivation error".
constexpr double kRecomputed = 1e-6;
/// Eigen and Holzer are independent solvers of the same model (engine/analysis/modes/modes.hpp);
/// they must agree to 1e-6 relative on frequencies and (max-normalised) shapes.
constexpr double kMethodsAgree = 1e-6;
/// Node positions [m] from linear interpolation of the twist along a massless shaft: exact up
/// to rounding; 1 µm is far below any length the notes print (0.1 mm at best).
constexpr double kNodePosition = 1e-6;
/// Identities that hold up to floating-point rounding (mesh constraints, matrix entries,
/// two models that are algebraically the same).
constexpr double kRounding = 1e-9;

constexpr double kG = 0.8e11;  // [Pa], every example: "Take G = 0.8×10¹¹ N/m²"
constexpr double kPi = std::numbers::pi;

/// Stiffness G·π·d⁴/(32·l) of a solid round shaft (Tiwari eq. 1), computed independently of
/// models/shaft_geometry so that the loader's derivation is checked.
double solid_shaft_stiffness(double d, double l) {
  return kG * kPi * std::pow(d, 4) / 32.0 / l;
}

/// A shaft from geometry: one solid section of length l_mm and diameter d_mm, G = 0.8e11 Pa.
std::string geometric_shaft(const std::string& id, const std::string& from, const std::string& to,
                            double l_mm, double d_mm) {
  return fmt::format(
      R"({{"id": "{}", "from": "{}", "to": "{}", "shear_modulus": {},
          "sections": [{{"length_mm": {}, "outer_diameter_mm": {}}}]}})",
      id, from, to, kG, l_mm, d_mm);
}

std::string disc(const std::string& id, double inertia) {
  return fmt::format(R"({{"id": "{}", "inertia": {}}})", id, inertia);
}

std::string scenario(const std::string& name, const std::vector<std::string>& discs,
                     const std::vector<std::string>& shafts,
                     const std::vector<std::string>& gears = {}) {
  return fmt::format(
      R"({{"torsim": 1, "name": "{}", "discs": [{}], "shafts": [{}], "gears": [{}]}})", name,
      fmt::join(discs, ", "), fmt::join(shafts, ", "), fmt::join(gears, ", "));
}

std::string gear(const std::string& id, const std::string& from, const std::string& to,
                 double speed_ratio) {
  return fmt::format(R"({{"id": "{}", "from": "{}", "to": "{}", "speed_ratio": {}}})", id, from, to,
                     speed_ratio);
}

ModesResult modes(const Model& m, ModesMethod method) {
  ModesOptions o;
  o.method = method;
  return compute_modes(m, o);
}

constexpr ModesMethod kBothMethods[] = {ModesMethod::kEigen, ModesMethod::kHolzer};

const char* name(ModesMethod m) {
  return m == ModesMethod::kEigen ? "eigen" : "holzer";
}

/// Station index of a disc id (station i is disc i).
int st(const Model& m, const std::string& id) {
  const int i = m.disc_index(id);
  EXPECT_GE(i, 0) << id;
  return i;
}

/// Shape ratio θ_a/θ_b of a mode, in torsim's physical (own-coordinate) angles.
double ratio(const Model& m, const Mode& mode, const std::string& a, const std::string& b) {
  return mode.shape[st(m, a)] / mode.shape[st(m, b)];
}

void expect_rel(double actual, double expected, double tol, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tol * std::abs(expected))
      << what << ": got " << fmt::format("{:.12g}", actual) << ", expected "
      << fmt::format("{:.12g}", expected) << " (relative tolerance " << tol << ")";
}

/// A value printed in the notes, good to `half_unit` (half a unit of its last printed digit,
/// or a whole unit where the notes truncate).
void expect_printed(double actual, double printed, double half_unit, const std::string& what) {
  EXPECT_LE(std::abs(actual - printed), half_unit)
      << what << ": computed " << fmt::format("{:.9g}", actual) << ", printed " << printed;
}

/// Eigen and Holzer agree on every mode: rigid flags, frequencies, shapes and nodes.
void expect_methods_agree(const Model& m) {
  const ModesResult e = modes(m, ModesMethod::kEigen);
  const ModesResult h = modes(m, ModesMethod::kHolzer);
  ASSERT_EQ(e.modes.size(), h.modes.size());
  for (std::size_t i = 0; i < e.modes.size(); ++i) {
    const Mode& a = e.modes[i];
    const Mode& b = h.modes[i];
    EXPECT_EQ(a.rigid_body, b.rigid_body) << "mode " << i + 1;
    EXPECT_LE(std::abs(a.omega - b.omega), kMethodsAgree * a.omega)
        << "mode " << i + 1 << ": eigen " << a.omega << ", holzer " << b.omega;
    // Shapes are max-normalised (max |a| = 1), so an absolute difference is relative to the
    // largest entry. The examples have no repeated frequencies, so shapes are unique.
    EXPECT_LE((a.shape - b.shape).cwiseAbs().maxCoeff(), kMethodsAgree) << "mode " << i + 1;
    ASSERT_EQ(a.nodes.size(), b.nodes.size()) << "mode " << i + 1;
    for (std::size_t k = 0; k < a.nodes.size(); ++k) {
      EXPECT_EQ(a.nodes[k].shaft, b.nodes[k].shaft);
      EXPECT_NEAR(a.nodes[k].flexibility_fraction, b.nodes[k].flexibility_fraction, kMethodsAgree);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Example 1 (Fig. 10; closed form and transfer matrix, slides before p. 29): two discs
// Ip1 = 22.6 and Ip2 = 5.66 kg·m² on a free-free shaft d = 0.1 m, l = 0.6 m.
// Ip1 is the disc at station 1, as the printed t11 = 1 − 1.73e-5 ω² = 1 − Ip1 ω²/k shows.
//
// Wrong in the notes: the closed-form "537.97 rad/s" comes from k rounded to 1.31e6 N·m/rad
// (which gives 537.9715); the exact k = 1308996.94 gives 537.765527 (the TMM and the later line
// print 537.77, correct to rounding). The ratio "−4.0" is −I1/I2 = −3.99293286 rounded.
TEST(TiwariExamples, Example1TwoDiscFreeFree) {
  const Model m =
      testing::model_from_json(scenario("Tiwari Ex 1", {disc("D1", 22.6), disc("D2", 5.66)},
                                        {geometric_shaft("s", "D1", "D2", 600, 100)}));

  // Stiffness from geometry: J = π·0.1⁴/32 = 9.81747704e-6 m⁴, k = GJ/l = 1308996.94 N·m/rad.
  expect_rel(m.shafts[0].stiffness, 1308996.94, kRecomputed, "k");
  expect_rel(m.shafts[0].stiffness, solid_shaft_stiffness(0.1, 0.6), kRounding, "k formula");
  EXPECT_EQ(m.rigid_body_modes, 1);

  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    // Mode 1: rigid body, both discs in phase (notes: ω_n1 = 0, {θ2} = {θ0}).
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    EXPECT_NEAR(ratio(m, r.modes[0], "D2", "D1"), 1.0, kRounding);
    // Mode 2: ω = sqrt(k(I1+I2)/(I1 I2)) = 537.765527 rad/s (85.5880419 Hz).
    const Mode& mode = r.modes[1];
    EXPECT_FALSE(mode.rigid_body);
    expect_rel(mode.omega, 537.765527, kRecomputed, "omega 2");
    expect_printed(mode.omega, 537.77, 0.005, "omega 2 (TMM, printed 537.77)");
    EXPECT_GT(std::abs(mode.omega - 537.97), 0.2) << "the printed 537.97 is a rounding error";
    // θ(5.66 disc)/θ(22.6 disc) = −I1/I2 = −3.99293286 (printed −4.0, to 2 digits).
    expect_rel(ratio(m, mode, "D2", "D1"), -3.99293286, kRecomputed, "mode 2 ratio");
    expect_printed(ratio(m, mode, "D2", "D1"), -4.0, 0.05, "mode 2 ratio (printed −4.0)");
    // Node (not printed): l·I2/(I1+I2) = 0.120169851 m from the 22.6 disc ("from" end).
    ASSERT_EQ(mode.nodes.size(), 1u);
    EXPECT_EQ(mode.nodes[0].shaft, 0);
    EXPECT_NEAR(mode.nodes[0].position, 0.120169851, kNodePosition);
    EXPECT_NEAR(mode.nodes[0].flexibility_fraction, 5.66 / 28.26, kRounding);
  }
  expect_methods_agree(m);

  // Where 537.97 comes from: the same system with the printed k = 1.31e6 gives 537.9715.
  const Model rounded = testing::model_from_json(testing::two_disc(22.6, 5.66, 1.31e6));
  expect_printed(modes(rounded, ModesMethod::kEigen).modes[1].omega, 537.97, 0.005,
                 "omega 2 with k rounded to 1.31e6");
}

// ---------------------------------------------------------------------------------------------
// Example 2 (Figs. 11-13, slides before p. 29): fixed end B, shaft d = 10 mm,
// B–D1 = 50 mm, D1–D2 = 75 mm, Ip1 = 0.08, Ip2 = 0.2 kg·m².
//
// Wrong in the notes: the printed stiffnesses k1 = 1878 and k2 = 523.598 ("N/m"; they are N·m/rad)
// do not follow from the stated geometry (GJ/0.05 = 1570.796, GJ/0.075 = 1047.198): 523.598 is
// GJ/0.150 m, and 1878 matches no stated length (l1 = 41.82 mm or d = 10.457 mm). The printed
// frequencies 44.792 and 175.02 rad/s follow exactly from the printed k's. The printed mode-1
// ratio −0.2336 has the wrong sign: θ1/θ2 = (k2 − I2ω²)/k2 = +0.2336, and the first mode of a
// fixed-free chain is in phase. This test takes the printed stiffnesses as input.
TEST(TiwariExamples, Example2PrintedStiffnesses) {
  const Model m = testing::model_from_json(
      scenario("Tiwari Ex 2, printed k", {disc("D1", 0.08), disc("D2", 0.2)},
               {R"({"id": "s1", "from": "D1", "to": "ground", "stiffness": 1878})",
                R"({"id": "s2", "from": "D1", "to": "D2", "stiffness": 523.598})"}));
  EXPECT_EQ(m.rigid_body_modes, 0);

  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    EXPECT_FALSE(r.modes[0].rigid_body);
    EXPECT_FALSE(r.modes[1].rigid_body);
    expect_rel(r.modes[0].omega, 44.7921325, kRecomputed, "omega 1");
    expect_rel(r.modes[1].omega, 175.018941, kRecomputed, "omega 2");
    expect_printed(r.modes[0].omega, 44.792, 0.0005, "omega 1 (printed 44.792)");
    expect_printed(r.modes[1].omega, 175.02, 0.005, "omega 2 (printed 175.02)");
    // Mode 1 in phase: θ1/θ2 = +0.233635295 (the notes print −0.2336: sign error).
    const double r1 = ratio(m, r.modes[0], "D1", "D2");
    expect_rel(r1, 0.233635295, kRecomputed, "mode 1 ratio");
    expect_printed(r1, 0.2336, 0.00005, "mode 1 ratio (printed magnitude 0.2336)");
    EXPECT_TRUE(r.modes[0].nodes.empty());
    // Mode 2: θ1/θ2 = −10.7004381 (printed −10.700 ✓).
    const double r2 = ratio(m, r.modes[1], "D1", "D2");
    expect_rel(r2, -10.7004381, kRecomputed, "mode 2 ratio");
    expect_printed(r2, -10.700, 0.0005, "mode 2 ratio (printed −10.700)");
    // Node of mode 2 on D1–D2 at θ1/(θ1 − θ2) = 0.914533 of its flexibility from D1 (the
    // analysis file quotes 0.914531; 10.7004381/11.7004381 = 0.9145331). No geometry: no
    // position in metres.
    ASSERT_EQ(r.modes[1].nodes.size(), 1u);
    EXPECT_EQ(r.modes[1].nodes[0].shaft, 1);
    EXPECT_NEAR(r.modes[1].nodes[0].flexibility_fraction, 0.914533115, kRecomputed);
    EXPECT_LT(r.modes[1].nodes[0].position, 0.0);
  }
  expect_methods_agree(m);
}

// Example 2 from the stated geometry (d = 10 mm, l1 = 50 mm, l2 = 75 mm, G = 0.8e11): the
// stiffness derivation is tested, and the printed frequencies do NOT apply (see above).
TEST(TiwariExamples, Example2FromGeometry) {
  const Model m = testing::model_from_json(scenario(
      "Tiwari Ex 2, geometry", {disc("D1", 0.08), disc("D2", 0.2)},
      {geometric_shaft("s1", "D1", "ground", 50, 10), geometric_shaft("s2", "D1", "D2", 75, 10)}));
  // GJ = 78.5398163 N·m²: k1 = GJ/0.05 = 1570.79633, k2 = GJ/0.075 = 1047.19755.
  expect_rel(m.shafts[0].stiffness, 1570.79633, kRecomputed, "k1");
  expect_rel(m.shafts[1].stiffness, 1047.19755, kRecomputed, "k2");

  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    expect_rel(r.modes[0].omega, 54.1777483, kRecomputed, "omega 1");
    expect_rel(r.modes[1].omega, 187.151497, kRecomputed, "omega 2");
    expect_rel(ratio(m, r.modes[0], "D1", "D2"), 0.439412668, kRecomputed, "mode 1 ratio");
    expect_rel(ratio(m, r.modes[1], "D1", "D2"), -5.68941267, kRecomputed, "mode 2 ratio");
    // Mode-2 node on D1–D2 at θ1/(θ1 − θ2) = 0.850510045 of l2 from D1 = 63.788 mm.
    ASSERT_EQ(r.modes[1].nodes.size(), 1u);
    EXPECT_EQ(r.modes[1].nodes[0].shaft, 1);
    EXPECT_NEAR(r.modes[1].nodes[0].position, 0.850510045 * 0.075, kNodePosition);
  }
  expect_methods_agree(m);
}

// ---------------------------------------------------------------------------------------------
// Example 3 (Fig. 16, pp. ≈28-36): geared two-disc system. Shaft A: d = 0.05 m,
// l = 0.75 m, disc I_A = 24/9.81 kg·m² (given as weight × radius² in "N·m²"); shaft B: d = 0.04 m,
// l = 1.0 m, I_B = 10/9.81 kg·m²; massless gears, the 20 cm wheel on shaft A, the 10 cm wheel on
// shaft B, so n = ω_B/ω_A = 2: B is the reference and runs twice as fast as A. In torsim the
// mesh goes from the B wheel to the A wheel with speed_ratio = ω_A/ω_B = 0.5. (The opposite
// direction gives 142.216249 rad/s, checked below, so the direction matters.)
//
// Wrong in the notes: the general rule after eq. (41) defines n = ω_geared/ω_reference, the
// inverse of what eqs. (37-41) and every example use; the A-reference slide labels 10/20 = 0.5 as
// ω_B/ω_A (it is ω_A/ω_B). The "alternative check" prints K = GJ_B/0.8358 = 2.435e4; it is
// 24056.2252, which gives 153.620171, whereas 2.435e4 gives 154.555, so the printed "154.62, same
// as earlier" is an arithmetic slip. 153.65 (A reference) comes from K_e rounded to 3.61e4.
// The notes' θ_A/θ_B = −0.8333 ignores the mesh reversal: torsim gives +0.8333.
TEST(TiwariExamples, Example3GearedTwoDisc) {
  const double ia = 24.0 / 9.81;
  const double ib = 10.0 / 9.81;
  const auto make = [&](double ratio_a_over_b) {
    return testing::model_from_json(scenario(
        "Tiwari Ex 3", {disc("B", ib), disc("gB", 0), disc("gA", 0), disc("A", ia)},
        {geometric_shaft("sB", "B", "gB", 1000, 40), geometric_shaft("sA", "A", "gA", 750, 50)},
        {gear("mesh", "gB", "gA", ratio_a_over_b)}));
  };
  const Model m = make(0.5);
  // K_A = 65449.8469 and K_B = 20106.193 N·m/rad from geometry.
  expect_rel(m.shafts[0].stiffness, 20106.193, kRecomputed, "K_B");
  expect_rel(m.shafts[1].stiffness, 65449.8469, kRecomputed, "K_A");
  EXPECT_EQ(m.reference_disc, st(m, "B"));
  EXPECT_EQ(m.rigid_body_modes, 1);
  EXPECT_EQ(m.dof_count, 3);  // θ_B, the gear pair (one coordinate), θ_A
  EXPECT_EQ(m.massless_dofs.size(), 1u);

  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    // Rigid mode: the whole train turns, A at half B's speed and reversed: θ_A/θ_B = −0.5.
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    EXPECT_NEAR(ratio(m, r.modes[0], "A", "B"), -0.5, kRounding);
    EXPECT_NEAR(ratio(m, r.modes[0], "gB", "B"), 1.0, kRounding);
    // Elastic mode: 153.620171 rad/s = 24.4494095 Hz (printed 153.62 ✓).
    const Mode& mode = r.modes[1];
    expect_rel(mode.omega, 153.620171, kRecomputed, "omega");
    expect_printed(mode.omega, 153.62, 0.005, "omega (printed 153.62)");
    // Notes: θ_A/θ_B = −0.833 (actual angles, mesh reversal not modelled); torsim models the
    // reversal, so θ_A/θ_B = +0.833333333.
    expect_rel(ratio(m, mode, "A", "B"), 5.0 / 6.0, kRecomputed, "theta_A/theta_B");
    // Mesh constraint in every mode: θ_gA = −0.5·θ_gB.
    EXPECT_NEAR(ratio(m, mode, "gA", "gB"), -0.5, kRounding);
    // Node: on shaft B, 0.8358 m from disc B (printed 0.8358 ✓, exact); shaft "sB" runs from
    // "B" to "gB", so position is measured from disc B. Shaft A has no node.
    ASSERT_EQ(mode.nodes.size(), 1u);
    EXPECT_EQ(mode.nodes[0].shaft, 0);
    EXPECT_NEAR(mode.nodes[0].position, 0.8358, kNodePosition);
  }
  expect_methods_agree(m);

  // The notes' reduction to the B reference (eqs. 37-41): K_Ae = K_A/n², I_Ae = I_A/n² with
  // n = 2, K_e = (1/K_B + 1/K_Ae)⁻¹ = 9021.08443 (printed 9021.2), on the two equivalent discs.
  const double ke = 1.0 / (1.0 / 20106.193 + 4.0 / 65449.8469);
  expect_rel(ke, 9021.08443, kRecomputed, "K_e");
  const Model equivalent = testing::model_from_json(testing::two_disc(ia / 4.0, ib, ke));
  expect_rel(modes(equivalent, ModesMethod::kEigen).modes[1].omega,
             modes(m, ModesMethod::kEigen).modes[1].omega, kRecomputed, "equivalent system");

  // The other gear direction (A twice as fast as B) gives 142.216249 rad/s.
  const Model reversed = make(2.0);
  for (ModesMethod method : kBothMethods) {
    expect_rel(modes(reversed, method).modes[1].omega, 142.216249, kRecomputed,
               fmt::format("A faster ({})", name(method)));
  }
}

// ---------------------------------------------------------------------------------------------
// Examples 4 and 6 share this branched system (Fig. 26 / Fig. 8): I_A = 0.01, I_E = 0.005,
// I_F = 0.006 kg·m²; shafts A–B (d 0.4 m), C–E (d 0.2 m), D–F (d 0.1 m), all 1 m; gear B–C with
// n_BC = ω_B/ω_C = 3 and B–D with n_BD = ω_B/ω_D = 4 (C and D are slower than B: speed_ratio
// ω_C/ω_B = 1/3 and ω_D/ω_B = 1/4 in torsim). Gear wheel inertias as given.
Model branched(double ib, double ic, double id) {
  return testing::model_from_json(scenario(
      "Tiwari Ex 4/6",
      {disc("A", 0.01), disc("B", ib), disc("C", ic), disc("D", id), disc("E", 0.005),
       disc("F", 0.006)},
      {geometric_shaft("AB", "A", "B", 1000, 400), geometric_shaft("CE", "C", "E", 1000, 200),
       geometric_shaft("DF", "D", "F", 1000, 100)},
      {gear("BC", "B", "C", 1.0 / 3.0), gear("BD", "B", "D", 0.25)}));
}

/// Mode-shape entries (A, B, E, F) normalised to A = 1, in torsim's physical angles (mesh
/// reversal included), as tabulated in the analysis file.
void expect_shape(const Model& m, const Mode& mode, const std::vector<double>& abef,
                  const std::string& what) {
  const char* ids[] = {"A", "B", "E", "F"};
  for (std::size_t i = 1; i < 4; ++i) {
    expect_rel(ratio(m, mode, ids[i], "A"), abef[i], kRecomputed, what + " " + ids[i] + "/A");
  }
  // Mesh constraints with reversal: θ_C = −θ_B/3, θ_D = −θ_B/4.
  EXPECT_NEAR(ratio(m, mode, "C", "B"), -1.0 / 3.0, kRounding) << what;
  EXPECT_NEAR(ratio(m, mode, "D", "B"), -0.25, kRounding) << what;
}

// Example 4 (Fig. 26, pp. 40-43): the branched system by TMM with massless gears,
// I_B = I_C = I_D = 0. Stiffnesses k1 = 2.01061930e8, k2 = 12566370.6, k3 = 785398.163 N·m/rad.
//
// Wrong in the notes: the third critical speed "51387 rad/s" is 0.11 % high; the exact value is
// 51330.4024. The printed frequency polynomial 0.04372ω² − 3.3921e-10ω⁴ + 1.21e-19ω⁶ has
// inconsistently rounded coefficients (exact, at the same leading coefficient: 0.0432011 and
// 3.35208e-10), and its own roots (11637.45, 51652.28) are not the printed ones either. The
// printed 11640 is 11640.73 truncated. The notes' mode shapes ignore the mesh reversal.
TEST(TiwariExamples, Example4BranchedMasslessGears) {
  const Model m = branched(0, 0, 0);
  expect_rel(m.shafts[0].stiffness, 201061930, kRecomputed, "k1");
  expect_rel(m.shafts[1].stiffness, 12566370.6, kRecomputed, "k2");
  expect_rel(m.shafts[2].stiffness, 785398.163, kRecomputed, "k3");
  EXPECT_EQ(m.dof_count, 4);  // A, the gear group {B, C, D}, E, F
  EXPECT_EQ(m.massless_dofs.size(), 1u);
  EXPECT_EQ(m.rigid_body_modes, 1);

  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 3u);
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    expect_shape(m, r.modes[0], {1, 1, -1.0 / 3.0, -0.25}, "rigid");
    expect_rel(r.modes[1].omega, 11640.7322, kRecomputed, "omega 2");
    expect_rel(r.modes[2].omega, 51330.4024, kRecomputed, "omega 3");
    // Printed 11640: truncated, so good to one unit of its last digit.
    expect_printed(r.modes[1].omega, 11640, 1.0, "omega 2 (printed 11640)");
    // Printed 51387: wrong by 0.11 % (inconsistent rounding of the polynomial); 2e-3 relative
    // is the loosest check that still catches a factor or a gear-direction error (the other
    // direction gives 95754).
    constexpr double kPrintedEx4Mode3 = 2e-3;
    expect_rel(r.modes[2].omega, 51387, kPrintedEx4Mode3, "omega 3 (printed 51387, 0.11 % off)");
    EXPECT_GT(std::abs(r.modes[2].omega - 51387), 50.0) << "51387 is not the exact value";
    expect_shape(m, r.modes[1], {1, 0.9932605, -0.3499551, 7.055506}, "mode 2");
    expect_shape(m, r.modes[2], {1, 0.8689553, 5.989779, 0.01135683}, "mode 3");
    // Mode 2 twists D–F through zero; mode 3 twists C–E and D–F through zero.
    ASSERT_EQ(r.modes[1].nodes.size(), 1u);
    EXPECT_EQ(r.modes[1].nodes[0].shaft, 2);
    ASSERT_EQ(r.modes[2].nodes.size(), 2u);
  }
  expect_methods_agree(m);
}

// ---------------------------------------------------------------------------------------------
// Example 5 (Fig. 5 of the FE part, pp. 70-74): two discs on one massless shaft
// element, K = k[1 −1; −1 1] (eq. 108), M = diag(Ip1, Ip2). The notes print no numbers (Figure 5
// is an image; the result is symbolic: ω = 0 and sqrt(k(Ip1 + Ip2)/(Ip1 Ip2))), so the data of
// Example 1 are used: the FE route must give Example 1's 0 and 537.765527 rad/s.
// A second part gives the same element its consistent mass (eq. 106, M_e = ρJl/6·[2 1; 1 2]),
// for which the 2×2 problem still has a closed form.
TEST(TiwariExamples, Example5SingleElementFE) {
  const Model m =
      testing::model_from_json(scenario("Tiwari Ex 5", {disc("D1", 22.6), disc("D2", 5.66)},
                                        {geometric_shaft("s", "D1", "D2", 600, 100)}));
  ASSERT_EQ(m.elements.size(), 1u);
  ASSERT_EQ(m.dof_count, 2);
  const double k = solid_shaft_stiffness(0.1, 0.6);
  const Eigen::MatrixXd kk = Eigen::MatrixXd(m.stiffness);
  const Eigen::MatrixXd mm = Eigen::MatrixXd(m.mass);
  expect_rel(kk(0, 0), k, kRounding, "K11");
  expect_rel(kk(0, 1), -k, kRounding, "K12");
  expect_rel(kk(1, 1), k, kRounding, "K22");
  EXPECT_EQ(mm(0, 0), 22.6);
  EXPECT_EQ(mm(1, 1), 5.66);
  EXPECT_EQ(mm(0, 1), 0.0);
  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    expect_rel(r.modes[1].omega, 537.765527, kRecomputed, "omega 2");
    expect_rel(ratio(m, r.modes[1], "D2", "D1"), -3.99293286, kRecomputed, "mode 2 ratio");
  }
  expect_methods_agree(m);

  // One consistent-mass element (ρ = 7850 kg/m³): M = diag(I1, I2) + m·[2 1; 1 2] with
  // m = ρJl/6, and det(K − ω²M) = 0 gives ω² = k(I1 + I2 + 6m)/((I1 + 2m)(I2 + 2m) − m²).
  const Model fe = testing::model_from_json(
      scenario("Tiwari Ex 5, consistent mass", {disc("D1", 22.6), disc("D2", 5.66)},
               {R"({"id": "s", "from": "D1", "to": "D2", "shear_modulus": 0.8e11,
           "sections": [{"length_mm": 600, "outer_diameter_mm": 100}],
           "distributed_inertia": true, "density": 7850, "elements": 1})"}));
  const double me = 7850.0 * kPi * std::pow(0.1, 4) / 32.0 * 0.6 / 6.0;
  const Eigen::MatrixXd fm = Eigen::MatrixXd(fe.mass);
  expect_rel(fm(0, 0), 22.6 + 2.0 * me, kRounding, "M11");
  expect_rel(fm(0, 1), me, kRounding, "M12");
  expect_rel(fm(1, 1), 5.66 + 2.0 * me, kRounding, "M22");
  const double w2 = k * (22.6 + 5.66 + 6.0 * me) / ((22.6 + 2 * me) * (5.66 + 2 * me) - me * me);
  for (ModesMethod method : kBothMethods) {
    expect_rel(modes(fe, method).modes[1].omega, std::sqrt(w2), kRounding,
               fmt::format("consistent-mass element ({})", name(method)));
  }
  expect_methods_agree(fe);
}

// ---------------------------------------------------------------------------------------------
// Example 6 (Fig. 8 of the FE part, pp. 90-95): the Example 4 system by FE with geared
// elements (eqs. 132-137). The text repeats I_B = I_C = I_D = 0, but Figure 8 labels the gear
// wheels I_PB = 0.005, I_PC = 0.006, I_PD = 0.006 kg·m², and the printed mass matrix has
// M22 = 0.0007167, which matches neither.
//
// Why the printed critical speeds 0, 0.1156e5, 0.5085e5, 2.1472e5 rad/s are not reproducible:
// the printed K (= Example 4's, K23 = 4.18867e6 slightly rounded from 4.18879e6) with the printed
// M22 = 0.0007167 gives 11628.26, 51261.27, 550038.7; the figure's inertias referred to B by
// 1/n² (M22 = 0.005 + 0.006/9 + 0.006/16 = 0.00604166667) give 11568.92, 50922.00, 231391.3;
// the text's zero inertias give Example 4. No combination of {0, 0.005, 0.006} with 1, 1/n or
// 1/n² gives M22 = 0.0007167. The printed frequencies are reproduced only by M22 ≈ 0.007767,
// a value no stated inertia set yields. So the printed frequencies, the printed M22 and the
// inertias of text and figure are mutually inconsistent; we assert our computed values.
TEST(TiwariExamples, Example6BranchedGearInertias) {
  // (1) Gear inertias zero (the text): Example 4 exactly.
  {
    const Model m = branched(0, 0, 0);
    for (ModesMethod method : kBothMethods) {
      const ModesResult r = modes(m, method);
      ASSERT_EQ(r.modes.size(), 3u);
      expect_rel(r.modes[1].omega, 11640.7322, kRecomputed, "zero gear inertias, omega 2");
      expect_rel(r.modes[2].omega, 51330.4024, kRecomputed, "zero gear inertias, omega 3");
    }
  }
  // (2) The figure's gear inertias: M22 = I_B + I_C/9 + I_D/16 = 0.00604166667.
  const Model m = branched(0.005, 0.006, 0.006);
  EXPECT_EQ(m.dof_count, 4);
  EXPECT_TRUE(m.massless_dofs.empty());
  const int b_dof = m.stations[static_cast<std::size_t>(st(m, "B"))].dof;
  expect_rel(Eigen::MatrixXd(m.mass)(b_dof, b_dof), 0.00604166667, kRecomputed, "M22");
  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 4u);
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    expect_shape(m, r.modes[0], {1, 1, -1.0 / 3.0, -0.25}, "rigid");
    expect_rel(r.modes[1].omega, 11568.9176, kRecomputed, "omega 2");
    expect_rel(r.modes[2].omega, 50921.9976, kRecomputed, "omega 3");
    expect_rel(r.modes[3].omega, 231391.278, kRecomputed, "omega 4");
    expect_shape(m, r.modes[1], {1, 0.9933434, -0.3497392, 11.05623}, "mode 2");
    expect_shape(m, r.modes[2], {1, 0.8710323, 9.147073, 0.01157706}, "mode 3");
    expect_shape(m, r.modes[3], {1, -1.662957, -0.02730144, -0.001018893}, "mode 4");
    // The printed 2.1472e5 is 7 % below our 4th mode: not a rounding difference.
    EXPECT_GT(std::abs(r.modes[3].omega / 2.1472e5 - 1.0), 0.05);
  }
  expect_methods_agree(m);

  // (3) The printed M22 = 0.0007167 as I_B (I_C = I_D = 0) with the exact K: 11628.2577,
  // 51261.2699, 550038.716 (the printed K23 changes these by < 1e-5 relative), again not the
  // printed frequencies.
  {
    const Model p = branched(0.0007167, 0, 0);
    for (ModesMethod method : kBothMethods) {
      SCOPED_TRACE(name(method));
      const ModesResult r = modes(p, method);
      ASSERT_EQ(r.modes.size(), 4u);
      expect_rel(r.modes[1].omega, 11628.2577, kRecomputed, "printed M22, omega 2");
      expect_rel(r.modes[2].omega, 51261.2699, kRecomputed, "printed M22, omega 3");
      expect_rel(r.modes[3].omega, 550038.716, kRecomputed, "printed M22, omega 4");
    }
    expect_methods_agree(p);
  }
  // (4) What the printed frequencies imply: M22 ≈ 0.007767 reproduces 0.1156e5, 0.5085e5 and
  // 2.1472e5 to every printed digit (half a unit of the last digit: 5, 5 and 5 rad/s).
  {
    const Model implied = branched(0.007767, 0, 0);
    const ModesResult r = modes(implied, ModesMethod::kEigen);
    ASSERT_EQ(r.modes.size(), 4u);
    expect_printed(r.modes[1].omega, 0.1156e5, 5.0, "implied M22, omega 2");
    expect_printed(r.modes[2].omega, 0.5085e5, 5.0, "implied M22, omega 3");
    expect_printed(r.modes[3].omega, 2.1472e5, 5.0, "implied M22, omega 4");
  }
}

}  // namespace
}  // namespace torsim::engine
