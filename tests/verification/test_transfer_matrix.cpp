/// Verification of the forced response by damped transfer matrices (`forced --method tmm`,
/// engine/analysis/frequency/transfer_matrix.hpp): a closed form, and the matrix method on a
/// damped chain and on geared branched trees (lumped and FE shafts).

#include <cmath>
#include <complex>
#include <string>

#include <gtest/gtest.h>

#include "engine/analysis/frequency/forced.hpp"
#include "models/core/errors.hpp"
#include "tests/support/forced_compare.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using Complex = std::complex<double>;
using models::Model;

/// Closed forms on a small, well-conditioned system: rounding only.
constexpr double kExact = 1e-10;
/// Two methods against each other, relative to each curve's largest value (the contract of
/// `forced --method tmm`, docs/cli.md).
constexpr double kAgreement = 1e-8;

ForcedOptions options(ForcedMethod method, std::vector<double> speeds, std::vector<double> orders,
                      double cycle = 1.0) {
  ForcedOptions o;
  o.speeds = std::move(speeds);
  o.orders = std::move(orders);
  o.revolutions_per_cycle = cycle;
  o.keep_phasors = true;
  o.threads = 1;
  o.method = method;
  return o;
}

std::vector<double> grid(double from, double to, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(from + (to - from) * i / (n - 1));
  return v;
}

TEST(TransferMatrix, TwoDiscDampedEqualsClosedForm) {
  // Free-free pair, d1 with an absolute damper c₁, shaft k(1 + iη) + iωc, T̂ on d1 at order 1:
  //   [k* − ω²J₁ + iωc₁, −k*; −k*, k* − ω²J₂] θ̂ = [T̂; 0], k* = k(1 + iη) + iωc,
  //   θ̂₁ = T̂(k* − ω²J₂)/Δ, θ̂₂ = T̂k*/Δ, Δ = (k* − ω²J₁ + iωc₁)(k* − ω²J₂) − k*²
  // (Cramer's rule), shaft torque k(θ̂₁ − θ̂₂). Speeds across the elastic mode
  // ω² = k(1/J₁ + 1/J₂) = 1e6·(0.5 + 1.25) → 1323 rad/s.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "pair",
    "discs": [{"id": "d1", "inertia": 2.0, "damping": 25}, {"id": "d2", "inertia": 0.8}],
    "shafts": [{"id": "s", "from": "d1", "to": "d2", "stiffness": 1e6, "damping": 40,
                "loss_factor": 0.03}]})");
  const Complex load = std::polar(1500.0, 0.4);
  const std::vector<double> speeds = {200.0, 900.0, 1300.0, 1323.0, 1400.0, 3000.0};
  const ForcedResult r =
      compute_forced(m, options(ForcedMethod::kTmm, speeds, {1.0}),
                     [&](double, Eigen::MatrixXcd& torque) { torque(0, 0) = load; });
  for (std::size_t v = 0; v < speeds.size(); ++v) {
    const double w = speeds[v];
    const Complex ks(1e6, 1e6 * 0.03 + w * 40.0);
    const Complex z11 = ks - w * w * 2.0 + Complex(0, w * 25.0);
    const Complex z22 = ks - w * w * 0.8;
    const Complex det = z11 * z22 - ks * ks;
    const Complex t1 = load * z22 / det;
    const Complex t2 = load * ks / det;
    const auto i = static_cast<Eigen::Index>(v);
    EXPECT_NEAR(r.discs[0].amplitude[i] / std::abs(t1), 1.0, kExact) << "ω = " << w;
    EXPECT_NEAR(r.discs[1].amplitude[i] / std::abs(t2), 1.0, kExact) << "ω = " << w;
    const Complex torque = 1e6 * (t1 - t2);
    EXPECT_NEAR(std::abs(r.shafts[0].order_phasor(i, 0) - torque) / std::abs(torque), 0.0, kExact)
        << "ω = " << w;
  }
}

