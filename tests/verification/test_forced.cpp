/// Verification of the frequency-domain steady state (engine/analysis/frequency/forced.hpp) and of
/// the phase-correct synthesis (engine/analysis/frequency/synthesis.hpp) against closed forms,
/// brute force, modal superposition and energy balance.

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "models/core/errors.hpp"
#include "models/section_stress.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using Complex = std::complex<double>;
using models::Model;

/// Closed forms and exact linear algebra on small, well-conditioned systems: rounding only.
constexpr double kExact = 1e-10;
constexpr double kPi = std::numbers::pi;

/// One harmonic torque at a station for each listed order.
struct Load {
  int station;
  int order_index;
  Complex amplitude;
};

LoadFunction fixed_loads(std::vector<Load> loads) {
  return [loads](double, Eigen::MatrixXcd& torque) {
    for (const Load& l : loads) torque(l.station, l.order_index) += l.amplitude;
  };
}

ForcedOptions options(std::vector<double> speeds, std::vector<double> orders, double cycle = 1.0) {
  ForcedOptions o;
  o.speeds = std::move(speeds);
  o.orders = std::move(orders);
  o.revolutions_per_cycle = cycle;
  return o;
}

TEST(Forced, SingleDiscOnSpringViscous) {
  // J θ̈ + c θ̇ + k θ = T₀ cos ωt: |θ̂| = T₀/sqrt((k − Jω²)² + (cω)²) (SDOF steady state).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "sdof",
    "discs": [{"id": "d", "inertia": 2.0, "damping": 30}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 8e5}]})");
  const double wn = std::sqrt(8e5 / 2.0);  // 632.5 rad/s
  for (double ratio : {0.3, 0.95, 1.0, 1.7}) {
    const double w = ratio * wn;
    const ForcedResult r = compute_forced(m, options({w}, {1.0}), fixed_loads({{0, 0, 1000.0}}));
    const double expected = 1000.0 / std::hypot(8e5 - 2.0 * w * w, 30.0 * w);
    EXPECT_NEAR(r.discs[0].amplitude[0] / expected, 1.0, kExact) << "ω/ωn = " << ratio;
    EXPECT_NEAR(r.shafts[0].vibratory_torque[0] / (8e5 * expected), 1.0, kExact);
    // Single order: the half-range equals the amplitude, and equals Σ|T̂|.
    EXPECT_NEAR(r.shafts[0].amplitude_sum[0] / r.shafts[0].vibratory_torque[0], 1.0, kExact);
    // Cyclic irregularity: 2·ω·|θ̂|/Ω with Ω = ω for order 1.
    EXPECT_NEAR(r.discs[0].cyclic_irregularity[0] / (2.0 * expected), 1.0, kExact);
  }
}

TEST(Forced, SingleDiscOnSpringHysteretic) {
  // Complex stiffness k(1 + iη): |θ̂| = T₀/|k(1 + iη) − Jω²|; at resonance the dynamic
  // magnifier is 1/η (docs/references.md §7).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "sdof-eta",
    "discs": [{"id": "d", "inertia": 2.0}],
    "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 8e5, "loss_factor": 0.05}]})");
  const double wn = std::sqrt(8e5 / 2.0);
  const ForcedResult r = compute_forced(m, options({wn}, {1.0}), fixed_loads({{0, 0, 1000.0}}));
  EXPECT_NEAR(r.discs[0].amplitude[0] / (1000.0 / 8e5 / 0.05), 1.0, kExact);
}

TEST(Forced, TwoDiscsAgainstDirectComplexSolve) {
  // Two discs on a damped spring, torque at disc a: solve the 2×2 complex system by hand,
  // θ̂ = Z⁻¹ F with Z = [k + iωc − J₁ω², −k − iωc; −k − iωc, k + iωc − J₂ω²].
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "two",
    "discs": [{"id": "a", "inertia": 3}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 4e5, "damping": 20}]})");
  const double w = 500.0;
  const ForcedResult r = compute_forced(m, options({w}, {1.0}), fixed_loads({{0, 0, 250.0}}));
  const Complex kc(4e5, 20 * w);
  const Complex z11 = kc - 3.0 * w * w, z22 = kc - 1.0 * w * w, z12 = -kc;
  const Complex det = z11 * z22 - z12 * z12;
  const Complex ta = z22 * 250.0 / det, tb = -z12 * 250.0 / det;
  EXPECT_NEAR(r.discs[0].amplitude[0] / std::abs(ta), 1.0, kExact);
  EXPECT_NEAR(r.discs[1].amplitude[0] / std::abs(tb), 1.0, kExact);
  EXPECT_NEAR(r.shafts[0].vibratory_torque[0] / std::abs(4e5 * (ta - tb)), 1.0, kExact);
}

