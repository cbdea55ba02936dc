/// Verification of the consistent-mass shaft elements (Tiwari eqs. 105-108, "distributed_inertia")
/// against the continuous shaft: a uniform steel shaft L = 2 m, D = 0.1 m, G = 80 GPa,
/// ρ = 7850 kg/m³, fixed-free and free-free, with n = 1..64 linear elements, by both methods.
///
/// Closed forms used (c = sqrt(G/ρ), wave speed of torsion):
///  - continuous shaft: fixed-free ω_r = (2r − 1)πc/(2L), free-free ω_r = rπc/L, r = 1, 2, ...
///    (elastic modes; free-free also has the rigid mode ω_0 = 0);
///  - the FE model itself: n equal consistent-mass linear elements of length h = L/n have the
///    discrete modes u_j = cos/sin(jθ) with ω_h² = (c/h)²·6(1 − cos θ)/(2 + cos θ), from the
///    interior-node equation (c²/h²)(−u_{j−1} + 2u_j − u_{j+1}) = ω²(u_{j−1} + 4u_j + u_{j+1})/6;
///    θ = (2r − 1)π/(2n) fixed-free (the free end is the mirror plane of a fixed-fixed shaft of
///    2n elements), θ = rπ/n free-free. Expanding, ω_h/ω = 1 + (θ²)/24 + O(θ⁴): the relative
///    error falls as h² (order 2), and ω_h > ω (the consistent mass gives an upper bound).
///
/// The free ends are discs of inertia 0: the loader accepts them because the FE consistent mass
/// gives those coordinates inertia (checked below), so no artificial end inertia is needed.

#include <cmath>
#include <numbers>
#include <stdexcept>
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

constexpr double kPi = std::numbers::pi;
constexpr double kLength = 2.0;      // [m]
constexpr double kDiameter = 0.1;    // [m]
constexpr double kShear = 80e9;      // [Pa]
constexpr double kDensity = 7850.0;  // [kg/m³]

/// The project's requirement: eigen and Holzer agree to 1e-6 relative on frequencies and
/// max-normalised shapes.
constexpr double kMethodsAgree = 1e-6;
/// FE frequencies vs the FE model's own closed form (dispersion relation above): both are exact
/// for the discrete model, so only rounding separates them; the dense solver on these
/// tridiagonal problems (ω²_max/ω²_min ≈ 2e4 at n = 64) is good to ~1e-12.
constexpr double kDiscreteClosedForm = 1e-9;
/// Values quoted to 9 significant digits in docs/validation-tiwari-examples.md: good to 5e-9
/// relative.
constexpr double kQuoted9Digits = 1e-8;
/// Observed order of convergence log2(e_h/e_{h/2}) of the frequency error, expected 2
/// (ω_h/ω − 1 = θ²/24 + O(θ⁴)); the O(θ⁴) term shifts the observed order by < 0.01 for
/// θ ≤ 3π/8 (n ≥ 8 for the first 3 modes), so [1.8, 2.2] is a generous window that still rejects a
/// first-order or a fourth-order scheme. At n = 4 mode 3 is not yet asymptotic (θ = 5π/8
/// fixed-free, 3π/4 free-free, observed orders 1.92 and 1.74), so the order is asserted from n = 8
/// on.
constexpr double kOrderMin = 1.8;
constexpr double kOrderMax = 2.2;
constexpr int kAsymptoticFrom = 8;
/// Identities up to floating-point rounding (sums of compliances and inertias).
constexpr double kRounding = 1e-12;

const double kWaveSpeed = std::sqrt(kShear / kDensity);  // c [m/s]

constexpr ModesMethod kBothMethods[] = {ModesMethod::kEigen, ModesMethod::kHolzer};
const char* name(ModesMethod m) {
  return m == ModesMethod::kEigen ? "eigen" : "holzer";
}

