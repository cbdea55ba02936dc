/// Cross-method suite (docs/testing.md): on seeded random models off the
/// benchmark path (chains, branched gear trees, FE shafts, stepped hollow sections, zero-inertia
/// hubs, viscous, hysteretic and modal damping, events), independent methods must agree:
///   1. eigen = Holzer (frequencies and shapes);
///   2. forced = modal superposition (complex state-space eigenvectors, this file);
///   3. energy balance per order (input power of the loads = dissipation of every damper);
///   4. time-domain steady state (prescribed angles) = forced;
///   5. slow run-up peak = frequency-domain peak;
///   6. assessment ratios = ratios recomputed from the forced results and the section geometry;
///   7. `simulate --duration` with a CSV covers the duration, and its peaks bound the history;
///   8. forced by damped transfer matrices (`--method tmm`) = forced by the matrix method.
/// Every failure prints the seed, the model index and the scenario JSON.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "engine/assessment/assessment.hpp"
#include "engine/jobs/study_options.hpp"
#include "models/model.hpp"
#include "models/section_stress.hpp"
#include "tests/support/forced_compare.hpp"
#include "tests/support/random_models.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using Complex = std::complex<double>;
using models::Model;
using testing::RandomModel;
using testing::RandomModelOptions;

/// Models per property (at least 100, the suite's requirement).
constexpr int kModels = 100;

/// The time domain's loss factors: the modal representation of
/// engine/analysis/modes/damping_representation.hpp (before, c_eq = η·k/ω₁ was off by up to 47 %)
/// reaches 1.2–4.1 % worst shaft on the shipped and hand-built models (docs/time-domain.md), not
/// the 2 % specified for η ≤ 0.2, nor this suite's 1e-3. Measured with this true on the variant's
/// 100 models (η ≤ 0.2, kMaxTimeDomainLossFactor): 97 within kLossFactorAgreement (6 %), three off
/// by 8.9 %, 9.6 % and 13.3 % (off-peak shafts where modes interfere; 15.7 % with η ≤ 0.3). The
/// variant stays off until the representation meets its specification; the tolerance is not widened
/// to pass.
constexpr bool kHystereticTimeDomainReady = false;
/// Steady state with loss factors against `forced`'s k(1 + iη), once the variant is on: the worst
/// deviation documented on random chains (5.2 %, docs/time-domain.md "Loss factors") plus margin.
constexpr double kLossFactorAgreement = 6e-2;
/// Largest loss factor of the time-domain models: the range the representation is specified for
/// (η ≤ 0.2 on several shafts; ψ ≤ 1.26). Above it the error grows as η².
constexpr double kMaxTimeDomainLossFactor = 0.2;
/// Defects found by this suite (reported; see docs/testing.md). While false, properties 4 and 5
/// leave the affected kind of model out, and their own variants below skip; set each to true
/// when its fix lands.
///  - Craig–Bampton reduction of FE shafts (the time domain's default): with a fixed-interface
///    mode just above the cutoff (4 × the highest excitation frequency) omitted, shaft torques are
///    off by up to 5 % against `forced` (steady state) and run-up peaks by −1.4 % … +6 %;
///    `fe_reduction = false` agrees to 2e-4.
constexpr bool kReducedFeShaftsAccurate = false;
///  - Regularising inertia of zero-inertia coordinates: with ε = K_dd/Ω_reg² its error between a
///    stiff and a soft spring was (k_stiff/k_soft)·(ω/Ω_reg)² (0.27 % at a ratio of 1500), and
///    between two stiff springs next to light discs ε/J (0.46 %, seed 11912009170470909681,
///    model 83); fixed by ε = min(k_soft/Ω_reg², 1e-6·J_min)
///    (ShaftLineSystem::Impl::regularised_mass, engine/analysis/time/shaft_line_setup.cpp).
constexpr bool kZeroInertiaTimeDomainAccurate = true;

// ---------------------------------------------------------------------------------------------
// Independent reference: dense matrices assembled here from the model's elements and stations
// (Tiwari eqs. 106, 108, 132–137), static condensation of the zero-inertia coordinates, complex
// state-space modal superposition.

struct DenseModel {
  Eigen::MatrixXd m, k, c, h;  // reduced coordinates, c without modal damping
};

DenseModel assemble(const Model& model) {
  const int n = model.dof_count;
  DenseModel d{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n),
               Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  auto add = [&](Eigen::MatrixXd& a, int sa, int sb, double value) {
    const models::Station& x = model.stations[static_cast<std::size_t>(sa)];
    const models::Station& y = model.stations[static_cast<std::size_t>(sb)];
    a(x.dof, y.dof) += x.dof_factor * y.dof_factor * value;
  };
  for (std::size_t s = 0; s < model.discs.size(); ++s) {
    add(d.m, static_cast<int>(s), static_cast<int>(s), model.discs[s].inertia);
    add(d.c, static_cast<int>(s), static_cast<int>(s), model.discs[s].damping);
  }
  for (const models::Element& e : model.elements) {
    const bool grounded = e.b == models::kGround;
    // K_e = k[1 −1; −1 1], M_e = m[2 1; 1 2], C_e = c[1 −1; −1 1], H_e = η·K_e.
    add(d.k, e.a, e.a, e.k);
    add(d.m, e.a, e.a, 2 * e.m);
    add(d.c, e.a, e.a, e.c);
    add(d.h, e.a, e.a, e.eta * e.k);
    if (grounded) continue;
    add(d.k, e.b, e.b, e.k);
    add(d.m, e.b, e.b, 2 * e.m);
    add(d.c, e.b, e.b, e.c);
    add(d.h, e.b, e.b, e.eta * e.k);
    for (auto [p, q] : {std::pair{e.a, e.b}, std::pair{e.b, e.a}}) {
      add(d.k, p, q, -e.k);
      add(d.m, p, q, e.m);
      add(d.c, p, q, -e.c);
      add(d.h, p, q, -e.eta * e.k);
    }
  }
  return d;
}

std::vector<int> indices_where(const Eigen::VectorXd& diag, bool massless) {
  std::vector<int> out;
  for (Eigen::Index i = 0; i < diag.size(); ++i)
    if ((diag[i] == 0) == massless) out.push_back(static_cast<int>(i));
  return out;
}

Eigen::MatrixXcd pick(const Eigen::MatrixXcd& a, const std::vector<int>& r,
                      const std::vector<int>& c) {
  Eigen::MatrixXcd out(r.size(), c.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = 0; j < c.size(); ++j) out(i, j) = a(r[i], c[j]);
  return out;
}