TEST(Forced, TransmittedTorqueOfDampedCouplingsAgainstDirectSolveAndDenseSampling) {
  // a —[k, c, η coupling with limits]— b —[viscous damper, k = 0]— ring, two orders at a. The
  // transmitted
  // torque of an element is (k(1 + iη) + iωc)·Δθ̂ per order; the expected values come from the
  // 3×3 complex system Z θ̂ = F solved by LU here, and the half-range of the two-order synthesis
  // from 200 000 samples per cycle (sampling error ≤ Σq²|T̂|(π/N)²/2 ≈ 1e-9 relative).
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "damped",
    "discs": [{"id": "a", "inertia": 3}, {"id": "b", "inertia": 1}, {"id": "ring", "inertia": 0.5}],
    "shafts": [{"id": "coupling", "from": "a", "to": "b", "stiffness": 4e5, "damping": 20,
                "loss_factor": 0.16},
               {"id": "damper", "from": "b", "to": "ring", "stiffness": 0, "damping": 80},
               {"id": "plain", "from": "a", "to": "ground", "stiffness": 1e5}],
    "limits": {"couplings": {"coupling": {"tkw_nm": 1000}}}})");
  const double speed = 300.0;
  const std::vector<double> orders{1.0, 2.0};
  const std::vector<Complex> load{250.0, Complex(40.0, -70.0)};
  ForcedOptions o = options({speed}, orders);
  o.keep_orders = true;
  o.limited_couplings = {"coupling"};  // its "limits"
  const ForcedResult r = compute_forced(m, o, fixed_loads({{0, 0, load[0]}, {0, 1, load[1]}}));
  std::vector<Complex> coupling(2), coupling_elastic(2), damper(2);
  for (int q = 0; q < 2; ++q) {
    const double w = orders[static_cast<std::size_t>(q)] * speed;
    const Complex zc(4e5, 0.16 * 4e5 + w * 20.0), zd(0.0, w * 80.0);
    Eigen::Matrix3cd z;
    z << zc + 1e5 - 3.0 * w * w, -zc, 0.0, -zc, zc + zd - 1.0 * w * w, -zd, 0.0, -zd,
        zd - 0.5 * w * w;
    const Eigen::Vector3cd theta = z.lu().solve(Eigen::Vector3cd(load[q], 0.0, 0.0));
    coupling[q] = zc * (theta[0] - theta[1]);
    coupling_elastic[q] = 4e5 * (theta[0] - theta[1]);
    damper[q] = zd * (theta[1] - theta[2]);
  }
  const auto half_range = [](const std::vector<Complex>& x) {
    double lo = 1e300, hi = -1e300;
    const int n = 200000;
    for (int j = 0; j < n; ++j) {
      const double t = 2.0 * kPi * j / n;
      const double v =
          (x[0] * std::exp(Complex(0, t))).real() + (x[1] * std::exp(Complex(0, 2.0 * t))).real();
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return 0.5 * (hi - lo);
  };
  constexpr double kSampled = 1e-8;
  ASSERT_EQ(r.shafts[0].transmitted_torque.size(), 1);
  EXPECT_NEAR(r.shafts[0].transmitted_torque[0] / half_range(coupling), 1.0, kSampled);
  EXPECT_NEAR(r.shafts[0].vibratory_torque[0] / half_range(coupling_elastic), 1.0, kSampled);
  for (int q = 0; q < 2; ++q) {
    EXPECT_NEAR(r.shafts[0].transmitted_order_torque(0, q) / std::abs(coupling[q]), 1.0, kExact);
  }
  // The viscous damper transmits c·Δθ̇ (its elastic torque is 0).
  ASSERT_EQ(r.shafts[1].transmitted_torque.size(), 1);
  EXPECT_EQ(r.shafts[1].vibratory_torque[0], 0.0);
  EXPECT_NEAR(r.shafts[1].transmitted_torque[0] / half_range(damper), 1.0, kSampled);
  // An undamped shaft has none: what it transmits is its elastic torque.
  EXPECT_EQ(r.shafts[2].transmitted_torque.size(), 0);
  // Nor a damped shaft with stiffness > 0 and no coupling limits (a crank throw with its loss
  // factor: its stress is that of the elastic torque).
  const Model unlimited = testing::model_from_json(R"({"torsim": 1, "name": "u",
    "discs": [{"id": "a", "inertia": 3}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 4e5, "loss_factor": 0.16}]})");
  EXPECT_EQ(compute_forced(unlimited, o, fixed_loads({{0, 0, load[0]}}))
                .shafts[0]
                .transmitted_torque.size(),
            0);
}

TEST(Forced, SingularUndampedResonanceIsReported) {
  // Undamped SDOF exactly at ω_n: Z = 0. Reported as a numerical failure, never inf/NaN.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "undamped",
    "discs": [{"id": "d", "inertia": 1}], "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 4}]})");
  EXPECT_THROW(compute_forced(m, options({2.0}, {1.0}), fixed_loads({{0, 0, 1.0}})),
               NumericalError);
}

TEST(Forced, ErrorOfAParallelScanIsTheOneAtTheLowestSpeed) {
  // The same undamped SDOF (ω_n = 2 rad/s) over 200 speeds, handed out in blocks to 1, 2 and 4
  // threads: two scan points are singular, speed index 37 (at ω_n/2, for order 2) and 170 (at
  // ω_n, for order 1); every other point stays clear of ω_n for both orders. Whichever thread
  // meets which first, the reported error is the lowest speed's, and it is the same for every
  // number of threads.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "undamped",
    "discs": [{"id": "d", "inertia": 1}], "shafts": [{"id": "s", "from": "d", "to": "ground", "stiffness": 4}]})");
  for (const bool order_two_first : {true, false}) {
    std::vector<double> speeds;
    for (int i = 0; i < 200; ++i)
      speeds.push_back(1.4 * (1.0 + 0.001 * i));  // ω = 1.4…1.68, 2.8…3.4
    speeds[37] = order_two_first ? 1.0 : 2.0;
    speeds[170] = order_two_first ? 2.0 : 1.0;
    for (const int threads : {1, 2, 4}) {
      ForcedOptions o = options(speeds, {1.0, 2.0});
      o.threads = threads;
      try {
        compute_forced(m, o, fixed_loads({{0, 0, 1.0}, {0, 1, 1.0}}));
        ADD_FAILURE() << "no error with " << threads << " threads";
      } catch (const NumericalError& e) {
        const std::string expected = order_two_first ? "order 2" : "order 1";
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
            << threads << " threads: " << e.what();
      }
    }
  }
}

