/// Verification of the free-vibration solvers against closed forms, with both methods
/// (eigen and Holzer), which must agree to kMethodsAgree on every model.

#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/analysis/modes/holzer.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/assessment/assessment.hpp"
#include "models/core/errors.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using models::Model;

/// The project's requirement: eigen and Holzer agree to 1e-6 relative on every test model.
constexpr double kMethodsAgree = 1e-6;
/// Closed forms vs the dense solver on well-conditioned chains: rounding only.
constexpr double kClosedForm = 1e-9;
constexpr double kPi = std::numbers::pi;

ModesResult modes(const Model& m, ModesMethod method) {
  ModesOptions o;
  o.method = method;
  return compute_modes(m, o);
}

/// Frequencies and shapes (up to the shared sign convention) of both methods agree.
void expect_methods_agree(const Model& m) {
  const ModesResult e = modes(m, ModesMethod::kEigen);
  const ModesResult h = modes(m, ModesMethod::kHolzer);
  ASSERT_EQ(e.modes.size(), h.modes.size());
  const double top = e.modes.back().omega;
  for (std::size_t i = 0; i < e.modes.size(); ++i) {
    EXPECT_EQ(e.modes[i].rigid_body, h.modes[i].rigid_body) << "mode " << i + 1;
    EXPECT_LE(std::abs(e.modes[i].omega - h.modes[i].omega),
              kMethodsAgree * std::max(e.modes[i].omega, 1e-9 * top))
        << "mode " << i + 1 << ": eigen " << e.modes[i].omega << ", holzer " << h.modes[i].omega;
    const bool repeated =
        (i > 0 && std::abs(e.modes[i].omega - e.modes[i - 1].omega) < 1e-6 * top) ||
        (i + 1 < e.modes.size() && std::abs(e.modes[i].omega - e.modes[i + 1].omega) < 1e-6 * top);
    if (!repeated && !e.modes[i].rigid_body) {
      EXPECT_LE((e.modes[i].shape - h.modes[i].shape).cwiseAbs().maxCoeff(), kMethodsAgree)
          << "mode " << i + 1;
    }
  }
}

TEST(ModesClosedForm, TwoDiscs) {
  // Tiwari eq. (13): ω = sqrt(k (J1 + J2)/(J1 J2)); shape ratio θ2/θ1 = −J1/J2 (eq. 15).
  const Model m = testing::model_from_json(testing::two_disc(2.0, 3.0, 6e5));
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    EXPECT_TRUE(r.modes[0].rigid_body);
    EXPECT_EQ(r.modes[0].omega, 0.0);
    EXPECT_NEAR(r.modes[1].omega / std::sqrt(6e5 * 5.0 / 6.0), 1.0, kClosedForm);
    EXPECT_NEAR(r.modes[1].shape[1] / r.modes[1].shape[0], -2.0 / 3.0, kClosedForm);
    // Node (eq. 16-19): l1/l2 = |θ1/θ2| = 3/2, at flexibility fraction 0.6 from disc a.
    ASSERT_EQ(r.modes[1].nodes.size(), 1u);
    EXPECT_NEAR(r.modes[1].nodes[0].flexibility_fraction, 0.6, kClosedForm);
  }
}

TEST(ModesClosedForm, UniformFreeFreeChain) {
  // n equal discs J, springs k: ω_r = 2 sqrt(k/J) sin(rπ/(2n)), r = 0..n−1.
  const int n = 12;
  const Model m = testing::model_from_json(testing::uniform_chain(n, 0.5, 2e6, false));
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), static_cast<std::size_t>(n));
    for (int k = 1; k < n; ++k) {
      const double exact = 2.0 * std::sqrt(2e6 / 0.5) * std::sin(k * kPi / (2.0 * n));
      EXPECT_NEAR(r.modes[static_cast<std::size_t>(k)].omega / exact, 1.0, kClosedForm)
          << "mode " << k;
      // Mode r has r nodes (Sturm oscillation property of the chain).
      EXPECT_EQ(r.modes[static_cast<std::size_t>(k)].nodes.size(), static_cast<std::size_t>(k));
    }
  }
  expect_methods_agree(m);
}