/// The transfer matrices against the matrix method on `m` over `speeds` × `orders` (loads on
/// stations `at` with distinct phases).
void expect_equals_matrix(const Model& m, const std::vector<double>& speeds,
                          const std::vector<double>& orders, const std::vector<int>& at) {
  const LoadFunction loads = [&](double, Eigen::MatrixXcd& torque) {
    for (Eigen::Index k = 0; k < torque.cols(); ++k) {
      for (std::size_t j = 0; j < at.size(); ++j)
        torque(at[j], k) += std::polar(1000.0 / (1.0 + static_cast<double>(k + j)),
                                       0.7 * static_cast<double>(k) - 0.3 * static_cast<double>(j));
    }
  };
  const ForcedResult matrix =
      compute_forced(m, options(ForcedMethod::kMatrix, speeds, orders, 2.0), loads);
  const ForcedResult tmm =
      compute_forced(m, options(ForcedMethod::kTmm, speeds, orders, 2.0), loads);
  const testing::CurveDifference d = testing::forced_difference(matrix, tmm);
  EXPECT_LE(d.relative, kAgreement) << d.curve;
  std::printf("%s: worst |tmm − matrix| / curve max %.3g (%s)\n", m.name.c_str(), d.relative,
              d.curve.c_str());
}

TEST(TransferMatrix, DampedChainEqualsMatrixMethod) {
  // A free-free chain (rigid-body mode at ω = 0, not on the grid) with hysteretic η, DIN 740
  // ψ, viscous relative and absolute damping and a zero-inertia hub, across its modes.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "chain",
    "discs": [{"id": "a", "inertia": 1.2, "damping": 5}, {"id": "b", "inertia": 0.4},
              {"id": "hub", "inertia": 0}, {"id": "c", "inertia": 2.5},
              {"id": "d", "inertia": 0.05, "damping": 2}, {"id": "e", "inertia": 8.0}],
    "shafts": [{"id": "s1", "from": "a", "to": "b", "stiffness": 3e6, "loss_factor": 0.02},
               {"id": "s2", "from": "b", "to": "hub", "stiffness": 2e5, "damping": 80},
               {"id": "s3", "from": "hub", "to": "c", "stiffness": 9e5, "relative_damping": 0.6},
               {"id": "s4", "from": "c", "to": "d", "stiffness": 5e5, "damping": 3,
                "loss_factor": 0.05},
               {"id": "s5", "from": "d", "to": "e", "stiffness": 4e7}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 100}]})");
  expect_equals_matrix(m, grid(20, 900, 60), {0.5, 1, 2.5, 6}, {0, 3});
}

/// tests/verification/test_time_domain.cpp's branched gear tree: an FE line shaft, a
/// zero-inertia hub, a bull gear meshing two pinions (ratios 2.5 and 4), dampers.
std::string branched(bool fe_line) {
  const std::string line =
      fe_line ? R"({"id": "line", "from": "engine", "to": "flange",
         "sections": [{"length_mm": 1500, "outer_diameter_mm": 90}],
         "distributed_inertia": true, "elements": 4, "damping": 60})"
              : R"({"id": "line", "from": "engine", "to": "flange", "stiffness": 7.5e5,
         "damping": 60, "loss_factor": 0.01})";
  return R"({"torsim": 1, "name": "branched",
  "discs": [
    {"id": "engine", "inertia": 3.0, "damping": 20},
    {"id": "flange", "inertia": 0.5},
    {"id": "hub", "inertia": 0},
    {"id": "bull", "inertia": 1.5},
    {"id": "pinion_p", "inertia": 0.1},
    {"id": "pinion_g", "inertia": 0.08},
    {"id": "propeller", "inertia": 0.6, "damping": 30},
    {"id": "generator", "inertia": 0.4}],
  "shafts": [)" +
         line + R"(,
    {"id": "coupling", "from": "flange", "to": "hub", "stiffness": 4e5, "damping": 150},
    {"id": "hub_shaft", "from": "hub", "to": "bull", "stiffness": 1e6, "damping": 40},
    {"id": "prop_shaft", "from": "pinion_p", "to": "propeller", "stiffness": 8e4, "damping": 20},
    {"id": "gen_shaft", "from": "pinion_g", "to": "generator", "stiffness": 6e4, "damping": 15,
     "loss_factor": 0.04}],
  "gears": [
    {"id": "gp", "from": "bull", "to": "pinion_p", "speed_ratio": 2.5},
    {"id": "gg", "from": "bull", "to": "pinion_g", "speed_ratio": 4.0, "reverses": false}],
  "excitations": [{"disc": "engine", "order": 3, "amplitude": 800, "phase_deg": 20}]})";
}