TEST(Forced, EnergyBalanceOnTheBenchGenset) {
  // Steady state: mean input power of every order equals the power dissipated by all
  // dampers (viscous absolute and relative), at resonance and away from it. Loads at the
  // throws with phases; the balance is exact up to rounding.
  const Model m = testing::model_from_json(
      testing::read_file(testing::source_dir() + "/bench/models/genset6.json"));
  std::vector<Load> loads;
  for (int c = 0; c < 6; ++c) {
    loads.push_back({m.throw_discs[static_cast<std::size_t>(c)], 0, std::polar(900.0, 0.7 * c)});
    loads.push_back({m.throw_discs[static_cast<std::size_t>(c)], 1, std::polar(400.0, -1.3 * c)});
  }
  const ModesResult modes = compute_modes(m, {});
  const double w2 = modes.modes[1].omega;  // one-node mode: resonance for order 4.5 at w2/4.5
  const ForcedResult r =
      compute_forced(m, options({w2 / 4.5, 100.0, 157.0}, {4.5, 6.0}, 2.0), fixed_loads(loads));
  for (Eigen::Index v = 0; v < 3; ++v) {
    for (Eigen::Index k = 0; k < 2; ++k) {
      EXPECT_GT(r.input_power(v, k), 0.0);
      EXPECT_NEAR(r.dissipated_power(v, k) / r.input_power(v, k), 1.0, 1e-9) << v << "," << k;
    }
  }
}

TEST(Forced, ModalSuperpositionWithModalDamping) {
  // With only modal damping, Θ̂ = Σ_i φ_i φ_iᵀ F/(ω_i² − ω² + 2iζω_iω), the rigid-body mode
  // contributing φ₀φ₀ᵀF/(−ω²) (mass-normalised modes: classical modal superposition).
  const std::string text = R"({"torsim": 1, "name": "modal", "modal_damping_ratio": 0.02,
    "discs": [{"id": "a", "inertia": 2}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 0.5}, {"id": "d", "inertia": 4}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 3e5}, {"id": "bc", "from": "b", "to": "c", "stiffness": 2e5},
               {"id": "cd", "from": "c", "to": "d", "stiffness": 5e5}]})";
  const Model m = testing::model_from_json(text);
  const ModalBasis basis = compute_modal_basis(m);
  Eigen::VectorXcd f = Eigen::VectorXcd::Zero(4);
  f[1] = Complex(300.0, 100.0);
  f[3] = Complex(-50.0, 20.0);
  for (double w : {150.0, 420.0, 777.0}) {
    Eigen::VectorXcd expected = Eigen::VectorXcd::Zero(4);
    for (Eigen::Index i = 0; i < 4; ++i) {
      const Eigen::VectorXd phi = basis.vectors.col(i);
      const double wi = std::sqrt(std::max(0.0, basis.omega_squared[i]));
      const double zeta = i < m.rigid_body_modes ? 0.0 : 0.02;
      expected += phi * (phi.dot(f.real()) + Complex(0, 1) * phi.dot(f.imag())) /
                  Complex(wi * wi - w * w, 2.0 * zeta * wi * w);
    }
    const ForcedResult r =
        compute_forced(m, options({w}, {1.0}), fixed_loads({{1, 0, f[1]}, {3, 0, f[3]}}));
    for (int d = 0; d < 4; ++d)
      EXPECT_NEAR(r.discs[static_cast<std::size_t>(d)].amplitude[0] / std::abs(expected[d]), 1.0,
                  1e-9);
    // Modal damping dissipates what is put in.
    EXPECT_NEAR(r.dissipated_power(0, 0) / r.input_power(0, 0), 1.0, 1e-9);
  }
}