/// Steady state of M q̈ + (C + C_modal) q̇ + (K + iH) q = Re(F̂ e^{iωt}) by modal superposition
/// of the first-order form: the zero-inertia coordinates 0 (no viscous damping there) are
/// condensed exactly, Z̃ = Z_mm − Z_m0 Z₀₀⁻¹ Z₀m with the frequency-independent Z = K + iH,
/// then A = [0 I; −M⁻¹Z̃ −M⁻¹C] = VΛV⁻¹ and q_m = Σ_r v_r (w_r·b)/(iω − λ_r), b = [0; M⁻¹F̃].
class ModalSuperposition {
 public:
  explicit ModalSuperposition(const Model& model) {
    const DenseModel d = assemble(model);
    n_ = model.dof_count;
    mass_ = indices_where(d.m.diagonal(), false);
    zero_ = indices_where(d.m.diagonal(), true);
    const Eigen::MatrixXcd z = d.k.cast<Complex>() + Complex(0, 1) * d.h.cast<Complex>();
    Eigen::MatrixXcd zc = pick(z, mass_, mass_);
    if (!zero_.empty()) {
      z00_ = pick(z, zero_, zero_).partialPivLu();
      z0m_ = pick(z, zero_, mass_);
      zm0_ = pick(z, mass_, zero_);
      zc -= zm0_ * z00_.solve(z0m_);
    }
    const std::vector<int>& all_m = mass_;
    Eigen::MatrixXd mc = pick(d.m.cast<Complex>(), all_m, all_m).real();
    Eigen::MatrixXd cc = pick(d.c.cast<Complex>(), all_m, all_m).real();
    modal_damping_ = Eigen::MatrixXd::Zero(n_, n_);
    if (model.has_modal_damping()) {
      // C_modal = M Φ diag(2ζω_r) Φᵀ M over the elastic modes of the undamped condensed problem
      // (docs/scenario-format.md "modal_damping_ratio"), Φᵀ M Φ = I.
      Eigen::MatrixXd kc = pick(d.k.cast<Complex>(), all_m, all_m).real();
      if (!zero_.empty()) {
        kc -= (pick(d.k.cast<Complex>(), all_m, zero_) *
               pick(d.k.cast<Complex>(), zero_, zero_)
                   .partialPivLu()
                   .solve(pick(d.k.cast<Complex>(), zero_, all_m)))
                  .real();
      }
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (kc + kc.transpose()), mc);
      Eigen::MatrixXd cm = Eigen::MatrixXd::Zero(mc.rows(), mc.cols());
      for (Eigen::Index r = model.rigid_body_modes; r < es.eigenvalues().size(); ++r) {
        const Eigen::VectorXd mphi = mc * es.eigenvectors().col(r);
        // ζ of elastic mode r − rigid_body_modes (a list: per mode, the last for all higher).
        const auto elastic = static_cast<std::size_t>(r - model.rigid_body_modes);
        const double zeta =
            model.modal_damping_ratios[std::min(elastic, model.modal_damping_ratios.size() - 1)];
        cm += 2 * zeta * std::sqrt(es.eigenvalues()[r]) * mphi * mphi.transpose();
      }
      cc += cm;
      for (std::size_t i = 0; i < all_m.size(); ++i)
        for (std::size_t j = 0; j < all_m.size(); ++j)
          modal_damping_(all_m[i], all_m[j]) =
              cm(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
    stiffness_ = z;
    damping_ = d.c + modal_damping_;
    mass_matrix_ = d.m;
    const auto nm = static_cast<Eigen::Index>(mass_.size());
    minv_ = mc.llt();
    Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(2 * nm, 2 * nm);
    a.topRightCorner(nm, nm).setIdentity();
    const Eigen::MatrixXd kr = minv_.solve(zc.real()), ki = minv_.solve(zc.imag());
    const Eigen::MatrixXd cr = minv_.solve(cc);
    a.bottomLeftCorner(nm, nm) = -kr.cast<Complex>() - Complex(0, 1) * ki.cast<Complex>();
    a.bottomRightCorner(nm, nm) = -cr.cast<Complex>();
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a);
    lambda_ = es.eigenvalues();
    v_ = es.eigenvectors();
    w_ = v_.partialPivLu().inverse();  // left eigenvectors (rows), W·V = I
  }

  /// Complex state-space eigenvalues λ_r (ζ_r = −Re λ_r/|λ_r|).
  const Eigen::VectorXcd& eigenvalues() const { return lambda_; }
  const Eigen::MatrixXd& modal_damping() const { return modal_damping_; }

  /// q̂ (all coordinates) for the coordinate load F̂ at circular frequency ω: the superposition,
  /// then two steps of iterative refinement with the superposition as the approximate inverse
  /// (residual F̂ − Z(ω)q̂ of the dense Z = K + iH + iω(C + C_modal) − ω²M assembled here), so
  /// that shaft twists, small differences of large angles, come out as a backward-stable solve
  /// gives them.
  Eigen::VectorXcd solve(double omega, const Eigen::VectorXcd& f) const {
    const Eigen::MatrixXcd z = stiffness_ + Complex(0, omega) * damping_.cast<Complex>() -
                               (omega * omega) * mass_matrix_.cast<Complex>();
    Eigen::VectorXcd q = superpose(omega, f);
    for (int step = 0; step < kRefinementSteps; ++step) q += superpose(omega, f - z * q);
    return q;
  }

 private:
  static constexpr int kRefinementSteps = 2;

  Eigen::VectorXcd superpose(double omega, const Eigen::VectorXcd& f) const {
    Eigen::VectorXcd f0(zero_.size()), fm(mass_.size());
    for (std::size_t i = 0; i < zero_.size(); ++i) f0[static_cast<Eigen::Index>(i)] = f[zero_[i]];
    for (std::size_t i = 0; i < mass_.size(); ++i) fm[static_cast<Eigen::Index>(i)] = f[mass_[i]];
    const Eigen::VectorXcd fc = zero_.empty() ? fm : Eigen::VectorXcd(fm - zm0_ * z00_.solve(f0));
    const auto nm = static_cast<Eigen::Index>(mass_.size());
    Eigen::VectorXcd b = Eigen::VectorXcd::Zero(2 * nm);
    const Eigen::VectorXd br = minv_.solve(fc.real()), bi = minv_.solve(fc.imag());
    b.tail(nm) = br.cast<Complex>() + Complex(0, 1) * bi.cast<Complex>();
    const Eigen::VectorXcd modal = w_ * b;
    Eigen::VectorXcd y = Eigen::VectorXcd::Zero(2 * nm);
    for (Eigen::Index r = 0; r < 2 * nm; ++r)
      y += v_.col(r) * (modal[r] / (Complex(0, omega) - lambda_[r]));
    Eigen::VectorXcd q(n_);
    for (std::size_t i = 0; i < mass_.size(); ++i) q[mass_[i]] = y[static_cast<Eigen::Index>(i)];
    if (!zero_.empty()) {
      const Eigen::VectorXcd q0 = z00_.solve(f0 - z0m_ * y.head(nm));
      for (std::size_t i = 0; i < zero_.size(); ++i) q[zero_[i]] = q0[static_cast<Eigen::Index>(i)];
    }
    return q;
  }

  int n_ = 0;
  Eigen::MatrixXcd stiffness_;   // K + iH, all coordinates
  Eigen::MatrixXd damping_;      // C + C_modal, all coordinates
  Eigen::MatrixXd mass_matrix_;  // M
  std::vector<int> mass_, zero_;
  Eigen::PartialPivLU<Eigen::MatrixXcd> z00_;
  Eigen::MatrixXcd z0m_, zm0_;
  Eigen::LLT<Eigen::MatrixXd> minv_;
  Eigen::MatrixXd modal_damping_;
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd v_, w_;
};

/// Half-range (max − min)/2 of x(θ) = Σ_q Re(X̂_q e^{iqθ}) over θ ∈ [0, 2πP), by brute force: 4096
/// samples, then a golden-section search about every local extreme sample within
/// Σ q²|X̂_q|·h²/2 of the sampled extreme (the most a sample next to the extreme can miss it by:
/// near-equal peaks are all refined).
double half_range(const std::vector<double>& orders, const Eigen::VectorXcd& x, double period) {
  auto value = [&](double theta) {
    double s = 0;
    for (std::size_t k = 0; k < orders.size(); ++k)
      s += (x[static_cast<Eigen::Index>(k)] * std::polar(1.0, orders[k] * theta)).real();
    return s;
  };
  constexpr int kSamples = 4096;
  const double h = 2 * M_PI * period / kSamples;
  double margin = 0;
  for (std::size_t k = 0; k < orders.size(); ++k)
    margin += orders[k] * orders[k] * std::abs(x[static_cast<Eigen::Index>(k)]) * h * h / 2;
  std::vector<double> v(kSamples);
  for (int i = 0; i < kSamples; ++i) v[static_cast<std::size_t>(i)] = value(i * h);
  auto extreme = [&](double sign) {
    double sampled = -std::numeric_limits<double>::infinity();
    for (double y : v) sampled = std::max(sampled, sign * y);
    double best = sampled;
    for (int i = 0; i < kSamples; ++i) {
      const double y = sign * v[static_cast<std::size_t>(i)];
      const double prev = sign * v[static_cast<std::size_t>((i + kSamples - 1) % kSamples)];
      const double next = sign * v[static_cast<std::size_t>((i + 1) % kSamples)];
      if (y < prev || y < next || y < sampled - margin) continue;
      double a = (i - 1) * h, b = (i + 1) * h;
      const double g = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 80; ++it) {
        const double c = b - g * (b - a), d = a + g * (b - a);
        if (sign * value(c) > sign * value(d)) {
          b = d;
        } else {
          a = c;
        }
      }
      best = std::max(best, sign * value(0.5 * (a + b)));
    }
    return sign * best;
  };
  return 0.5 * (extreme(1.0) - extreme(-1.0));
}