ModesResult modes(const Model& m, ModesMethod method, int count = 0) {
  ModesOptions o;
  o.method = method;
  o.count = count;
  return compute_modes(m, o);
}

enum class Ends { kFixedFree, kFreeFree };

/// The uniform shaft with n consistent-mass elements; free ends are discs of inertia 0.
std::string uniform_shaft(Ends ends, int n) {
  const std::string shaft = fmt::format(
      R"("sections": [{{"length_mm": {}, "outer_diameter_mm": {}}}], "shear_modulus": {},
         "density": {}, "distributed_inertia": true, "elements": {})",
      kLength * 1e3, kDiameter * 1e3, kShear, kDensity, n);
  if (ends == Ends::kFixedFree) {
    return fmt::format(R"({{"torsim": 1, "name": "fixed-free shaft",
      "discs": [{{"id": "tip", "inertia": 0}}],
      "shafts": [{{"id": "s", "from": "tip", "to": "ground", {}}}]}})",
                       shaft);
  }
  return fmt::format(R"({{"torsim": 1, "name": "free-free shaft",
    "discs": [{{"id": "a", "inertia": 0}}, {{"id": "b", "inertia": 0}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", {}}}]}})",
                     shaft);
}

/// Continuous shaft, elastic mode r = 1, 2, ... [rad/s].
double exact_omega(Ends ends, int r) {
  const double w = kPi * kWaveSpeed / kLength;
  return ends == Ends::kFixedFree ? (r - 0.5) * w : r * w;
}

/// The FE model's own elastic mode r with n elements (dispersion relation, file comment).
double discrete_omega(Ends ends, int n, int r) {
  const double theta = ends == Ends::kFixedFree ? (r - 0.5) * kPi / n : r * kPi / n;
  const double h = kLength / n;
  return kWaveSpeed / h * std::sqrt(6.0 * (1.0 - std::cos(theta)) / (2.0 + std::cos(theta)));
}

/// Eigen and Holzer agree on every mode of the model (frequency, rigid flag and shape).
void expect_methods_agree(const Model& m, const std::string& what) {
  const ModesResult e = modes(m, ModesMethod::kEigen);
  // A throw is reported per model, so that one failing mesh does not hide the others.
  ModesResult h;
  try {
    h = modes(m, ModesMethod::kHolzer);
  } catch (const std::exception& ex) {
    ADD_FAILURE() << what << ": holzer threw: " << ex.what();
    return;
  }
  ASSERT_EQ(e.modes.size(), h.modes.size()) << what;
  for (std::size_t i = 0; i < e.modes.size(); ++i) {
    EXPECT_EQ(e.modes[i].rigid_body, h.modes[i].rigid_body) << what << ", mode " << i + 1;
    EXPECT_LE(std::abs(e.modes[i].omega - h.modes[i].omega), kMethodsAgree * e.modes[i].omega)
        << what << ", mode " << i + 1 << ": eigen " << e.modes[i].omega << ", holzer "
        << h.modes[i].omega;
    // Uniform-shaft frequencies are simple, so shapes are unique up to the shared convention.
    EXPECT_LE((e.modes[i].shape - h.modes[i].shape).cwiseAbs().maxCoeff(), kMethodsAgree)
        << what << ", mode " << i + 1;
  }
}

/// Index of the first elastic mode.
std::size_t first_elastic(Ends ends) {
  return ends == Ends::kFixedFree ? 0u : 1u;
}

TEST(FeConvergence, FreeEndDiscsOfZeroInertiaAreHeldByTheConsistentMass) {
  for (Ends ends : {Ends::kFixedFree, Ends::kFreeFree}) {
    const Model m = testing::model_from_json(uniform_shaft(ends, 4));
    EXPECT_TRUE(m.massless_dofs.empty());
    EXPECT_EQ(m.dof_count, ends == Ends::kFixedFree ? 4 : 5);
    EXPECT_EQ(m.rigid_body_modes, ends == Ends::kFixedFree ? 0 : 1);
    // The elements carry the whole shaft inertia ρ·I_p·L = ρ·π·D⁴/32·L.
    const double j = kDensity * kPi * std::pow(kDiameter, 4) / 32.0 * kLength;
    EXPECT_NEAR(m.total_inertia() / j, 1.0, kRounding);
  }
}

// Tiwari, FE part, eqs. (122)-(125) (pp. 69-70): a fixed-free
// uniform shaft of two consistent-mass elements, l = L/2, a = GJ/l, b = ρJl/6, gives
// 7b²ω⁴ − 10abω² + a² = 0, so ω² = (a/b)(5 ± 3√2)/7, i.e. ωL/c = 1.61141568 and 5.62930313
// (docs/validation-tiwari-examples.md; exact continuum π/2 and 3π/2). Both roots are positive and
// physical: the notes' remark that "only the positive sign" is valid is wrong. One element:
// ωL/c = √3 = 1.73205081.
TEST(FeConvergence, TwoAndOneElementFixedFreeValues) {
  const Model two = testing::model_from_json(uniform_shaft(Ends::kFixedFree, 2));
  const Model one = testing::model_from_json(uniform_shaft(Ends::kFixedFree, 1));
  const double scale = kLength / kWaveSpeed;  // ω → ωL/c
  for (ModesMethod method : kBothMethods) {
    SCOPED_TRACE(name(method));
    const ModesResult r2 = modes(two, method);
    ASSERT_EQ(r2.modes.size(), 2u);  // both roots of the quadratic in ω²
    EXPECT_NEAR(r2.modes[0].omega * scale / 1.61141568, 1.0, kQuoted9Digits);
    EXPECT_NEAR(r2.modes[1].omega * scale / 5.62930313, 1.0, kQuoted9Digits);
    // Same from the notes' closed form: (ωL/c)² = 4·6·(5 ∓ 3√2)/7 with l = L/2.
    EXPECT_NEAR(r2.modes[0].omega * scale / std::sqrt(24.0 * (5.0 - 3.0 * std::sqrt(2.0)) / 7.0),
                1.0, kDiscreteClosedForm);
    EXPECT_NEAR(r2.modes[1].omega * scale / std::sqrt(24.0 * (5.0 + 3.0 * std::sqrt(2.0)) / 7.0),
                1.0, kDiscreteClosedForm);
    const ModesResult r1 = modes(one, method);
    ASSERT_EQ(r1.modes.size(), 1u);
    EXPECT_NEAR(r1.modes[0].omega * scale / 1.73205081, 1.0, kQuoted9Digits);
    EXPECT_NEAR(r1.modes[0].omega * scale / std::sqrt(3.0), 1.0, kDiscreteClosedForm);
  }
  expect_methods_agree(two, "2 elements");
  expect_methods_agree(one, "1 element");
}

TEST(FeConvergence, UniformShaftConvergesAtOrderTwoFromAbove) {
  const std::vector<int> meshes = {4, 8, 16, 32, 64};
  constexpr int kModes = 3;
  for (Ends ends : {Ends::kFixedFree, Ends::kFreeFree}) {
    const char* label = ends == Ends::kFixedFree ? "fixed-free" : "free-free";
    for (ModesMethod method : kBothMethods) {
      SCOPED_TRACE(fmt::format("{}, {}", label, name(method)));
      // error[i][r]: relative error of elastic mode r + 1 with meshes[i] elements.
      std::vector<std::vector<double>> error;
      for (int n : meshes) {
        const Model m = testing::model_from_json(uniform_shaft(ends, n));
        const std::size_t e0 = first_elastic(ends);
        // Only the modes needed (EigenAndHolzerAgreeOnEveryMesh covers all of them).
        const ModesResult res = modes(m, method, static_cast<int>(e0) + kModes);
        ASSERT_GE(res.modes.size(), e0 + kModes);
        if (ends == Ends::kFreeFree) {
          EXPECT_TRUE(res.modes[0].rigid_body);
          EXPECT_EQ(res.modes[0].omega, 0.0);
        }
        std::vector<double> row;
        for (int r = 1; r <= kModes; ++r) {
          const double w = res.modes[e0 + static_cast<std::size_t>(r - 1)].omega;
          // The FE model is solved exactly (its own dispersion relation) ...
          EXPECT_NEAR(w / discrete_omega(ends, n, r), 1.0, kDiscreteClosedForm)
              << "n = " << n << ", mode " << r;
          // ... and, with consistent mass, lies above the continuous shaft.
          EXPECT_GT(w, exact_omega(ends, r)) << "n = " << n << ", mode " << r;
          row.push_back(w / exact_omega(ends, r) - 1.0);
        }
        error.push_back(row);
      }
      for (std::size_t i = 0; i + 1 < meshes.size(); ++i) {
        for (std::size_t r = 0; r < kModes; ++r) {
          EXPECT_LT(error[i + 1][r], error[i][r])
              << "mode " << r + 1 << ": n = " << meshes[i] << " → " << meshes[i + 1];
          if (meshes[i] < kAsymptoticFrom) continue;
          const double order = std::log2(error[i][r] / error[i + 1][r]);
          EXPECT_GE(order, kOrderMin) << "mode " << r + 1 << ", n = " << meshes[i];
          EXPECT_LE(order, kOrderMax) << "mode " << r + 1 << ", n = " << meshes[i];
        }
      }
    }
  }
}

// Every mode of every mesh, the highest included. Meshes with a mode at θ = π/2 (n odd
// fixed-free, n divisible by 4 free-free: here n = 1, 3 and 4, 8, 16, 32, 64) are a hard case for
// the Holzer shape stage: at ω² = 3(c/h)² every diagonal entry of K − ω²M vanishes
// (k_e = ω²·2m_e), so an LDLᵀ without pivoting at that shift meets zero pivots.
TEST(FeConvergence, EigenAndHolzerAgreeOnEveryMesh) {
  for (Ends ends : {Ends::kFixedFree, Ends::kFreeFree}) {
    for (int n : {1, 2, 3, 4, 8, 16, 32, 64}) {
      expect_methods_agree(
          testing::model_from_json(uniform_shaft(ends, n)),
          fmt::format("{} elements, {}", n, ends == Ends::kFixedFree ? "fixed-free" : "free-free"));
    }
  }
}

// A stepped hollow shaft: section 1 L = 0.8 m, D = 120 mm, bore 60 mm; section 2 L = 1.2 m,
// D = 80 mm solid; G = 80 GPa. Series stiffness 1/k = Σ L_i/(G·I_p,i) with I_p = π(D⁴ − d⁴)/32
// (Tiwari eq. 20), computed here independently of models/shaft_geometry.
struct Section {
  double length, outer, inner;  // [m]
};
const std::vector<Section> kStepped = {{0.8, 0.12, 0.06}, {1.2, 0.08, 0.0}};

double polar(const Section& s) {
  return kPi * (std::pow(s.outer, 4) - std::pow(s.inner, 4)) / 32.0;
}

std::string stepped_shaft(double j1, double j2, int elements) {
  std::vector<std::string> sections;
  for (const Section& s : kStepped) {
    sections.push_back(
        fmt::format(R"({{"length_mm": {}, "outer_diameter_mm": {}, "inner_diameter_mm": {}}})",
                    s.length * 1e3, s.outer * 1e3, s.inner * 1e3));
  }
  const std::string fe =
      elements > 0 ? fmt::format(R"(, "distributed_inertia": true, "density": {}, "elements": {})",
                                 kDensity, elements)
                   : "";
  return fmt::format(R"({{"torsim": 1, "name": "stepped hollow shaft",
    "discs": [{{"id": "a", "inertia": {}}}, {{"id": "b", "inertia": {}}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", "shear_modulus": {}, "sections": [{}]{}}}]}})",
                     j1, j2, kShear, fmt::join(sections, ", "), fe);
}

TEST(FeConvergence, SteppedHollowShaftStiffnessAndHeavyDiscLimit) {
  double compliance = 0.0;
  double shaft_inertia = 0.0;
  for (const Section& s : kStepped) {
    compliance += s.length / (kShear * polar(s));
    shaft_inertia += kDensity * polar(s) * s.length;
  }
  const double k = 1.0 / compliance;  // 235063.983 N·m/rad
  {
    const Model lumped = testing::model_from_json(stepped_shaft(5, 8, 0));
    EXPECT_NEAR(lumped.shafts[0].stiffness / k, 1.0, kRounding);
    // The FE elements reproduce the series compliance and the shaft inertia exactly.
    const Model fe = testing::model_from_json(stepped_shaft(5, 8, 32));
    EXPECT_NEAR(fe.shafts[0].stiffness / k, 1.0, kRounding);
    ASSERT_EQ(fe.elements.size(), 32u);
    double sum_compliance = 0.0;
    double sum_inertia = 0.0;
    for (const models::Element& e : fe.elements) {
      sum_compliance += 1.0 / e.k;
      sum_inertia += 6.0 * e.m;  // element inertia ρ·I_p·l = 6m (eq. 106)
    }
    EXPECT_NEAR(sum_compliance / compliance, 1.0, kRounding);
    EXPECT_NEAR(sum_inertia / shaft_inertia, 1.0, kRounding);
    expect_methods_agree(fe, "stepped shaft, 32 elements");
  }

  // Heavy end discs J1 = 5s, J2 = 8s kg·m² (shaft inertia J_s = 0.158 kg·m²): the FE shaft
  // approaches the massless-shaft answer ω = sqrt(k(J1 + J2)/(J1 J2)) (Tiwari eq. 13). Adding
  // the shaft's mass can only lower the frequency (Rayleigh), and at first order the relative
  // drop is ½·φᵀM_sφ/φᵀM_dφ ≤ ½·J_s/min(J1, J2) (|φ| ≤ max|φ_disc| along the shaft), falling
  // as 1/s. The second-order term is O(J_s/min J) ≈ 3 % of the first at s = 1, so the ratio
  // of drops for s → 10s must lie within 10 % of 1/10 (observed 0.1015 and 0.1002).
  constexpr double kFirstOrderScaling = 0.01;  // |drop(10s)/drop(s) − 0.1| ≤ 0.01
  std::vector<double> drops;
  for (double s : {1.0, 10.0, 100.0}) {
    const double j1 = 5 * s;
    const double j2 = 8 * s;
    const double w_lumped = std::sqrt(k * (j1 + j2) / (j1 * j2));
    const Model fe = testing::model_from_json(stepped_shaft(j1, j2, 32));
    for (ModesMethod method : kBothMethods) {
      SCOPED_TRACE(fmt::format("s = {}, {}", s, name(method)));
      const ModesResult r = modes(fe, method);
      ASSERT_GE(r.modes.size(), 2u);
      EXPECT_TRUE(r.modes[0].rigid_body);
      const double drop = 1.0 - r.modes[1].omega / w_lumped;
      EXPECT_GT(drop, 0.0);
      EXPECT_LE(drop, 0.5 * shaft_inertia / std::min(j1, j2));
      if (method == ModesMethod::kEigen) drops.push_back(drop);
    }
  }
  ASSERT_EQ(drops.size(), 3u);
  EXPECT_NEAR(drops[1] / drops[0], 0.1, kFirstOrderScaling);
  EXPECT_NEAR(drops[2] / drops[1], 0.1, kFirstOrderScaling);
  EXPECT_LT(drops[2], 1e-4);  // s = 100: the lumped answer to better than 0.01 %
}

}  // namespace
}  // namespace torsim::engine