TEST(Forced, LargeModelModalDampingOnTheLowestModes) {
  // Above kDenseEigenLimit coordinates modal damping acts on the lowest kLargeModelModes modes
  // as a low-rank term solved around the tree factorization (never n × n). Such damping keeps
  // the modes uncoupled, so modal superposition over all n modes is exact: closed-form modes of
  // n equal discs J on springs k, free-free (sample_models.hpp): ω_r = 2√(k/J)·sin(rπ/2n),
  // mass-normalised φ_r(j) = √(2/nJ)·cos(rπ(j+½)/n), φ_0 = 1/√(nJ);
  //   θ̂_d = Σ_r φ_r(0)φ_r(d)·F/(ω_r² − ω² + 2iζω_rω·[1 ≤ r < kLargeModelModes]).
  const int n = 2400;
  const double j = 1.0, k = 1e6, zeta = 0.02;
  std::string text = testing::uniform_chain(n, j, k, false);
  text.replace(0, 12, R"({"torsim": 1, "modal_damping_ratio": 0.02)");
  const Model m = testing::model_from_json(text);
  ASSERT_GT(m.dof_count, kDenseEigenLimit);
  const Complex f(700.0, -200.0);
  auto omega = [&](int r) { return 2.0 * std::sqrt(k / j) * std::sin(r * kPi / (2.0 * n)); };
  auto phi = [&](int r, int d) {
    return r == 0 ? 1.0 / std::sqrt(n * j)
                  : std::sqrt(2.0 / (n * j)) * std::cos(r * kPi * (d + 0.5) / n);
  };
  // Between modes 3 and 4 (damped), near mode 5 (damped), between 40 and 41 (undamped range).
  for (double w : {0.5 * (omega(3) + omega(4)), 1.001 * omega(5), 0.5 * (omega(40) + omega(41))}) {
    const ForcedResult r = compute_forced(m, options({w}, {1.0}), fixed_loads({{0, 0, f}}));
    for (int d : {0, n / 3, n - 1}) {
      Complex expected = 0.0;
      for (int mode = 0; mode < n; ++mode) {
        const double wr = omega(mode);
        const double c = (mode >= 1 && mode < kLargeModelModes) ? 2.0 * zeta * wr : 0.0;
        expected += phi(mode, 0) * phi(mode, d) * f / Complex(wr * wr - w * w, c * w);
      }
      EXPECT_NEAR(r.discs[static_cast<std::size_t>(d)].amplitude[0] / std::abs(expected), 1.0, 1e-8)
          << "disc " << d << " at " << w << " rad/s";
    }
    // The low-rank modal damping dissipates what is put in.
    EXPECT_NEAR(r.dissipated_power(0, 0) / r.input_power(0, 0), 1.0, 1e-8) << w;
  }
}

TEST(Forced, ZeroInertiaDiscEqualsSeriesSpring) {
  // A massless disc between springs k1, k2 is exactly one spring k1k2/(k1 + k2) (static
  // condensation): the responses of the discs with inertia are identical, and both springs
  // carry the same torque.
  const Model with = testing::model_from_json(R"({"torsim": 1, "name": "z",
    "discs": [{"id": "a", "inertia": 2, "damping": 5}, {"id": "mid", "inertia": 0}, {"id": "b", "inertia": 3}],
    "shafts": [{"id": "s1", "from": "a", "to": "mid", "stiffness": 1e6}, {"id": "s2", "from": "mid", "to": "b", "stiffness": 4e6}]})");
  const Model without = testing::model_from_json(R"({"torsim": 1, "name": "s",
    "discs": [{"id": "a", "inertia": 2, "damping": 5}, {"id": "b", "inertia": 3}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 8e5}]})");
  const ForcedResult r1 =
      compute_forced(with, options({300.0, 900.0}, {1.0}), fixed_loads({{0, 0, 100.0}}));
  const ForcedResult r2 =
      compute_forced(without, options({300.0, 900.0}, {1.0}), fixed_loads({{0, 0, 100.0}}));
  for (Eigen::Index v = 0; v < 2; ++v) {
    EXPECT_NEAR(r1.discs[2].amplitude[v] / r2.discs[1].amplitude[v], 1.0, kExact);
    EXPECT_NEAR(r1.shafts[0].vibratory_torque[v] / r2.shafts[0].vibratory_torque[v], 1.0, kExact);
    EXPECT_NEAR(r1.shafts[1].vibratory_torque[v] / r2.shafts[0].vibratory_torque[v], 1.0, kExact);
  }
}

TEST(Forced, GearedBranchEqualsReferredSystem) {
  // Engine disc e drives a propeller p through a 1/4 reduction (p turns 4× slower, reversed):
  // the referred system has k' = k/16, J' = J/16 (Tiwari eq. 39, 41). The real propeller
  // angle is −¼ of the referred one, the real shaft torque 4× the referred one; a torque T
  // at the real propeller appears as −T/4 referred (virtual work).
  const Model geared = testing::model_from_json(R"({"torsim": 1, "name": "g",
    "discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0.2}, {"id": "wheel", "inertia": 3.2}, {"id": "p", "inertia": 160}],
    "shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "wheel", "to": "p", "stiffness": 3.2e7, "damping": 800}],
    "gears": [{"id": "g", "from": "pin", "to": "wheel", "speed_ratio": 0.25}]})");
  const Model referred = testing::model_from_json(R"({"torsim": 1, "name": "r",
    "discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0.4}, {"id": "p", "inertia": 10}],
    "shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "pin", "to": "p", "stiffness": 2e6, "damping": 50}]})");
  const ForcedResult rg = compute_forced(geared, options({200.0, 450.0}, {1.0}),
                                         fixed_loads({{0, 0, 500.0}, {3, 0, 4000.0}}));
  const ForcedResult rr = compute_forced(referred, options({200.0, 450.0}, {1.0}),
                                         fixed_loads({{0, 0, 500.0}, {2, 0, -1000.0}}));
  for (Eigen::Index v = 0; v < 2; ++v) {
    EXPECT_NEAR(rg.discs[0].amplitude[v] / rr.discs[0].amplitude[v], 1.0, kExact);
    EXPECT_NEAR(rg.discs[3].amplitude[v] / (0.25 * rr.discs[2].amplitude[v]), 1.0, kExact);
    EXPECT_NEAR(rg.shafts[1].vibratory_torque[v] / (4.0 * rr.shafts[1].vibratory_torque[v]), 1.0,
                kExact);
  }
}