TEST(ModesClosedForm, UniformFixedFreeChain) {
  // Spring to ground at the first disc: ω_r = 2 sqrt(k/J) sin((2r−1)π/(2(2n+1))), r = 1..n.
  const int n = 9;
  const Model m = testing::model_from_json(testing::uniform_chain(n, 2.0, 1e6, true));
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), static_cast<std::size_t>(n));
    EXPECT_FALSE(r.modes[0].rigid_body);
    for (int k = 1; k <= n; ++k) {
      const double exact =
          2.0 * std::sqrt(1e6 / 2.0) * std::sin((2 * k - 1) * kPi / (2.0 * (2 * n + 1)));
      EXPECT_NEAR(r.modes[static_cast<std::size_t>(k - 1)].omega / exact, 1.0, kClosedForm)
          << "mode " << k;
    }
  }
  expect_methods_agree(m);
}

TEST(ModesClosedForm, RepeatedFrequenciesOfASymmetricStar) {
  // A hub with three identical arms (J on k): with the hub at rest, each arm vibrates at
  // sqrt(k/J); two independent such motions exist, so sqrt(k/J) is a double frequency.
  // Holzer's count must find it twice; a sign-change search would miss it.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "star",
    "discs": [{"id": "hub", "inertia": 4}, {"id": "a1", "inertia": 1}, {"id": "a2", "inertia": 1}, {"id": "a3", "inertia": 1},
              {"id": "p1", "inertia": 1}, {"id": "p2", "inertia": 1}, {"id": "p3", "inertia": 1}],
    "shafts": [{"id": "s1", "from": "hub", "to": "a1", "stiffness": 1e6}, {"id": "s2", "from": "hub", "to": "p1", "stiffness": 1e6},
               {"id": "s3", "from": "hub", "to": "p2", "stiffness": 1e6}, {"id": "s4", "from": "hub", "to": "p3", "stiffness": 1e6}],
    "gears": [{"id": "g2", "from": "a1", "to": "a2", "speed_ratio": 1}, {"id": "g3", "from": "a1", "to": "a3", "speed_ratio": 1}]})");
  // p1..p3 are the three identical arms; a1 with the wheels a2, a3 geared to it at ratio 1
  // (reversed sense) forms a fourth, heavier arm (J = 3), which moves only in the other modes.
  const ModesResult h = modes(m, ModesMethod::kHolzer);
  int at_double = 0;
  for (const Mode& mode : h.modes) at_double += std::abs(mode.omega / 1000.0 - 1.0) < 1e-9 ? 1 : 0;
  EXPECT_EQ(at_double, 2) << "sqrt(k/J) = 1000 rad/s must appear twice";
  expect_methods_agree(m);
}

TEST(ModesClosedForm, StiffSmallEndMass) {
  // A tiny end mass on a very stiff spring: a frequency 1e3 times the others (ω² ratio 1e6)
  // that a coarse frequency scan would step over. Free-free a (10) – b (10) on 1e6, c (1e-4)
  // on b with 1e8: c's mode is nearly b clamped, ω ≈ sqrt(1e8/1e-4) = 1e6 rad/s (b moves
  // about J_c/J_b = 1e-5 as much, so the clamped estimate holds to ~1e-5).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "stiff end",
    "discs": [{"id": "a", "inertia": 10}, {"id": "b", "inertia": 10}, {"id": "c", "inertia": 1e-4}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1e6}, {"id": "bc", "from": "b", "to": "c", "stiffness": 1e8}]})");
  expect_methods_agree(m);
  const ModesResult h = modes(m, ModesMethod::kHolzer);
  ASSERT_EQ(h.modes.size(), 3u);
  EXPECT_NEAR(h.modes[2].omega / 1e6, 1.0, 1e-4);
  EXPECT_NEAR(h.modes[1].omega / std::sqrt(1e6 * 2.0 / 10.0), 1.0,
              1e-4);  // two-disc a-b, c negligible
}