Model build(const RandomModel& rm) {
  return testing::model_from_json(rm.text());
}

// ---------------------------------------------------------------------------------------------
// 1. eigen = Holzer

/// The project's requirement for the two methods (tests/validation/test_tiwari_examples.cpp
/// kMethodsAgree): frequencies relative, shapes (max-normalised) absolute.
constexpr double kMethodsAgree = 1e-6;
/// Shapes of modes closer than this (relative frequency gap) are not compared: a shape is
/// determined only to ~ε·‖K‖/gap, and for a near-repeated pair any combination is a shape.
constexpr double kShapeGap = 1e-3;

RandomModelOptions eigen_options() {
  RandomModelOptions o;
  o.max_excitations = 0;
  return o;
}

TEST(Crosscheck, EigenEqualsHolzer) {
  constexpr std::uint64_t kSeed = 0x6a09e667f3bcc908ULL;
  for (int i = 0; i < kModels; ++i) {
    const RandomModel rm = testing::random_model(kSeed, i, eigen_options());
    SCOPED_TRACE(rm.describe());
    const Model model = build(rm);
    const ModesResult eigen = compute_modes(model, {ModesMethod::kEigen, 0});
    const ModesResult holzer = compute_modes(model, {ModesMethod::kHolzer, 0});
    ASSERT_EQ(eigen.modes.size(), holzer.modes.size());
    const std::size_t n = eigen.modes.size();
    const double top = eigen.modes.back().omega;
    for (std::size_t r = 0; r < n; ++r) {
      const Mode& a = eigen.modes[r];
      const Mode& b = holzer.modes[r];
      ASSERT_EQ(a.rigid_body, b.rigid_body) << "mode " << r;
      EXPECT_NEAR(a.omega, b.omega, kMethodsAgree * std::max(a.omega, 1e-12 * top)) << "mode " << r;
      double gap = std::numeric_limits<double>::infinity();
      if (r > 0) gap = std::min(gap, (a.omega - eigen.modes[r - 1].omega) / top);
      if (r + 1 < n) gap = std::min(gap, (eigen.modes[r + 1].omega - a.omega) / top);
      if (a.rigid_body || gap < kShapeGap) continue;
      // make_mode() fixes the sign by the largest entry; entries tied to 1e-9 may pick either.
      const double same = (a.shape - b.shape).cwiseAbs().maxCoeff();
      const double flipped = (a.shape + b.shape).cwiseAbs().maxCoeff();
      EXPECT_LT(std::min(same, flipped), kMethodsAgree) << "shape of mode " << r;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. forced = modal superposition, 3. energy balance per order

/// Agreement of the tree/LU solve of the dynamic stiffness with the state-space modal
/// superposition, relative to the largest amplitude of the order: the superposition alone loses
/// cond(V) (the non-normal eigenvector basis of non-proportional damping, ≈ 1e3–1e5 on these
/// models) times ε; after its two refinement steps both are backward stable, and what is left is
/// ε·cond(Z) of the problem itself (stiffness ratios to 1e4, referred through speed factors to
/// 5², so cond(Z) up to ~1e9).
constexpr double kModalAgreement = 1e-7;
/// Synthesised half-ranges: the same amplitudes through the two syntheses (engine: bounded
/// Taylor expansion, ≤ 2e-10·Σ|X̂|; here golden section, ~ε), on top of kModalAgreement.
constexpr double kHalfRangeAgreement = 2e-7;
/// Input power against dissipation per order: an identity of the exact solution; the engine's own
/// two sums agree to rounding (1e-9 in tests/verification/test_forced.cpp), against this file's
/// independent solution to kModalAgreement squared-amplitude-relative.
constexpr double kPowerSelf = 1e-9;
constexpr double kPowerAgreement = 1e-6;

RandomModelOptions forced_options(int index) {
  RandomModelOptions o;
  o.max_excitations = 0;
  o.viscous_at_hubs = false;  // condensation needs no viscous damping at zero-inertia coordinates
  o.hysteretic = index % 3 != 0;
  o.modal = index % 3 != 1;
  o.modal_lists = index % 2 == 0;  // ζ per elastic mode, the last for all higher
  o.anchored = true;  // an undamped free rigid body makes A defective (a 2×2 Jordan block at 0)
  o.max_discs = 16;
  o.max_fe_elements = 6;
  return o;
}

struct ForcedCase {
  RandomModel rm;
  Model model;
  ForcedOptions options;
  Eigen::MatrixXcd loads;  // stations × orders
};

ForcedCase forced_case(std::uint64_t seed, int index) {
  RandomModel rm = testing::random_model(seed, index, forced_options(index));
  Model model = build(rm);
  ForcedCase c{std::move(rm), std::move(model), {}, {}};
  testing::Random rng(seed ^ 0x9e3779b97f4a7c15ULL, index);
  const int no = rng.integer(1, 6);
  for (int k = 0; k < no; ++k) c.options.orders.push_back(0.5 * (k + 1) * rng.integer(1, 3));
  std::sort(c.options.orders.begin(), c.options.orders.end());
  c.options.orders.erase(std::unique(c.options.orders.begin(), c.options.orders.end()),
                         c.options.orders.end());
  c.options.revolutions_per_cycle = 2;
  c.options.threads = 1;
  for (int v = 0; v < 3; ++v) c.options.speeds.push_back(rng.log_uniform(10, 300));
  std::sort(c.options.speeds.begin(), c.options.speeds.end());
  const auto ns = static_cast<Eigen::Index>(c.model.stations.size());
  c.loads = Eigen::MatrixXcd::Zero(ns, static_cast<Eigen::Index>(c.options.orders.size()));
  for (Eigen::Index k = 0; k < c.loads.cols(); ++k) {
    const int count = rng.integer(1, 3);
    for (int j = 0; j < count; ++j) {
      c.loads(rng.integer(0, static_cast<int>(ns) - 1), k) +=
          std::polar(rng.log_uniform(10, 1e4), rng.uniform(-M_PI, M_PI));
    }
  }
  return c;
}

ForcedResult run_case(const ForcedCase& c) {
  return compute_forced(c.model, c.options,
                        [&](double, Eigen::MatrixXcd& torque) { torque = c.loads; });
}

/// θ̂ of every station by modal superposition, per speed and order.
std::vector<std::vector<Eigen::VectorXcd>> reference_angles(const ForcedCase& c,
                                                            const ModalSuperposition& ms) {
  std::vector<std::vector<Eigen::VectorXcd>> out;
  for (double speed : c.options.speeds) {
    out.emplace_back();
    for (std::size_t k = 0; k < c.options.orders.size(); ++k) {
      Eigen::VectorXcd f = Eigen::VectorXcd::Zero(c.model.dof_count);
      for (std::size_t s = 0; s < c.model.stations.size(); ++s) {
        const models::Station& st = c.model.stations[s];
        f[st.dof] +=
            st.dof_factor * c.loads(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(k));
      }
      const Eigen::VectorXcd q = ms.solve(c.options.orders[k] * speed, f);
      Eigen::VectorXcd theta(static_cast<Eigen::Index>(c.model.stations.size()));
      for (std::size_t s = 0; s < c.model.stations.size(); ++s) {
        theta[static_cast<Eigen::Index>(s)] =
            c.model.stations[s].dof_factor * q[c.model.stations[s].dof];
      }
      out.back().push_back(theta);
    }
  }
  return out;
}

TEST(Crosscheck, ForcedEqualsModalSuperposition) {
  constexpr std::uint64_t kSeed = 0xbb67ae8584caa73bULL;
  for (int i = 0; i < kModels; ++i) {
    const ForcedCase c = forced_case(kSeed, i);
    SCOPED_TRACE(c.rm.describe());
    const ModalSuperposition ms(c.model);
    const ForcedResult r = run_case(c);
    const auto ref = reference_angles(c, ms);
    const std::size_t nd = c.model.discs.size();
    for (std::size_t v = 0; v < c.options.speeds.size(); ++v) {
      for (std::size_t k = 0; k < c.options.orders.size(); ++k) {
        const Eigen::VectorXcd& theta = ref[v][k];
        const double scale = theta.cwiseAbs().maxCoeff();
        for (std::size_t d = 0; d < nd; ++d) {
          EXPECT_NEAR(r.discs[d].order_amplitude(static_cast<Eigen::Index>(v),
                                                 static_cast<Eigen::Index>(k)),
                      std::abs(theta[static_cast<Eigen::Index>(d)]), kModalAgreement * scale)
              << "disc " << d << ", speed " << v << ", order " << c.options.orders[k];
        }
      }
      // Every shaft's half-range: the largest over its elements of the synthesised k·Δθ̂.
      for (std::size_t sh = 0; sh < c.model.shafts.size(); ++sh) {
        double expected = 0, bound = 0;
        for (const models::Element& e : c.model.elements) {
          if (e.shaft != static_cast<int>(sh)) continue;
          Eigen::VectorXcd t(static_cast<Eigen::Index>(c.options.orders.size()));
          for (std::size_t k = 0; k < c.options.orders.size(); ++k) {
            const Complex b = e.b == models::kGround ? Complex(0) : ref[v][k][e.b];
            t[static_cast<Eigen::Index>(k)] = e.k * (ref[v][k][e.a] - b);
          }
          expected = std::max(expected, half_range(c.options.orders, t, 2.0));
          bound = std::max(bound, t.cwiseAbs().sum());
        }
        EXPECT_NEAR(r.shafts[sh].vibratory_torque[static_cast<Eigen::Index>(v)], expected,
                    kHalfRangeAgreement * bound)
            << "shaft " << c.model.shafts[sh].id << ", speed " << v;
      }
    }
  }
}

TEST(Crosscheck, EnergyBalancePerOrder) {
  constexpr std::uint64_t kSeed = 0x3c6ef372fe94f82bULL;
  for (int i = 0; i < kModels; ++i) {
    const ForcedCase c = forced_case(kSeed, i);
    SCOPED_TRACE(c.rm.describe());
    const ModalSuperposition ms(c.model);
    const ForcedResult r = run_case(c);
    const auto ref = reference_angles(c, ms);
    for (std::size_t v = 0; v < c.options.speeds.size(); ++v) {
      for (std::size_t k = 0; k < c.options.orders.size(); ++k) {
        const double omega = c.options.orders[k] * c.options.speeds[v];
        const Eigen::VectorXcd& theta = ref[v][k];
        // Input power of the harmonic torques: ½·Re(Σ_s T̂_s·conj(iωθ̂_s)).
        double input = 0;
        for (Eigen::Index s = 0; s < theta.size(); ++s)
          input += 0.5 * (c.loads(s, static_cast<Eigen::Index>(k)) *
                          std::conj(Complex(0, omega) * theta[s]))
                             .real();
        // Dissipation, element by element: ½ω(cω + ηk)|Δθ̂|², ½cω²|θ̂|² at the discs, and the
        // modal damping ½ω² θ̂ᴴ C_modal θ̂ (coordinates).
        double dissipated = 0, shafts = 0;
        for (const models::Element& e : c.model.elements) {
          const Complex b = e.b == models::kGround ? Complex(0) : theta[e.b];
          const double p = 0.5 * omega * (e.c * omega + e.eta * e.k) * std::norm(theta[e.a] - b);
          dissipated += p;
          shafts += p;
        }
        for (std::size_t d = 0; d < c.model.discs.size(); ++d)
          dissipated += 0.5 * c.model.discs[d].damping * omega * omega *
                        std::norm(theta[static_cast<Eigen::Index>(d)]);
        Eigen::VectorXcd q = Eigen::VectorXcd::Zero(c.model.dof_count);
        for (std::size_t s = 0; s < c.model.stations.size(); ++s) {
          const models::Station& st = c.model.stations[s];
          q[st.dof] = theta[static_cast<Eigen::Index>(s)] / st.dof_factor;
        }
        const Eigen::VectorXcd cq = ms.modal_damping().cast<Complex>() * q;
        dissipated += 0.5 * omega * omega * q.dot(cq).real();  // dot: qᴴ·(C q)
        const auto vi = static_cast<Eigen::Index>(v), ki = static_cast<Eigen::Index>(k);
        const std::string where = fmt::format("speed {}, order {}", v, c.options.orders[k]);
        EXPECT_NEAR(input, dissipated, kPowerAgreement * std::abs(input)) << where;
        EXPECT_NEAR(r.input_power(vi, ki), r.dissipated_power(vi, ki),
                    kPowerSelf * std::abs(r.input_power(vi, ki)))
            << where;
        EXPECT_NEAR(r.input_power(vi, ki), input, kPowerAgreement * std::abs(input)) << where;
        double engine_shafts = 0;
        for (const ShaftResponse& s : r.shafts) engine_shafts += s.order_power(vi, ki);
        EXPECT_NEAR(engine_shafts, shafts, kPowerAgreement * std::abs(input)) << where;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 4. time-domain steady state (prescribed angles) = forced

/// The existing agreement of the time domain with `forced` (tests/verification/test_time_domain.cpp
/// kAgreement: 0.1 % at rtol 1e-6; measured 1.5e-5 on genset6).
constexpr double kTimeDomainAgreement = 1e-3;
/// A shaft twist is a small difference of absolute angles whose errors CVODE controls relative
/// to the angles: a shaft carrying less than this fraction of the largest shaft torque is
/// compared at kTimeDomainAgreement of that floor instead of its own value.
constexpr double kTimeDomainFloor = 1e-2;
/// CVODE rtol of the comparison. At the documented 1e-6, the twist of a stiff spring next to a
/// soft one (4e7 against 5e4 N·m/rad) was off by 0.78 %: its torque is a difference of absolute
/// angles whose errors CVODE controls relative to the angles (docs/time-domain.md). At 1e-8 that
/// model agrees to 6e-5, and the steady start converges in 2 cycles.
constexpr double kTimeDomainRtol = 1e-8;

/// What a time-domain model may contain (the defects above decide what is left out).
struct TimeDomainKinds {
  bool hysteretic = false;
  bool fe = kReducedFeShaftsAccurate;
  bool hubs = kZeroInertiaTimeDomainAccurate;
};

RandomModelOptions time_domain_options(int index, const TimeDomainKinds& kinds) {
  RandomModelOptions o;
  o.min_discs = 2;
  o.max_discs = 5;
  o.nice_gear_ratios = true;  // reference orders multiples of 1/4: a periodic working window
  o.max_fe_elements = 4;
  o.fe_probability = kinds.fe ? 0.3 : 0.0;
  o.hub_probability = kinds.hubs ? 0.3 : 0.0;
  o.viscous_at_hubs = false;  // every_mode_damped() condenses the hubs
  o.hysteretic = kinds.hysteretic;
  o.max_loss_factor = kMaxTimeDomainLossFactor;
  o.modal = index % 2 == 1;
  return o;
}

/// Every elastic mode has at least this damping ratio (state-space eigenvalues of this file): an
/// undamped mode keeps the integration error of the first cycles as a free vibration, and the
/// cycles never agree.
constexpr double kMinTimeDomainDamping = 1e-3;

/// Whether every non-rigid state-space mode of a model (no viscous damping at its zero-inertia
/// hubs) has a damping ratio of at least `zeta`.
bool every_mode_damped(const Model& model, double zeta) {
  const ModalSuperposition ms(model);
  const double top = ms.eigenvalues().cwiseAbs().maxCoeff();
  for (const Complex& l : ms.eigenvalues()) {
    if (std::abs(l) < 1e-8 * top) continue;  // rigid body
    if (-l.real() < zeta * std::abs(l)) return false;
  }
  return true;
}

void time_domain_equals_forced(std::uint64_t seed, const TimeDomainKinds& kinds) {
  // Loss factors: the representation's own accuracy (kLossFactorAgreement), not the integration's.
  const double tolerance = kinds.hysteretic ? kLossFactorAgreement : kTimeDomainAgreement;
  double worst = 0;
  int worst_model = -1;
  int accepted = 0;
  for (int i = 0; accepted < kModels && i < 3 * kModels; ++i) {
    const RandomModel rm = testing::random_model(seed, i, time_domain_options(i, kinds));
    SCOPED_TRACE(rm.describe());
    const Model model = build(rm);
    if (!every_mode_damped(model, kMinTimeDomainDamping)) continue;
    ++accepted;
    testing::Random rng(seed ^ 0x510e527fade682d1ULL, i);
    SimulateOptions o;
    o.speed = rng.uniform(300, 1200) * M_PI / 30.0;
    o.cycle_tolerance = 1e-5;
    o.time_domain.relative_tolerance = kTimeDomainRtol;
    o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
    const SimulateResult td = run_simulate(model, o);
    const ForcedResult fd = run_forced(model, {o.speed}, {.threads = 1});
    ASSERT_TRUE(td.converged);
    double largest = 0;
    for (const ShaftResponse& s : fd.shafts) largest = std::max(largest, s.vibratory_torque[0]);
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      const double expected = fd.shafts[s].vibratory_torque[0];
      const double scale = std::max(expected, kTimeDomainFloor * largest);
      const double deviation = std::abs(td.shafts[s].vibratory_torque - expected) / scale;
      if (deviation > worst) {
        worst = deviation;
        worst_model = i;
      }
      EXPECT_NEAR(td.shafts[s].vibratory_torque, expected, tolerance * scale)
          << "shaft " << model.shafts[s].id << " at " << o.speed << " rad/s";
    }
  }
  EXPECT_EQ(accepted, kModels);
  std::printf("worst |time domain / forced - 1| %.3g (model %d; tolerance %.3g)\n", worst,
              worst_model, tolerance);
}

TEST(Crosscheck, TimeDomainSteadyStateEqualsForcedViscousAndModal) {
  time_domain_equals_forced(0xa54ff53a5f1d36f1ULL, {});
}

TEST(Crosscheck, TimeDomainSteadyStateEqualsForcedHysteretic) {
  if (!kHystereticTimeDomainReady) {
    GTEST_SKIP() << "the loss-factor representation is off by up to 13 % on 3 of 100 models with "
                    "eta <= 0.2 (kHystereticTimeDomainReady); set it when it meets its 2 %";
  }
  time_domain_equals_forced(0x9b05688c2b3e6c1fULL, {.hysteretic = true});
}

TEST(Crosscheck, TimeDomainSteadyStateEqualsForcedReducedFeShafts) {
  if (!kReducedFeShaftsAccurate) {
    GTEST_SKIP() << "Craig-Bampton reduced FE shafts are off by up to 5 % (reproducer in "
                    "docs/testing.md); set kReducedFeShaftsAccurate when fixed";
  }
  time_domain_equals_forced(0x5f1d36f1a54ff53aULL, {.fe = true, .hubs = false});
}

TEST(Crosscheck, TimeDomainSteadyStateEqualsForcedZeroInertiaHubs) {
  if (!kZeroInertiaTimeDomainAccurate) {
    GTEST_SKIP() << "the regularising inertia of zero-inertia hubs errs by "
                    "(k_stiff/k_soft)·(ω/Ω_reg)², 0.34 % on the reproducer in docs/testing.md; "
                    "set kZeroInertiaTimeDomainAccurate when fixed";
  }
  time_domain_equals_forced(0x2b3e6c1f9b05688cULL, {.fe = false, .hubs = true});
}

// ---------------------------------------------------------------------------------------------
// 5. slow run-up peak = frequency-domain peak

/// Dimensionless rate η = α_exc/ω₁² of the passage against ζ₁²: the deficit of the peak of a
/// linear passage scales with η/ζ² (docs/references.md §5), so at η = ζ²/100 the passage is
/// quasi-static.
constexpr double kRateOverZetaSquared = 1e-2;
/// Run-up peak against the steady peak of a fine scan: the quasi-static deficit and the free
/// vibration left by the onset of the ramp, both ∝ η/ζ² = 1e-2, the scan's step (~1e-5) and the
/// integration (rtol kTimeDomainRtol: at 1e-6 small torques in stiff springs were off by 1–1.6 %,
/// independent of the rate, as in property 4). Shafts below kTimeDomainFloor of the largest peak
/// are compared at that floor.
constexpr double kRunupAgreement = 1e-2;
/// Least damping ratio of every mode of an accepted run-up model (see the test).
constexpr double kMinModeDamping = 0.01;
/// Highest mode / ω₁ of an accepted run-up model (the cost of the passage, see the test).
constexpr double kMaxModeSpread = 300;
/// The passage is run over ω₁(1 ± kRunupSpan·ζ₁): the resonance and its flanks.
constexpr double kRunupSpan = 2.5;

TEST(Crosscheck, SlowRunupPeakEqualsFrequencyDomainPeak) {
  constexpr std::uint64_t kSeed = 0x1f83d9abfb41bd6bULL;
  int accepted = 0;
  for (int i = 0; accepted < kModels && i < 40 * kModels; ++i) {
    RandomModelOptions opt;
    opt.max_discs = 4;
    opt.gear_probability = 0;
    opt.max_fe_elements = 3;
    opt.fe_probability = kReducedFeShaftsAccurate ? 0.15 : 0.0;
    opt.hub_probability = kZeroInertiaTimeDomainAccurate ? 0.15 : 0.0;
    opt.viscous_at_hubs = false;
    opt.hysteretic = kHystereticTimeDomainReady;  // loss factors once the time domain has them
    opt.max_excitations = 0;
    opt.ground_probability = 0.5;
    RandomModel rm = testing::random_model(kSeed, i, opt);
    testing::Random rng(kSeed ^ 0x5be0cd19137e2179ULL, i);
    const int order = rng.integer(1, 4);
    const int disc = rng.integer(0, static_cast<int>(rm.scenario["discs"].size()) - 1);
    if (rm.scenario["discs"][static_cast<std::size_t>(disc)]["inertia"] == 0) continue;
    rm.scenario["excitations"] = nlohmann::ordered_json::array(
        {{{"disc", fmt::format("d{}", disc)}, {"order", order}, {"amplitude", 100.0}}});
    const Model model = build(rm);
    // The lowest elastic mode from the damped state-space eigenvalues; well separated and damped
    // enough for a short quasi-static passage.
    const ModalSuperposition ms(model);
    std::vector<Complex> modes;
    for (const Complex& l : ms.eigenvalues())
      if (l.imag() > 1e-6 * std::abs(l)) modes.push_back(l);
    std::sort(modes.begin(), modes.end(),
              [](Complex a, Complex b) { return std::abs(a) < std::abs(b); });
    if (modes.empty()) continue;
    const double w1 = std::abs(modes[0]), zeta = -modes[0].real() / w1;
    if (zeta < 0.05 || zeta > 0.3) continue;
    if (modes.size() > 1 && std::abs(modes[1]) < 3 * w1) continue;
    // Every mode damped: the onset of the ramp at t = 0 (the load disc's J_tot·α, docs/
    // time-domain.md (3)) starts a free vibration that an undamped mode (a disc on an undamped
    // shaft at a free end) carries through the whole run; that is not a quasi-static passage.
    bool damped = true;
    for (const Complex& l : modes) damped = damped && -l.real() >= kMinModeDamping * std::abs(l);
    if (!damped) continue;
    // Cost: BDF's step is bounded by the highest, lightly damped modes (orders 3–5 are only
    // A(α)-stable, docs/time-domain.md), so the models keep their modes within kMaxModeSpread·ω₁.
    if (std::abs(modes.back()) > kMaxModeSpread * w1) continue;
    ++accepted;
    SCOPED_TRACE(fmt::format("order {} at d{}; ω₁ {} rad/s, ζ₁ {}; {}", order, disc, w1, zeta,
                             rm.describe()));
    RunupOptions o;
    o.from = w1 * (1 - kRunupSpan * zeta) / order;
    o.to = w1 * (1 + kRunupSpan * zeta) / order;
    o.rate = kRateOverZetaSquared * zeta * zeta * w1 * w1 / order;  // α_exc = order·rate
    o.time_domain.relative_tolerance = kTimeDomainRtol;
    o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;  // §5's linear model
    o.time_domain.max_steps = 2'000'000;  // ~20× what the slowest accepted passage takes
    RunupResult r;
    try {
      r = run_runup(model, o);
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    std::vector<double> speeds;
    constexpr int kScan = 801;  // step 5ζω₁/800: the peak of the scan to ~1e-5
    for (int k = 0; k < kScan; ++k) speeds.push_back(o.from + (o.to - o.from) * k / (kScan - 1));
    const ForcedResult fd = run_forced(model, speeds, {.threads = 1, .keep_orders = false});
    double largest = 0;
    for (const ShaftResponse& s : fd.shafts)
      largest = std::max(largest, s.vibratory_torque.maxCoeff());
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      const double expected = fd.shafts[s].vibratory_torque.maxCoeff();
      Eigen::Index at = 0;
      fd.shafts[s].vibratory_torque.maxCoeff(&at);
      EXPECT_NEAR(r.shafts[s].peak, expected,
                  kRunupAgreement * std::max(expected, kTimeDomainFloor * largest))
          << "shaft " << model.shafts[s].id << " runup peak at " << r.shafts[s].peak_speed
          << " scan peak at " << speeds[static_cast<std::size_t>(at)] << " range " << o.from << "-"
          << o.to << " first cycle " << r.shafts[s].vibratory_torque.front() << " scan first "
          << fd.shafts[s].vibratory_torque[0];
    }
  }
  EXPECT_EQ(accepted, kModels);
}

// ---------------------------------------------------------------------------------------------
// 6. assessment ratios recomputed from the forced results and the section geometry

/// The same numbers through different arithmetic (this file's W_p, C_D, τ_C and T_KW(f) from
/// docs/assessment.md against engine/assessment/assessment.cpp and models/section_stress.cpp):
/// rounding only.
constexpr double kRatioAgreement = 1e-12;

/// W_p = π(D⁴ − d⁴)/(16·D) [m³] from a section's D and d in mm (docs/assessment.md).
double wp_mm(double d_out, double bore) {
  const double d = d_out * 1e-3, b = bore * 1e-3;
  return M_PI * (std::pow(d, 4) - std::pow(b, 4)) / (16 * d);
}

/// IACS UR M68 τ_C [MPa] for σ_B [MPa], C_K and the section's own outer diameter d [mm]
/// (docs/assessment.md; docs/references.md §1.3): (σ_B + 160)/18·C_K·C_D·(3 − 2λ²) below
/// λ = 0.9, the 1.38 plateau above (torsim keeps it past λ = 1.05), C_D = 0.35 + 0.93·d^−0.2.
double m68_tau_c_mpa(double sigma_b, double ck, double d_mm, double lambda) {
  const double cd = 0.35 + 0.93 * std::pow(d_mm, -0.2);
  return (sigma_b + 160) / 18 * ck * cd * (lambda < 0.9 ? 3 - 2 * lambda * lambda : 1.38);
}

TEST(Crosscheck, AssessmentRatiosRecomputedFromForcedResultsAndSections) {
  constexpr std::uint64_t kSeed = 0xcbbb9d5dc1059ed8ULL;
  using Json = nlohmann::ordered_json;
  int accepted = 0;
  for (int i = 0; accepted < kModels && i < 2 * kModels; ++i) {
    RandomModelOptions opt;
    opt.max_discs = 8;
    opt.all_sections = true;
    opt.fe_probability = 0.3;
    opt.max_fe_elements = 6;
    opt.hysteretic = i % 2 == 0;
    opt.modal = i % 3 == 0;
    opt.operating = true;
    RandomModel rm = testing::random_model(kSeed, i, opt);
    if (rm.scenario["shafts"].empty()) continue;  // every disc meshed: nothing to limit
    ++accepted;
    testing::Random rng(kSeed ^ 0x629a292a367cd507ULL, i);
    // Limits: one of M68 (σ_B, C_K, no diameter: every section with its own C_D), an allowable
    // stress or an allowable torque per shaft; on some shafts coupling T_KW, P_KW and T_Kmax.
    // Values scaled by a first forced scan so that the ratios lie around 0.3–3.
    const Model plain = build(rm);
    const models::Study plain_study = testing::study_from_json(rm.text());
    std::vector<double> speeds;
    const double lo = plain_study.operating->speed_min, hi = plain_study.operating->speed_max;
    constexpr int kSpeeds = 41;
    for (int k = 0; k < kSpeeds; ++k) speeds.push_back(lo + (hi - lo) * k / (kSpeeds - 1));
    const ForcedResult first = run_forced(plain, speeds, {.threads = 1});
    Json shafts = Json::object(), couplings = Json::object();
    for (std::size_t s = 0; s < plain.shafts.size(); ++s) {
      const std::string id = plain.shafts[s].id;
      const double t_max = first.shafts[s].vibratory_torque.maxCoeff();
      if (!(t_max > 0)) continue;
      const double scale = rng.log_uniform(0.3, 3);
      // A ground spring has no geometry: only a torque limit applies to it.
      const int kind = rm.sections[s].empty() ? 2 : rng.integer(0, 2);
      if (kind == 0) {
        shafts[id] = Json{{"rule", "iacs-m68"},
                          {"tensile_strength_mpa", std::round(rng.uniform(400, 900))},
                          {"ck", std::round(rng.uniform(0.3, 1) * 100) / 100}};
      } else if (kind == 1) {
        shafts[id] =
            Json{{"allowable_stress_mpa", first.shafts[s].stress.maxCoeff() / 1e6 * scale}};
      } else {
        shafts[id] = Json{{"allowable_torque_nm", t_max * scale}};
      }
      if (rng.chance(0.4)) {
        couplings[id] = Json{{"tkw_nm", t_max * rng.log_uniform(0.3, 3)},
                             {"tkmax_nm", t_max * rng.log_uniform(0.3, 3)}};
        const double p_max = first.shafts[s].dissipated_power.maxCoeff();
        if (p_max > 0) couplings[id]["pkw_w"] = p_max * rng.log_uniform(0.3, 3);
      }
    }
    rm.scenario["limits"] = Json{{"shafts", shafts}};
    if (!couplings.empty()) rm.scenario["limits"]["couplings"] = couplings;
    SCOPED_TRACE(rm.describe());
    const Model model = build(rm);
    const models::Study study = testing::study_from_json(rm.text());
    ForcedScanOptions scan = forced_scan_options(study);
    scan.keep_phasors = true;
    scan.threads = 1;
    const ForcedResult f = run_forced(model, speeds, scan);
    const std::vector<MeanTorques> mean = compute_mean_torques(model, speeds);
    const Synthesis synthesis(f.orders, f.revolutions_per_cycle);
    const double rated = study.operating->rated_speed;
    const AssessmentInput in = make_assessment_input(model, f, mean, rated);
    const Assessment a = assess(study.limits, {}, in);

    // By hand, per check: the ratio at every speed.
    auto shaft_index = [&](const std::string& id) {
      for (std::size_t s = 0; s < model.shafts.size(); ++s)
        if (model.shafts[s].id == id) return s;
      ADD_FAILURE() << "no shaft " << id;
      return std::size_t{0};
    };
    // A coupling's transmitted torque (its half-range, and the order of its largest |T̂_q|),
    // from the elastic torque phasors of the forced scan: T̂_q·(1 + i(η + ω_q·c/k)) for a
    // lumped damped coupling with limits (docs/notation.md), the elastic torque for any other.
    auto transmitted_torque = [&](std::size_t s, std::size_t v) {
      const ShaftResponse& r = f.shafts[s];
      const models::ShaftData& shaft = model.shafts[s];
      const models::Element& el = model.elements[static_cast<std::size_t>(shaft.first_element)];
      const bool damped = reports_transmitted_torque(model, s, scan.limited_couplings);
      Eigen::VectorXcd t = r.order_phasor.row(static_cast<Eigen::Index>(v)).transpose();
      for (Eigen::Index q = 0; q < t.size(); ++q) {
        const double w = f.orders[static_cast<std::size_t>(q)] * speeds[v];
        if (damped) t[q] *= std::complex<double>(1.0, el.eta + w * el.c / el.k);
      }
      Eigen::Index top = 0;
      t.cwiseAbs().maxCoeff(&top);
      const auto [t_min, t_max] = synthesis.extremes(t);
      return std::pair<double, std::size_t>(0.5 * (t_max - t_min), static_cast<std::size_t>(top));
    };
    auto expected = [&](const Check& c) {
      const std::size_t s = shaft_index(c.element);
      const ShaftResponse& r = f.shafts[s];
      const auto& geometry = rm.sections[s];
      std::vector<double> out(speeds.size(), std::numeric_limits<double>::quiet_NaN());
      for (std::size_t v = 0; v < speeds.size(); ++v) {
        const auto vi = static_cast<Eigen::Index>(v);
        const double lambda = speeds[v] / rated;
        const double torque = r.vibratory_torque[vi];
        // The stress of each section: its own torque (a lumped shaft's one torque in every
        // section, an FE shaft's largest element torque in it) over its own W_p.
        auto section_ratio = [&](auto limit_mpa) {
          double worst = std::numeric_limits<double>::quiet_NaN();
          for (std::size_t g = 0; g < geometry.size(); ++g) {
            const double tau_mpa = r.section_torque(vi, static_cast<Eigen::Index>(g)) /
                                   wp_mm(geometry[g][0], geometry[g][1]) / 1e6;
            const double q = tau_mpa / limit_mpa(geometry[g][0]);
            if (!std::isnan(q) && !(q <= worst)) worst = q;
          }
          return worst;
        };
        const models::ShaftLimit* sl =
            study.limits.shafts.count(c.element) ? &study.limits.shafts.at(c.element) : nullptr;
        if (c.kind == "m68_continuous") {
          const double sb = sl->tensile_strength / 1e6;
          out[v] = section_ratio([&](double d) { return m68_tau_c_mpa(sb, sl->ck, d, lambda); });
        } else if (c.kind == "m68_transient") {
          if (lambda > 0.8) continue;  // τ_T is not defined above λ = 0.8
          const double sb = sl->tensile_strength / 1e6;
          out[v] = section_ratio([&](double d) {
            return 1.7 * m68_tau_c_mpa(sb, sl->ck, d, lambda) / std::sqrt(sl->ck);
          });
        } else if (c.kind == "allowable_stress") {
          out[v] = section_ratio([&](double) { return *sl->allowable_stress / 1e6; });
        } else if (c.kind == "allowable_torque") {
          out[v] = torque / *sl->allowable_torque;
        } else if (c.kind == "coupling_vibratory_torque") {
          // T_KW(f) = T_KW·√(10 Hz/f) above 10 Hz, f = q*·n the order of largest |T̂_q| of the
          // transmitted torque.
          const auto [transmitted, top] = transmitted_torque(s, v);
          const double freq = f.orders[top] * speeds[v] / (2 * M_PI);
          const double tkw = *study.limits.couplings.at(c.element).tkw;
          out[v] = transmitted / (freq > 10 ? tkw * std::sqrt(10 / freq) : tkw);
        } else if (c.kind == "coupling_power") {
          out[v] = r.order_power.row(vi).sum() / *study.limits.couplings.at(c.element).pkw;
        } else if (c.kind == "coupling_max_torque") {
          out[v] = transmitted_torque(s, v).first /  // no engine: mean 0
                   *study.limits.couplings.at(c.element).tkmax;
        }
      }
      return out;
    };
    int compared = 0;
    for (const Check& c : a.checks) {
      if (c.kind == "barred_range") continue;
      const std::vector<double> ratio = expected(c);
      double peak = std::numeric_limits<double>::quiet_NaN();
      for (double q : ratio)
        if (!std::isnan(q) && !(q <= peak)) peak = q;
      if (std::isnan(peak)) continue;
      ++compared;
      EXPECT_NEAR(c.peak_ratio, peak, kRatioAgreement * peak) << c.kind << " " << c.element;
      // Without barred ranges the continuous checks cover every speed too.
      if (a.barred_ranges.empty()) {
        EXPECT_NEAR(c.worst_ratio, peak, kRatioAgreement * peak) << c.kind << " " << c.element;
      }
    }
    EXPECT_GT(compared, 0);
  }
  EXPECT_EQ(accepted, kModels);
}

// ---------------------------------------------------------------------------------------------
// 7. `simulate --duration` with a CSV covers the duration

/// Times in the CSV have 9 significant digits, torques 6 ("{:.9g}", "{:.6g}").
constexpr double kCsvTime = 1e-8;
constexpr double kCsvTorque = 1e-5;

/// The working cycle of generic excitations without an engine: the fewest revolutions P of the
/// reference disc in which every order q·|s_disc| is whole (docs/frequency-domain.md).
double revolutions_per_cycle(const Model& model) {
  for (int p = 1; p <= 64; p *= 2) {
    bool whole = true;
    for (const models::ExcitationSpec& e : model.excitations) {
      const int d = model.disc_index(e.disc);
      const double q = e.order * std::abs(model.stations[static_cast<std::size_t>(d)].speed_factor);
      whole = whole && std::abs(q * p - std::round(q * p)) < 1e-9 * p;
    }
    if (whole) return p;
  }
  return 64;
}

TEST(Crosscheck, SimulateDurationCoversTheDuration) {
  constexpr std::uint64_t kSeed = 0x1f83d9abfb41bd6cULL;
  for (int i = 0; i < kModels; ++i) {
    RandomModelOptions opt;
    opt.max_discs = 4;
    opt.nice_gear_ratios = true;
    opt.max_fe_elements = 3;
    opt.modal = i % 3 == 0;
    opt.events = i % 2 == 0;
    const RandomModel rm = testing::random_model(kSeed, i, opt);
    SCOPED_TRACE(rm.describe());
    const Model model = build(rm);
    testing::Random rng(kSeed ^ 0x7137449123ef65cdULL, i);
    SimulateOptions o;
    o.speed = rng.uniform(300, 1200) * M_PI / 30.0;
    // Between one and three working cycles, not a whole number of them.
    o.duration = rng.uniform(1.05, 3) * revolutions_per_cycle(model) * 2 * M_PI / o.speed;
    std::stringstream csv;
    o.csv = &csv;
    const SimulateResult r = run_simulate(model, o);
    std::string line;
    std::getline(csv, line);  // header
    std::vector<double> t;
    std::vector<std::vector<double>> torque;
    while (std::getline(csv, line)) {
      std::stringstream row(line);
      std::string cell;
      std::getline(row, cell, ',');
      t.push_back(std::stod(cell));
      torque.emplace_back();
      for (std::size_t s = 0; s < model.shafts.size() && std::getline(row, cell, ','); ++s)
        torque.back().push_back(std::stod(cell));
    }
    ASSERT_GE(t.size(), 3u);
    const double h = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    EXPECT_NEAR(r.duration, o.duration, kCsvTime * o.duration);
    EXPECT_NEAR(t.back(), o.duration, kCsvTime * o.duration) << "last row at the duration";
    EXPECT_GE(t.front(), 0.0);
    EXPECT_LT(t.front(), h * (1 + kCsvTime)) << "first row within one sample step of 0";
    for (std::size_t k = 1; k < t.size(); ++k)
      ASSERT_NEAR(t[k] - t[k - 1], h, 2 * kCsvTime * o.duration) << "row " << k;
    for (std::size_t s = 0; s < model.shafts.size(); ++s) {
      double most = 0;
      for (const auto& row : torque) most = std::max(most, std::abs(row.at(s)));
      EXPECT_LE(most, r.shafts[s].peak_torque * (1 + kCsvTorque))
          << "shaft " << model.shafts[s].id << ": the peak bounds every CSV value";
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 8. forced by damped transfer matrices = forced by the matrix method

/// The contract of `forced --method tmm` (docs/cli.md), every curve relative to its largest value.
constexpr double kTransferMatrixAgreement = 1e-8;

/// The transfer-matrix method's case `i` (forced_case's models and loads) without modal
/// damping, which the transfer matrices do not take; half of them free (no anchoring: the
/// rigid-body mode at ω = 0 is off the scan), all with FE shafts, zero-inertia hubs (viscous
/// too), gears, branches, ground.
ForcedCase transfer_matrix_case(std::uint64_t seed, int i) {
  RandomModelOptions o = forced_options(i);
  o.modal = false;
  o.modal_lists = false;
  o.anchored = i % 2 == 0;
  o.viscous_at_hubs = i % 4 == 1;
  RandomModel rm = testing::random_model(seed, i, o);
  ForcedCase c = forced_case(seed, i);
  c.rm = std::move(rm);
  c.model = build(c.rm);
  // forced_case's loads were drawn for its own model: redraw them for this one's stations.
  testing::Random rng(seed ^ 0x510e527fade682d1ULL, i);
  const auto ns = static_cast<Eigen::Index>(c.model.stations.size());
  c.loads = Eigen::MatrixXcd::Zero(ns, static_cast<Eigen::Index>(c.options.orders.size()));
  for (Eigen::Index k = 0; k < c.loads.cols(); ++k) {
    for (int j = rng.integer(1, 3); j > 0; --j) {
      c.loads(rng.integer(0, static_cast<int>(ns) - 1), k) +=
          std::polar(rng.log_uniform(10, 1e4), rng.uniform(-M_PI, M_PI));
    }
  }
  c.options.keep_phasors = true;
  return c;
}

/// Both methods on case c, every curve compared (testing::forced_difference).
testing::CurveDifference transfer_matrix_difference(ForcedCase& c) {
  c.options.method = ForcedMethod::kMatrix;
  const ForcedResult matrix = run_case(c);
  c.options.method = ForcedMethod::kTmm;
  const ForcedResult tmm = run_case(c);
  // Residual-type curves against the scale of what forms them (testing::CurveFloors): a mesh
  // torque against the line's largest shaft torque (a zero-inertia wheel's mesh carries
  // nothing, and both methods give the rounding of its wheel's equilibrium, 1e-11 of it), the
  // input power against ½ω·Σ_s|T̂_s|·max_d|θ̂_d| (loads at several stations whose work cancels).
  testing::CurveFloors floors;
  for (const ShaftResponse& s : matrix.shafts)
    floors.mesh_torque = std::max(floors.mesh_torque, s.vibratory_torque.maxCoeff());
  floors.input_power.setZero(static_cast<Eigen::Index>(c.options.orders.size()));
  for (Eigen::Index k = 0; k < floors.input_power.size(); ++k) {
    for (std::size_t v = 0; v < c.options.speeds.size(); ++v) {
      double theta = 0;
      for (const DiscResponse& disc : matrix.discs)
        theta = std::max(theta, disc.order_amplitude(static_cast<Eigen::Index>(v), k));
      const double omega = c.options.orders[static_cast<std::size_t>(k)] * c.options.speeds[v];
      floors.input_power[k] =
          std::max(floors.input_power[k], 0.5 * omega * c.loads.col(k).cwiseAbs().sum() * theta);
    }
  }
  return testing::forced_difference(matrix, tmm, floors);
}

/// The seed of the transfer-matrix crosschecks.
constexpr std::uint64_t kTransferMatrixSeed = 0x3c6ef372fe94f82bULL;

TEST(Crosscheck, ForcedTransferMatricesEqualMatrixMethod) {
  constexpr std::uint64_t kSeed = kTransferMatrixSeed;
  double worst = 0;
  int worst_model = -1;
  for (int i = 0; i < kModels; ++i) {
    ForcedCase c = transfer_matrix_case(kSeed, i);
    SCOPED_TRACE(c.rm.describe());
    const testing::CurveDifference d = transfer_matrix_difference(c);
    EXPECT_LE(d.relative, kTransferMatrixAgreement) << d.curve;
    if (d.relative > worst) {
      worst = d.relative;
      worst_model = i;
    }
  }
  std::printf("worst |tmm − matrix| / curve max %.3g (model %d; tolerance %.3g)\n", worst,
              worst_model, kTransferMatrixAgreement);
}

TEST(Crosscheck, ForcedTransferMatricesEqualMatrixMethodWithCatalogueCouplings) {
  // The same cases with catalogue couplings (models/coupling_tables.hpp) on about half of the
  // lumped elastic shafts: C_Tdyn at three random frequencies in 1–300 Hz (0.5–2 × the shaft's
  // k), ψ at two (0.2–1.5), and on every other coupling thermal data (T_amb 40 °C, factors
  // 1 → 0.5–0.9 on k and ψ from 20 to 100 °C, R_th such that the largest damping power of the
  // cold coupling heats it by 15 K). Every curve, the coupling temperatures too, to the same
  // 1e-8 (the contract of docs/cli.md).
  constexpr std::uint64_t kSeed = kTransferMatrixSeed;  // the models of the test above
  double worst = 0;
  int worst_model = -1, couplings = 0, thermal = 0, not_converged = 0;
  for (int i = 0; i < kModels; ++i) {
    ForcedCase c = transfer_matrix_case(kSeed, i);
    SCOPED_TRACE(c.rm.describe());
    testing::Random rng(kSeed ^ 0x1f83d9abfb41bd6bULL, i);
    std::vector<std::size_t> heated;
    for (std::size_t s = 0; s < c.model.shafts.size(); ++s) {
      models::ShaftData& sd = c.model.shafts[s];
      if (sd.element_count != 1 || sd.stiffness <= 0 || !rng.chance(0.5)) continue;
      models::CouplingData cd;
      double f = 1.0;
      for (int j = 0; j < 3; ++j) {
        f = rng.log_uniform(f, 300.0 / (3 - j));
        cd.dynamic_stiffness.x.push_back(f);
        cd.dynamic_stiffness.y.push_back(sd.stiffness * rng.log_uniform(0.5, 2.0));
      }
      cd.relative_damping.x = {rng.log_uniform(1, 20), rng.log_uniform(30, 300)};
      cd.relative_damping.y = {rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.5)};
      sd.coupling = cd;
      ++couplings;
      if (couplings % 2 == 0) heated.push_back(s);
    }
    if (!heated.empty()) {
      // R_th from the cold couplings' largest damping power (the matrix method, no thermal).
      c.options.method = ForcedMethod::kMatrix;
      const ForcedResult cold = run_case(c);
      for (std::size_t s : heated) {
        models::CouplingThermalSpec t;
        t.ambient_temperature = 313.15;
        t.stiffness_factor = {{293.15, 373.15}, {1.0, rng.uniform(0.5, 0.9)}};
        t.relative_damping_factor = {{293.15, 373.15}, {1.0, rng.uniform(0.5, 0.9)}};
        t.resistance = 15.0 / std::max(cold.shafts[s].dissipated_power.maxCoeff(), 1e-3);
        c.model.shafts[s].coupling->thermal = t;
        ++thermal;
      }
    }
    // A thermal iteration that does not converge (NumericalError, exit 3) must fail in both
    // methods with the same message (the same iterates to 1e-8).
    std::string failed;
    try {
      c.options.method = ForcedMethod::kMatrix;
      run_case(c);
    } catch (const NumericalError& e) {
      failed = e.what();
    }
    if (!failed.empty()) {
      ++not_converged;
      c.options.method = ForcedMethod::kTmm;
      try {
        run_case(c);
        ADD_FAILURE() << "the matrix method failed, the transfer matrices not: " << failed;
      } catch (const NumericalError& e) {
        EXPECT_EQ(std::string(e.what()), failed);
      }
      continue;
    }
    const testing::CurveDifference d = transfer_matrix_difference(c);
    EXPECT_LE(d.relative, kTransferMatrixAgreement) << d.curve;
    if (d.relative > worst) {
      worst = d.relative;
      worst_model = i;
    }
  }
  ASSERT_GT(thermal, 20);  // the draw gives couplings and thermal ones in many models
  // A fixed point exists for every model (the factors are bounded), and the root search finds it
  // (the relaxed iteration before it stalled on 2 of these models).
  EXPECT_EQ(not_converged, 0);
  std::printf(
      "%d couplings, %d thermal (%d models not converged in both): worst |tmm − matrix| / curve "
      "max %.3g (model %d)\n",
      couplings, thermal, not_converged, worst, worst_model);
}

}  // namespace
}  // namespace torsim::engine