TEST(Forced, GearThatKeepsTheSenseEqualsReferredSystemAndIdlerTrain) {
  // The branch of GearedBranchEqualsReferredSystem behind a gear with "reverses": false: the
  // propeller angle is +¼ of the referred one, so its torque T appears as +T/4 referred (with
  // the reversing gear −T/4); and the same stage built as a physical idler train, pin → idler
  // (no inertia) → wheel at 1/2 each, two reversing meshes, gives the same response.
  const char* discs =
      R"("discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0.2}, {"id": "wheel", "inertia": 3.2}, {"id": "p", "inertia": 160}])";
  const char* shafts =
      R"("shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "wheel", "to": "p", "stiffness": 3.2e7, "damping": 800}])";
  const Model kept = testing::model_from_json(fmt::format(R"({{"torsim": 1, "name": "k", {}, {},
    "gears": [{{"id": "g", "from": "pin", "to": "wheel", "speed_ratio": 0.25, "reverses": false}}]}})",
                                                          discs, shafts));
  std::string idler_discs = discs;
  idler_discs.insert(idler_discs.size() - 1, R"(, {"id": "idler", "inertia": 0})");
  const Model idler = testing::model_from_json(fmt::format(
      R"({{"torsim": 1, "name": "i", {}, {},
    "gears": [{{"id": "g1", "from": "pin", "to": "idler", "speed_ratio": 0.5}},
              {{"id": "g2", "from": "idler", "to": "wheel", "speed_ratio": 0.5}}]}})",
      idler_discs, shafts));
  const Model referred = testing::model_from_json(R"({"torsim": 1, "name": "r",
    "discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0.4}, {"id": "p", "inertia": 10}],
    "shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "pin", "to": "p", "stiffness": 2e6, "damping": 50}]})");
  EXPECT_NEAR(kept.stations[3].speed_factor, 0.25, kExact);
  EXPECT_NEAR(idler.stations[3].speed_factor, 0.25, kExact);
  const ForcedResult rk = compute_forced(kept, options({200.0, 450.0}, {1.0}),
                                         fixed_loads({{0, 0, 500.0}, {3, 0, 4000.0}}));
  const ForcedResult ri = compute_forced(idler, options({200.0, 450.0}, {1.0}),
                                         fixed_loads({{0, 0, 500.0}, {3, 0, 4000.0}}));
  const ForcedResult rr = compute_forced(referred, options({200.0, 450.0}, {1.0}),
                                         fixed_loads({{0, 0, 500.0}, {2, 0, 1000.0}}));
  for (Eigen::Index v = 0; v < 2; ++v) {
    EXPECT_NEAR(rk.discs[0].amplitude[v] / rr.discs[0].amplitude[v], 1.0, kExact);
    EXPECT_NEAR(rk.discs[3].amplitude[v] / (0.25 * rr.discs[2].amplitude[v]), 1.0, kExact);
    EXPECT_NEAR(rk.shafts[1].vibratory_torque[v] / (4.0 * rr.shafts[1].vibratory_torque[v]), 1.0,
                kExact);
    for (int d = 0; d < 4; ++d) {
      EXPECT_NEAR(ri.discs[static_cast<std::size_t>(d)].amplitude[v] /
                      rk.discs[static_cast<std::size_t>(d)].amplitude[v],
                  1.0, kExact);
    }
    EXPECT_NEAR(ri.shafts[0].vibratory_torque[v] / rk.shafts[0].vibratory_torque[v], 1.0, kExact);
    EXPECT_NEAR(ri.shafts[1].vibratory_torque[v] / rk.shafts[1].vibratory_torque[v], 1.0, kExact);
    // The first mesh of the train carries the one gear's mesh torque (the idler has no inertia).
    EXPECT_NEAR(ri.gears[0].vibratory_torque[v] / rk.gears[0].vibratory_torque[v], 1.0, kExact);
  }
}