TEST(ModesClosedForm, CloseModes) {
  // Two identical oscillators (J = 1 on k = 1e5 to ground) coupled by k_c = 100:
  // ω₁² = k/J and ω₂² = (k + 2k_c)/J, 0.1 % apart in ω (closed form of the symmetric pair).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "close",
    "discs": [{"id": "d", "inertia": 1}, {"id": "e", "inertia": 1}],
    "shafts": [{"id": "dg", "from": "d", "to": "ground", "stiffness": 1e5}, {"id": "de", "from": "d", "to": "e", "stiffness": 100},
               {"id": "eg", "from": "e", "to": "ground", "stiffness": 1e5}]})");
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    EXPECT_NEAR(r.modes[0].omega / std::sqrt(1e5), 1.0, kClosedForm);
    EXPECT_NEAR(r.modes[1].omega / std::sqrt(1e5 + 200.0), 1.0, kClosedForm);
    EXPECT_NEAR(r.modes[1].shape[1], -1.0, kClosedForm);  // antisymmetric, node mid-coupling
  }
  expect_methods_agree(m);
}

TEST(ModesClosedForm, HolzerCountsFrequencies) {
  // Sturm count of the fixed-free chain of 3 (k = J = 1): ω² = 4 sin²((2r−1)π/14).
  const Model m = testing::model_from_json(testing::uniform_chain(3, 1.0, 1.0, true));
  const double w1 = 4 * std::pow(std::sin(kPi / 14), 2);
  const double w2 = 4 * std::pow(std::sin(3 * kPi / 14), 2);
  EXPECT_EQ(count_frequencies_below(m, 0.5 * w1), 0);
  EXPECT_EQ(count_frequencies_below(m, 0.5 * (w1 + w2)), 1);
  EXPECT_EQ(count_frequencies_below(m, 10.0), 3);
}

TEST(ModesClosedForm, HolzerRejectsLoopedShaftLines) {
  // A ring of three discs is not a tree: Holzer's transfer needs one; eigen handles it.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "ring",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 1}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1e5}, {"id": "bc", "from": "b", "to": "c", "stiffness": 1e5},
               {"id": "ca", "from": "c", "to": "a", "stiffness": 1e5}]})");
  try {
    modes(m, ModesMethod::kHolzer);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.json_path().rfind("/shafts/", 0), 0u) << e.what();
    // The analysis names its own option; `torsim modes` names the flag (test_cli).
    EXPECT_NE(std::string(e.what()).find("ModesMethod::kEigen"), std::string::npos) << e.what();
  }
  // Ring of equal springs and discs: ω² = 3k/J twice (circulant matrix eigenvalues).
  const ModesResult e = modes(m, ModesMethod::kEigen);
  EXPECT_NEAR(e.modes[1].omega / std::sqrt(3e5), 1.0, kClosedForm);
  EXPECT_NEAR(e.modes[2].omega / std::sqrt(3e5), 1.0, kClosedForm);
}

TEST(ModesClosedForm, HolzerAcceptsLoopsClosedByDampingOnly) {
  // A viscous damper in parallel with a shaft line (c between a and c, no stiffness) does
  // not enter the undamped problem, so it closes no loop for Holzer.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "damped loop",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 1}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1e5}, {"id": "bc", "from": "b", "to": "c", "stiffness": 1e5},
               {"id": "ca", "from": "c", "to": "a", "stiffness": 0, "damping": 40}]})");
  expect_methods_agree(m);
  // Free-free uniform chain of three: ω² = (k/J)·{0, 1, 3}.
  EXPECT_NEAR(modes(m, ModesMethod::kHolzer).modes[2].omega / std::sqrt(3e5), 1.0, kClosedForm);
}