TEST(TransferMatrix, GearedBranchedTreeEqualsMatrixMethod) {
  // Lumped shafts (the brief's tree), then the FE line (consistent mass transferred by each
  // element's 2×2 dynamic stiffness); speeds 300–1200 rpm as the model's operating range.
  const std::vector<double> speeds = grid(31.4, 125.7, 80);
  expect_equals_matrix(testing::model_from_json(branched(false)), speeds, {1, 3, 4.5, 6, 12},
                       {0, 6, 1});
  expect_equals_matrix(testing::model_from_json(branched(true)), speeds, {1, 3, 4.5, 6, 12},
                       {0, 6, 1});
}

TEST(TransferMatrix, GroundedBranchesEqualMatrixMethod) {
  // Grounded ends (θ̂ = 0 there): a spring to ground from a branch, an FE shaft to ground and
  // a grounded branch behind a gear.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "grounded",
    "discs": [{"id": "a", "inertia": 1.0}, {"id": "b", "inertia": 0.3},
              {"id": "c", "inertia": 0.7}, {"id": "p", "inertia": 0.2}, {"id": "q", "inertia": 0.9}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 2e5, "loss_factor": 0.05},
               {"id": "bg", "from": "b", "to": "ground", "stiffness": 1e5, "damping": 10},
               {"id": "ac", "from": "a", "to": "c", "stiffness": 6e5, "damping": 30},
               {"id": "cg", "from": "c", "to": "ground",
                "sections": [{"length_mm": 800, "outer_diameter_mm": 60}],
                "distributed_inertia": true, "elements": 3, "loss_factor": 0.02},
               {"id": "pq", "from": "p", "to": "q", "stiffness": 3e5, "damping": 5},
               {"id": "qg", "from": "q", "to": "ground", "stiffness": 2e5, "damping": 8}],
    "gears": [{"id": "g", "from": "c", "to": "p", "speed_ratio": 1.7}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 100}]})");
  expect_equals_matrix(m, grid(10, 700, 50), {1, 2, 3.5}, {0, 4});
}

TEST(TransferMatrix, LoopIsAnInputErrorAtTheClosingShaft) {
  // A ring of three shafts; breadth first from a, s1 and s3 reach b and c, and s2 between
  // them closes the ring (/shafts/1; the shaft `modes --method holzer` names too).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "ring",
    "discs": [{"id": "a", "inertia": 1.0}, {"id": "b", "inertia": 1.0}, {"id": "c", "inertia": 1.0}],
    "shafts": [{"id": "s1", "from": "a", "to": "b", "stiffness": 1e5, "damping": 1},
               {"id": "s2", "from": "b", "to": "c", "stiffness": 1e5},
               {"id": "s3", "from": "c", "to": "a", "stiffness": 1e5}]})");
  const LoadFunction loads = [](double, Eigen::MatrixXcd& t) { t(0, 0) = 1.0; };
  try {
    compute_forced(m, options(ForcedMethod::kTmm, {100.0}, {1.0}), loads);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.json_path(), "/shafts/1");
    EXPECT_NE(std::string(e.what()).find("shaft \"s2\" closing a loop"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("ForcedMethod::kMatrix"), std::string::npos) << e.what();
  }
  // The matrix method serves it.
  EXPECT_NO_THROW(compute_forced(m, options(ForcedMethod::kMatrix, {100.0}, {1.0}), loads));
}

TEST(TransferMatrix, ModalDampingIsAnInputError) {
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "modal",
    "modal_damping_ratio": 0.02,
    "discs": [{"id": "a", "inertia": 1.0}, {"id": "b", "inertia": 1.0}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e5}]})");
  const LoadFunction loads = [](double, Eigen::MatrixXcd& t) { t(0, 0) = 1.0; };
  try {
    compute_forced(m, options(ForcedMethod::kTmm, {100.0}, {1.0}), loads);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.json_path(), "/modal_damping_ratio");
  }
}

TEST(TransferMatrix, UndampedResonanceOnAScanPointIsANumericalError) {
  // Disc on a spring to ground, undamped, ω exactly √(k/J) = 1000 rad/s: the dynamic
  // stiffness at the root is zero to working precision, as the matrix method reports.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "sdof",
    "discs": [{"id": "d", "inertia": 1.0}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 1e6}]})");
  const LoadFunction loads = [](double, Eigen::MatrixXcd& t) { t(0, 0) = 1.0; };
  EXPECT_THROW(compute_forced(m, options(ForcedMethod::kTmm, {1000.0}, {1.0}), loads),
               NumericalError);
  EXPECT_THROW(compute_forced(m, options(ForcedMethod::kMatrix, {1000.0}, {1.0}), loads),
               NumericalError);
}

}  // namespace
}  // namespace torsim::engine