TEST(Forced, MeshTorqueFromEitherWheelAgrees) {
  // The mesh torque is computed from the equilibrium of the wheels on the gear's "from" side
  // (GearResponse). Declared pin → wheel it comes from the pinion's equilibrium, declared
  // wheel → pin from the wheel's: the two must satisfy the rigid mesh's virtual work,
  // T_pin·f_pin + T_wheel·f_wheel = 0, i.e. |T_pin| = ¼·|T_wheel| for the 1/4 reduction, with
  // inertia on both wheels, damping in s2 and torques at both ends.
  const std::string discs =
      R"("discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0.2}, {"id": "wheel", "inertia": 3.2}, {"id": "p", "inertia": 160}],
    "shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "wheel", "to": "p", "stiffness": 3.2e7, "damping": 800}],)";
  const Model forward = testing::model_from_json(
      R"({"torsim": 1, "name": "f", )" + discs +
      R"("gears": [{"id": "g", "from": "pin", "to": "wheel", "speed_ratio": 0.25}]})");
  const Model backward = testing::model_from_json(
      R"({"torsim": 1, "name": "b", )" + discs +
      R"("gears": [{"id": "g", "from": "wheel", "to": "pin", "speed_ratio": 4}]})");
  // Same physical loads: forward's reference is e; backward's too (speed factors of p differ
  // only in sign convention of the declaration, the physics is the same).
  const auto loads = fixed_loads({{0, 0, 500.0}, {3, 0, 4000.0}});
  const ForcedResult f = compute_forced(forward, options({200.0, 450.0, 900.0}, {1.0}), loads);
  const ForcedResult b = compute_forced(backward, options({200.0, 450.0, 900.0}, {1.0}), loads);
  ASSERT_EQ(f.gears.size(), 1u);
  for (Eigen::Index v = 0; v < 3; ++v) {
    EXPECT_NEAR(f.gears[0].vibratory_torque[v] / (0.25 * b.gears[0].vibratory_torque[v]), 1.0,
                kExact);
  }
  // Massless wheels: the mesh torque is the torque of the pinion's only shaft.
  const Model massless = testing::model_from_json(R"({"torsim": 1, "name": "m",
    "discs": [{"id": "e", "inertia": 5, "damping": 10}, {"id": "pin", "inertia": 0}, {"id": "wheel", "inertia": 0}, {"id": "p", "inertia": 160}],
    "shafts": [{"id": "s1", "from": "e", "to": "pin", "stiffness": 2e6}, {"id": "s2", "from": "wheel", "to": "p", "stiffness": 3.2e7, "damping": 800}],
    "gears": [{"id": "g", "from": "pin", "to": "wheel", "speed_ratio": 0.25}]})");
  const ForcedResult m = compute_forced(massless, options({200.0, 450.0}, {1.0}), loads);
  for (Eigen::Index v = 0; v < 2; ++v)
    EXPECT_NEAR(m.gears[0].vibratory_torque[v] / m.shafts[0].vibratory_torque[v], 1.0, kExact);
}

TEST(Forced, ManyOrdersInBlocksAgainstDenseSolves) {
  // The tree solve runs all orders of a speed at once, in blocks of at most 64
  // (dynamic_solver.cpp, tree_solve_lanes); 150 orders make two full blocks and a part block.
  // Reference: every order solved on its own by a dense complex LU of K + iH + iωC − ω²M; exact to
  // rounding.
  const Model m = testing::model_from_json(R"({"torsim": 1, "name": "chain3",
    "discs": [{"id": "a", "inertia": 1.5, "damping": 4}, {"id": "b", "inertia": 0.7},
              {"id": "c", "inertia": 3.1}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 4e5, "damping": 60},
               {"id": "bc", "from": "b", "to": "c", "stiffness": 9e5, "damping": 25}]})");
  std::vector<double> orders;
  std::vector<Load> loads;
  for (int k = 0; k < 150; ++k) {
    orders.push_back(0.5 * (k + 1));
    loads.push_back({k % 3, k, std::polar(100.0 + k, 0.7 * k)});
  }
  ForcedOptions o = options({37.0, 151.0}, orders, 2.0);
  o.keep_orders = true;
  const ForcedResult r = compute_forced(m, o, fixed_loads(loads));
  const Complex i(0.0, 1.0);
  const Eigen::MatrixXcd k = Eigen::MatrixXd(m.stiffness).cast<Complex>();
  const Eigen::MatrixXcd h = Eigen::MatrixXd(m.hysteretic).cast<Complex>();
  const Eigen::MatrixXcd c = Eigen::MatrixXd(m.damping).cast<Complex>();
  const Eigen::MatrixXcd mass = Eigen::MatrixXd(m.mass).cast<Complex>();
  for (Eigen::Index v = 0; v < 2; ++v) {
    for (std::size_t q = 0; q < orders.size(); ++q) {
      const double w = orders[q] * o.speeds[static_cast<std::size_t>(v)];
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(m.dof_count);
      const models::Station& st = m.stations[static_cast<std::size_t>(loads[q].station)];
      f[st.dof] = st.dof_factor * loads[q].amplitude;
      const Eigen::VectorXcd x = (k + i * h + (i * w) * c - (w * w) * mass).partialPivLu().solve(f);
      for (std::size_t d = 0; d < 3; ++d) {
        const models::Station& sd = m.stations[d];
        const double expected = std::abs(sd.dof_factor * x[sd.dof]);
        EXPECT_NEAR(r.discs[d].order_amplitude(v, static_cast<Eigen::Index>(q)), expected,
                    kExact * x.cwiseAbs().maxCoeff())
            << "disc " << d << ", order " << orders[q] << ", speed " << v;
      }
    }
  }
}