TEST(ModesClosedForm, NodeAtAGearMesh) {
  // Two equal discs (J = 1) each on an equal shaft (k = 1e5) to a gear pair of ratio 1 with
  // massless wheels: the elastic mode is symmetric about the mesh, which stands still (a
  // node at the gearbox), ω² = k/J. The node is reported once, at the end of a shaft.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "gear node",
    "discs": [{"id": "a", "inertia": 1}, {"id": "p", "inertia": 0}, {"id": "w", "inertia": 0}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s1", "from": "a", "to": "p", "stiffness": 1e5}, {"id": "s2", "from": "w", "to": "b", "stiffness": 1e5}],
    "gears": [{"id": "g", "from": "p", "to": "w", "speed_ratio": 1}]})");
  for (ModesMethod method : {ModesMethod::kEigen, ModesMethod::kHolzer}) {
    const ModesResult r = modes(m, method);
    ASSERT_EQ(r.modes.size(), 2u);
    EXPECT_NEAR(r.modes[1].omega / std::sqrt(1e5), 1.0, kClosedForm);
    ASSERT_EQ(r.modes[1].nodes.size(), 1u);
    EXPECT_EQ(r.modes[1].nodes[0].shaft, 0);
    EXPECT_NEAR(r.modes[1].nodes[0].flexibility_fraction, 1.0, kClosedForm);
  }
}

TEST(ModesClosedForm, BenchModelsAgree) {
  for (const char* name : {"genset6.json", "shaftline80.json"}) {
    SCOPED_TRACE(name);
    expect_methods_agree(testing::model_from_json(
        testing::read_file(testing::source_dir() + "/bench/models/" + std::string(name))));
  }
}

TEST(LargeModel, MeanTorquesOfA20000DiscChainWithoutDenseAlgebra) {
  // The static mean-torque distribution (MeanTorqueSolver) is an O(n) tree solve with the free
  // rigid-body coordinate pinned. At 20000 coordinates a dense K (3.2 GB, O(n³) factorization)
  // could not run in a test's time and memory: this test fails if a dense path comes back.
  // Closed form: T at the first disc, the reaction at the load disc (the last), so every shaft
  // of the chain carries T (k·(θ_from − θ_to) = T, docs/notation.md).
  const int n = 20000;
  std::string text = testing::uniform_chain(n, 1.0, 1e6, false);
  text.insert(text.size() - 1, fmt::format(R"(, "operating": {{"reference_disc": "d0",
    "speed_min_rpm": 100, "speed_max_rpm": 200, "rated_speed_rpm": 150, "load_disc": "d{}"}})",
                                           n - 1));
  const models::Model model = testing::model_from_json(text);
  std::vector<double> torque(static_cast<std::size_t>(n), 0.0);
  torque[0] = 2500.0;
  const MeanTorques t = MeanTorqueSolver(model).solve(torque);
  ASSERT_EQ(t.shaft.size(), static_cast<std::size_t>(n - 1));
  for (double s : t.shaft) EXPECT_NEAR(s / 2500.0, 1.0, 1e-9);
}

}  // namespace
}  // namespace torsim::engine

namespace torsim::engine {
namespace {

TEST(LargeModel, LowestModesOfA2500DiscChainByTheStructuredSolver) {
  // Above kDenseEigenLimit coordinates `--method eigen` takes the structured (Sturm-bisection)
  // solver for the lowest modes. Closed form for n equal discs J on springs k, free-free:
  // ω_r = 2·sqrt(k/J)·sin(r·π/(2n)), r = 0..n-1 (sample_models.hpp).
  const int n = 2500;
  const double j = 2.0, k = 3.0e6;
  const models::Model model = testing::model_from_json(testing::uniform_chain(n, j, k, false));
  ASSERT_GT(model.dof_count, kDenseEigenLimit);
  ModesOptions o;
  o.count = 6;
  const ModesResult r = compute_modes(model, o);
  ASSERT_EQ(r.modes.size(), 6u);
  EXPECT_TRUE(r.modes[0].rigid_body);
  for (int m = 1; m < 6; ++m) {
    const double exact = 2.0 * std::sqrt(k / j) * std::sin(m * std::numbers::pi / (2.0 * n));
    EXPECT_NEAR(r.modes[static_cast<std::size_t>(m)].omega / exact, 1.0, 1e-9) << m;
  }
}

}  // namespace
}  // namespace torsim::engine