/// The scan refines only the elements of a shaft (of a section, for FE shafts of several
/// sections) that can hold its largest half-range or stress (bounds from the samples); here every
/// element is solved independently (dense complex LU of K + iH + iωC − ω²M on the reduced
/// coordinates, θ_s = f_s·q_dof) and synthesised one by one (Synthesis::extremes, tested against
/// brute force below): the shaft's largest torque, its stress and each section's torque. Throws
/// loaded with 24 half orders of scattered phases; speeds near and between resonances. Both
/// sides are exact to the synthesis bound 1.1e-10·Σ|X̂| plus rounding: 1e-9 relative.
void expect_fe_scan_matches_every_element(const Model& m) {
  std::vector<double> orders;
  for (int k = 1; k <= 24; ++k) orders.push_back(0.5 * k);
  std::vector<Load> loads;
  for (int c = 0; c < 6; ++c) {
    for (int k = 0; k < 24; ++k) {
      loads.push_back({m.throw_discs[static_cast<std::size_t>(c)], k,
                       std::polar(2000.0 / (1.0 + k), 0.9 * c * (k + 1) + 0.3 * k * k)});
    }
  }
  const std::vector<double> speeds = {60.0, 97.3, 131.0, 157.08};
  const ForcedResult r = compute_forced(m, options(speeds, orders, 2.0), fixed_loads(loads));
  const Synthesis synthesis(orders, 2.0);
  const Complex i(0.0, 1.0);
  const Eigen::MatrixXcd k = Eigen::MatrixXd(m.stiffness).cast<Complex>();
  const Eigen::MatrixXcd h = Eigen::MatrixXd(m.hysteretic).cast<Complex>();
  const Eigen::MatrixXcd c = Eigen::MatrixXd(m.damping).cast<Complex>();
  const Eigen::MatrixXcd mass = Eigen::MatrixXd(m.mass).cast<Complex>();
  for (std::size_t v = 0; v < speeds.size(); ++v) {
    const auto ne = static_cast<Eigen::Index>(m.elements.size());
    Eigen::MatrixXcd torque(24, ne);
    for (Eigen::Index q = 0; q < 24; ++q) {
      const double w = orders[static_cast<std::size_t>(q)] * speeds[v];
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(m.dof_count);
      for (const Load& l : loads) {
        if (l.order_index != q) continue;
        const models::Station& st = m.stations[static_cast<std::size_t>(l.station)];
        f[st.dof] += st.dof_factor * l.amplitude;
      }
      const Eigen::VectorXcd dofs =
          (k + i * h + (i * w) * c - (w * w) * mass).partialPivLu().solve(f);
      auto angle = [&](int s) {
        const models::Station& st = m.stations[static_cast<std::size_t>(s)];
        return st.dof_factor * dofs[st.dof];
      };
      for (Eigen::Index e = 0; e < ne; ++e) {
        const models::Element& el = m.elements[static_cast<std::size_t>(e)];
        torque(q, e) =
            el.k * (angle(el.a) - (el.b == models::kGround ? Complex(0.0) : angle(el.b)));
      }
    }
    for (std::size_t s = 0; s < m.shafts.size(); ++s) {
      double largest = 0.0, stress = 0.0, bound = 0.0;
      std::vector<double> section_largest(m.shafts[s].sections.size(), 0.0);
      for (Eigen::Index e = 0; e < ne; ++e) {
        const models::Element& el = m.elements[static_cast<std::size_t>(e)];
        if (el.shaft != static_cast<int>(s)) continue;
        const Eigen::VectorXcd x = torque.col(e);
        const auto [lo, hi] = synthesis.extremes(x);
        largest = std::max(largest, 0.5 * (hi - lo));
        bound = std::max(bound, x.cwiseAbs().sum());
        if (m.shafts[s].has_geometry()) {
          const auto& sec = m.shafts[s].sections[static_cast<std::size_t>(el.section)];
          stress = std::max(
              stress, 0.5 * (hi - lo) / section_modulus(sec.outer_diameter, sec.inner_diameter));
          double& own = section_largest[static_cast<std::size_t>(el.section)];
          own = std::max(own, 0.5 * (hi - lo));
        }
      }
      for (std::size_t sec = 0; sec < section_largest.size(); ++sec) {
        EXPECT_NEAR(r.shafts[s].section_torque(static_cast<Eigen::Index>(v),
                                               static_cast<Eigen::Index>(sec)),
                    section_largest[sec], 1e-9 * bound)
            << m.shafts[s].id << " section " << sec + 1 << " at " << speeds[v] << " rad/s";
      }
      EXPECT_NEAR(r.shafts[s].vibratory_torque[static_cast<Eigen::Index>(v)], largest, 1e-9 * bound)
          << m.shafts[s].id << " at " << speeds[v] << " rad/s";
      if (m.shafts[s].has_geometry()) {
        EXPECT_NEAR(r.shafts[s].stress[static_cast<Eigen::Index>(v)] / stress, 1.0, 1e-9)
            << m.shafts[s].id << " at " << speeds[v] << " rad/s";
      }
    }
  }
}

TEST(Forced, FeShaftLargestElementAgainstEveryElementSynthesised) {
  // The bench shaft line: a 70-element FE line shaft of one section.
  expect_fe_scan_matches_every_element(testing::model_from_json(
      testing::read_file(testing::source_dir() + "/bench/models/shaftline80.json")));
}

TEST(Forced, FeShaftOfTwoSectionsPerSectionTorquesAgainstEveryElementSynthesised) {
  // The same line shaft as 6 m of Ø200 solid and 4 m of Ø220/150 hollow: the elements are
  // grouped per section, each section's torque is the largest of its own elements'.
  nlohmann::json j = nlohmann::json::parse(
      testing::read_file(testing::source_dir() + "/bench/models/shaftline80.json"));
  for (nlohmann::json& shaft : j["shafts"]) {
    if (!shaft.contains("sections")) continue;
    shaft["sections"] = nlohmann::json::array(
        {{{"length_mm", 6000.0}, {"outer_diameter_mm", 200.0}},
         {{"length_mm", 4000.0}, {"outer_diameter_mm", 220.0}, {"inner_diameter_mm", 150.0}}});
  }
  expect_fe_scan_matches_every_element(testing::model_from_json(j.dump()));
}

TEST(Synthesis, HalfRangeAgainstBruteForceSampling) {
  // 24 half orders over a 720° cycle with scattered amplitudes and phases (a deterministic
  // sequence): the polished extremes agree with 2²⁰ samples, whose own error is at most
  // Σ q²|X̂|·(Δθ)²/8 ≈ 2e-8 relative here.
  std::vector<double> orders;
  Eigen::VectorXcd x(24);
  for (int k = 0; k < 24; ++k) {
    orders.push_back(0.5 * (k + 1));
    x[k] = std::polar(1.0 / (1.0 + 0.3 * k) * (1.0 + 0.5 * std::sin(3.1 * k)), 2.3 * k * k + 0.4);
  }
  const Synthesis s(orders, 2.0);
  EXPECT_TRUE(s.is_periodic());
  const auto [lo, hi] = s.extremes(x);
  double blo = 1e300, bhi = -1e300;
  const int n = 1 << 20;
  for (int j = 0; j < n; ++j) {
    const double v = s.value(x, 4.0 * kPi * j / n);
    blo = std::min(blo, v);
    bhi = std::max(bhi, v);
  }
  EXPECT_NEAR(hi, bhi, 1e-7 * (bhi - blo));
  EXPECT_NEAR(lo, blo, 1e-7 * (bhi - blo));
  EXPECT_GE(hi, bhi - 1e-15);  // polished extremes are never inside the sampled range
  EXPECT_LE(lo, blo + 1e-15);
  // The synthesis is well below the sum of amplitudes (docs/references.md §4.6).
  EXPECT_LT(0.5 * (hi - lo), x.cwiseAbs().sum());
  Eigen::VectorXd half;
  Eigen::MatrixXd work;
  s.half_ranges(Eigen::MatrixXcd(x), half, work);
  EXPECT_NEAR(half[0], 0.5 * (hi - lo), 1e-12 * (hi - lo));
}

TEST(Synthesis, ManySignalsAgainstPolishedBruteForce) {
  // 400 pseudo-random signals of 24 half orders (a fixed LCG, so the test is repeatable):
  // flat spectra, spectra dominated by the highest order, and pairs of nearly equal peaks
  // (a 1st and a 12th order with the 12th tuned so two maxima differ by ~1e-6). Reference:
  // the best of 8192 samples, each neighbourhood ±1 sample polished by 200 golden-section
  // steps on the exact synthesis (value()), which resolves the extreme to ~1e-15 relative.
  // Bound under test: the Taylor remainder Σ|X̂|(π/4)¹²/12! ≈ 1.1e-10 relative to Σ|X̂|.
  std::vector<double> orders;
  for (int k = 0; k < 24; ++k) orders.push_back(0.5 * (k + 1));
  const Synthesis s(orders, 2.0);
  std::uint64_t state = 12345;
  auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  auto reference = [&s](const Eigen::VectorXcd& x, double sign) {
    const int n = 8192;
    const double h = 4.0 * kPi / n;
    int best = 0;
    for (int j = 1; j < n; ++j)
      if (sign * s.value(x, h * j) > sign * s.value(x, h * best)) best = j;
    double lo = h * (best - 1);
    double hi = h * (best + 1);
    for (int i = 0; i < 200; ++i) {
      const double m1 = lo + 0.381966 * (hi - lo);
      const double m2 = hi - 0.381966 * (hi - lo);
      if (sign * s.value(x, m1) < sign * s.value(x, m2)) {
        lo = m1;
      } else {
        hi = m2;
      }
    }
    return std::max(sign * s.value(x, 0.5 * (lo + hi)), sign * s.value(x, h * best)) * sign;
  };
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::VectorXcd x = Eigen::VectorXcd::Zero(24);
    const int kind = trial % 3;
    for (int k = 0; k < 24; ++k) {
      const double amplitude = kind == 1 ? (k == 23 ? 1.0 : 0.05 * uniform()) : uniform();
      x[k] = std::polar(amplitude, 2.0 * kPi * uniform());
    }
    if (kind == 2) {  // cos φ/2... two near-equal maxima: 1st order plus a small 12th order
      x.setZero();
      x[1] = 1.0;
      x[23] = std::polar(0.02, 1e-6 * uniform());
    }
    const auto [lo, hi] = s.extremes(x);
    const double scale = x.cwiseAbs().sum();
    EXPECT_NEAR(hi, reference(x, 1.0), 2e-10 * scale) << "trial " << trial;
    EXPECT_NEAR(lo, reference(x, -1.0), 2e-10 * scale) << "trial " << trial;
  }
}

TEST(Synthesis, CommonPeriod) {
  // Half orders repeat in 2 revolutions; a 5th order of a disc geared 1/3 (q_ref = 5/3)
  // needs 6 revolutions for both.
  EXPECT_DOUBLE_EQ(common_period({0.5, 1.0, 1.5}, 2.0, 64.0), 2.0);
  EXPECT_DOUBLE_EQ(common_period({0.5, 5.0 / 3.0}, 2.0, 64.0), 6.0);
  EXPECT_DOUBLE_EQ(common_period({std::sqrt(2.0)}, 1.0, 16.0), 16.0);
}

}  // namespace
}  // namespace torsim::engine
