/// Verification of the time domain (engine/analysis/time/time_domain.hpp): the analytic Jacobian
/// and the structured Newton solve against finite differences and the dense matrix, the steady
/// state against the frequency domain (engine/analysis/frequency/forced.hpp) on viscously damped
/// lines (lumped, geared and branched, zero-inertia discs, FE shafts), the equivalent viscous form
/// of a loss factor against its closed form, energy conservation of undamped free vibration, and
/// the command's JSON.

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/time/time_domain.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/core/errors.hpp"
#include "models/numerics/tree_solver.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::engine {
namespace {

using models::Model;

/// Requirement: "on a viscously damped model it must agree with torsim forced ... to 0.5 % or
/// better". Tested at the benchmark goal, 0.1 %, with rtol 1e-6 (measured: 2e-5 on genset6).
constexpr double kAgreement = 1e-3;
/// Tight integration for the checks against closed forms.
constexpr double kTightRtol = 1e-7;

std::string bench(const std::string& name) {
  return testing::source_dir() + "/bench/models/" + name;
}

/// A geared, branched line with a zero-inertia coupling hub, a consistent-mass FE shaft and
/// viscous damping only: engine → FE shaft → flange → coupling → hub (J = 0) → bull gear, which
/// drives a propeller pinion (×2.5) and a generator pinion (×4). Excited by generic torques at
/// the engine disc and at the propeller.
const char* kBranched = R"({"torsim": 1, "name": "branched",
  "discs": [
    {"id": "engine", "inertia": 3.0, "damping": 20},
    {"id": "flange", "inertia": 0.5},
    {"id": "hub", "inertia": 0},
    {"id": "bull", "inertia": 1.5},
    {"id": "pinion_p", "inertia": 0.1},
    {"id": "pinion_g", "inertia": 0.08},
    {"id": "propeller", "inertia": 0.6, "damping": 30},
    {"id": "generator", "inertia": 0.4}],
  "shafts": [
    {"id": "line", "from": "engine", "to": "flange",
     "sections": [{"length_mm": 1500, "outer_diameter_mm": 90}],
     "distributed_inertia": true, "elements": 4, "damping": 60},
    {"id": "coupling", "from": "flange", "to": "hub", "stiffness": 4e5, "damping": 150},
    {"id": "hub_shaft", "from": "hub", "to": "bull", "stiffness": 1e6, "damping": 40},
    {"id": "prop_shaft", "from": "pinion_p", "to": "propeller", "stiffness": 8e4, "damping": 20},
    {"id": "gen_shaft", "from": "pinion_g", "to": "generator", "stiffness": 6e4, "damping": 15}],
  "gears": [
    {"id": "gp", "from": "bull", "to": "pinion_p", "speed_ratio": 2.5},
    {"id": "gg", "from": "bull", "to": "pinion_g", "speed_ratio": 4.0}],
  "excitations": [
    {"disc": "engine", "order": 3, "amplitude": 800, "phase_deg": 20},
    {"disc": "engine", "order": 6, "amplitude": 300},
    {"disc": "propeller", "order": 4, "amplitude": 150, "phase_deg": -40}],
  "operating": {"reference_disc": "engine", "speed_min_rpm": 300, "speed_max_rpm": 1200,
                "rated_speed_rpm": 900, "load_disc": "generator"}})";

SimulateOptions steady(double speed_rpm) {
  SimulateOptions o;
  o.speed = speed_rpm * M_PI / 30.0;
  o.cycle_tolerance = 1e-5;  // cycle-to-cycle noise of rtol 1e-6 is ~1e-6
  o.time_domain.relative_tolerance = 1e-6;
  o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;
  return o;
}

void expect_agrees_with_forced(const Model& model, const SimulateOptions& options) {
  const SimulateResult td = run_simulate(model, options);
  const ForcedResult fd = run_forced(model, {options.speed});
  ASSERT_TRUE(td.converged);
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const double expected = fd.shafts[i].vibratory_torque[0];
    EXPECT_NEAR(td.shafts[i].vibratory_torque, expected, kAgreement * expected)
        << model.shafts[i].id;
  }
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    const double expected = fd.discs[d].cyclic_irregularity[0];
    EXPECT_NEAR(td.discs[d].cyclic_irregularity, expected, kAgreement * expected)
        << model.discs[d].id;
  }
}

TEST(TimeDomainSteadyState, Genset6AgreesWithFrequencyDomain) {
  // Reference: torsim forced at the same speed (phase-correct synthesis of 24 orders).
  const Model model = testing::model_from_json(testing::read_file(bench("genset6.json")));
  expect_agrees_with_forced(model, steady(1500));
}

TEST(TimeDomainSteadyState, Genset6FromRestConvergesToTheSameSteadyState) {
  // The damped transient dies out: the cycle-to-cycle criterion ends at the forced response.
  const Model model = testing::model_from_json(testing::read_file(bench("genset6.json")));
  SimulateOptions o = steady(1200);
  o.initial = InitialState::kRest;
  expect_agrees_with_forced(model, o);
}

TEST(TimeDomainSteadyState, BranchedGearedZeroInertiaFeLineAgreesWithFrequencyDomain) {
  const Model model = testing::model_from_json(kBranched);
  ASSERT_EQ(model.massless_dofs.size(), 1u);  // the hub
  expect_agrees_with_forced(model, steady(900));
  SimulateOptions dense = steady(700);
  dense.time_domain.solver = TimeSolver::kDense;
  expect_agrees_with_forced(model, dense);
}

TEST(TimeDomainSteadyState, FixedDurationEndsExactlyAndCountsSteps) {
  const Model model = testing::model_from_json(kBranched);
  SimulateOptions o = steady(900);
  o.duration = 0.5;
  const SimulateResult r = run_simulate(model, o);
  EXPECT_DOUBLE_EQ(r.duration, 0.5);
  EXPECT_GT(r.solver.counts.steps, 0);
  EXPECT_GT(r.solver.counts.rhs_evaluations, r.solver.counts.steps - 1);
  EXPECT_EQ(r.solver.linear_solver, "structured");
  o.duration = 1e-3;  // shorter than one revolution (66.7 ms at 900 rpm)
  EXPECT_THROW(run_simulate(model, o), InputError);
}

/// genset6 (bench/models/) with a short torque pulse at the generator rotor after 1 s: −20 kN·m,
/// ramped in and out over 1 ms, held 10 ms (a load-rejection / short-circuit-like transient).
Model genset6_with_pulse() {
  nlohmann::json j = nlohmann::json::parse(testing::read_file(bench("genset6.json")));
  j["events"] = nlohmann::json::array({{{"disc", "generator_rotor"},
                                        {"start_s", 1.0},
                                        {"time_s", {0.0, 1e-3, 11e-3, 12e-3}},
                                        {"torque_nm", {0.0, -2e4, -2e4, 0.0}}}});
  return testing::model_from_json(j.dump());
}

/// Rows of a simulate CSV: time and the columns.
std::vector<std::vector<double>> read_csv_rows(const std::stringstream& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(TimeDomainFixedDuration, WholeDurationIsIntegratedAndSampled) {
  // 2 s at 1500 rpm: working cycle T = 2 rev / 25 rev/s = 80 ms, so exactly 25 cycles, sampled
  // on one grid of 256 samples per cycle that ends at the duration (6400 steps of 0.3125 ms,
  // 6401 samples). Before, the run stopped sampling after the first cycle (CSV up to 0.08 s,
  // cycles 1, the pulse at 1 s never seen).
  const Model model = genset6_with_pulse();
  SimulateOptions o = steady(1500);
  o.duration = 2.0;
  std::stringstream csv;
  o.csv = &csv;
  const SimulateResult r = run_simulate(model, o);
  EXPECT_DOUBLE_EQ(r.duration, 2.0);
  EXPECT_EQ(r.cycles, 25);
  const std::vector<std::vector<double>> rows = read_csv_rows(csv);
  ASSERT_EQ(rows.size(), 6401u);
  const double h = 0.08 / 256;
  EXPECT_NEAR(rows.front()[0], 0.0, 1e-12);
  EXPECT_NEAR(rows.back()[0], 2.0, 1e-12);
  for (std::size_t k = 1; k < rows.size(); ++k) ASSERT_NEAR(rows[k][0] - rows[k - 1][0], h, 1e-9);

  // The pulse: the coupling's largest |torque| lies after 1 s and exceeds the steady state's;
  // peak_torque_nm is the parabola-refined extreme of the samples the CSV holds: at least its
  // largest |value| (6 digits: 1e-5) and above it by at most what samples miss of the fastest
  // content, 1 − cos(π f h) = 1.1e-3 for the 6th order (150 Hz) at h = 0.3125 ms.
  int coupling = -1;  // the flexible coupling flywheel → generator_rotor
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    if (model.shafts[i].to == model.disc_index("generator_rotor")) coupling = static_cast<int>(i);
  }
  ASSERT_GE(coupling, 0);
  const auto column = static_cast<std::size_t>(1 + coupling);
  double largest = 0, at = 0, before = 0;
  for (const std::vector<double>& row : rows) {
    if (std::abs(row[column]) > largest) {
      largest = std::abs(row[column]);
      at = row[0];
    }
    if (row[0] < 1.0) before = std::max(before, std::abs(row[column]));
  }
  EXPECT_GT(at, 1.0);
  EXPECT_GT(largest, 1.5 * before);
  const double peak = r.shafts[static_cast<std::size_t>(coupling)].peak_torque;
  EXPECT_GE(peak, largest * (1 - 1e-5));
  EXPECT_LE(peak, largest * (1 + 1.1e-3));
  // The half-range is that of the whole run (the pulse included), not of the last cycle.
  EXPECT_GT(r.shafts[static_cast<std::size_t>(coupling)].vibratory_torque,
            0.5 * (largest + before) * 0.99);
}

TEST(TimeDomainFixedDuration, WholeRunHalfRangesOfASteadyRunAreTheSynthesisOnes) {
  // Started at the steady state, with no events, every cycle is the same: the half-ranges over
  // the whole run (sampled extremes refined by parabolas, 256 samples per cycle) must equal the
  // phase-correct synthesis of the frequency domain. Tolerance: kAgreement, the time domain's
  // own agreement with forced at rtol 1e-6; the parabolic refinement adds < 1e-5 here (the
  // 12th order is sampled 21 times per period: error ≈ (2π/21)⁴/24 · 12-order share).
  const Model model = testing::model_from_json(testing::read_file(bench("genset6.json")));
  SimulateOptions o = steady(1500);
  o.duration = 0.8;
  const SimulateResult td = run_simulate(model, o);
  const ForcedResult fd = run_forced(model, {o.speed});
  EXPECT_EQ(td.cycles, 10);
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const double expected = fd.shafts[i].vibratory_torque[0];
    EXPECT_NEAR(td.shafts[i].vibratory_torque, expected, kAgreement * expected)
        << model.shafts[i].id;
    EXPECT_GE(td.shafts[i].peak_torque, td.shafts[i].vibratory_torque);
  }
}

TEST(TimeDomainFixedDuration, LeadingPartialCycleIsSampledAndCounted) {
  // 0.5 s at 900 rpm (T = 1/15 s: 7.5 cycles): 7 whole cycles ending at 0.5 s and the leading
  // half cycle, 8 in all; the CSV starts within one sample step of t = 0.
  const Model model = testing::model_from_json(kBranched);
  SimulateOptions o = steady(900);
  o.duration = 0.5;
  std::stringstream csv;
  o.csv = &csv;
  const SimulateResult r = run_simulate(model, o);
  EXPECT_EQ(r.cycles, 8);
  const std::vector<std::vector<double>> rows = read_csv_rows(csv);
  const double h = (1.0 / 15) / 256;
  EXPECT_LT(rows.front()[0], h);
  EXPECT_GE(rows.front()[0], 0.0);
  EXPECT_NEAR(rows.back()[0], 0.5, 1e-12);
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(std::floor(0.5 / h * (1 + 1e-12))) + 1);
}

TEST(TimeDomainSteadyState, ZeroInertiaHubBetweenAStiffAndASoftSpringAgreesWithForced) {
  // Found by the cross-method suite (docs/testing.md): the regularising inertia K_dd/Ω_reg² of
  // the hub erred the soft spring's torque by (K_dd/k_soft)·(ω/Ω_reg)² = −0.34 % here
  // (127.066 against forced's 127.496 N·m); with k_soft/Ω_reg² the error is ≤ (ω/Ω_reg)² = 1e-6,
  // plus the integration's ~1e-6 at rtol 1e-9: tolerance 1e-5.
  const Model model = testing::model_from_json(R"({"torsim": 1, "name": "hub",
    "discs": [{"id": "a", "inertia": 73.0}, {"id": "hub", "inertia": 0}, {"id": "b", "inertia": 0.054}],
    "shafts": [{"id": "stiff", "from": "a", "to": "hub", "stiffness": 4.0e7},
               {"id": "soft", "from": "hub", "to": "b", "stiffness": 2.7e4, "damping": 0.62},
               {"id": "mount", "from": "b", "to": "ground", "stiffness": 1.4e7, "damping": 2650}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 100}]})");
  SimulateOptions o = steady(245);
  o.time_domain.relative_tolerance = 1e-9;
  const SimulateResult td = run_simulate(model, o);
  const ForcedResult fd = run_forced(model, {o.speed});
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const double expected = fd.shafts[i].vibratory_torque[0];
    EXPECT_NEAR(td.shafts[i].vibratory_torque, expected, 1e-5 * expected) << model.shafts[i].id;
  }
}

/// The analytic Jacobian against central differences of the right-hand side, and the
/// structured Newton solve against the dense I − γJ (TimeDomainSystem tests below).
void check_jacobian_and_newton(const Model& model, bool reduce, double max_frequency) {
  TimeDomainOptions td;
  td.excitation_angle = ExcitationAngle::kPrescribed;
  td.fe_reduction = reduce;
  ShaftLineSystem system(model, td, SpeedProfile{90.0, 0.0}, max_frequency);
  EXPECT_EQ(system.reduced_shafts().size(), reduce ? 1u : 0u);
  if (reduce) {
    EXPECT_EQ(system.reduced_shafts()[0].modes > 0, max_frequency > 1000);
  }
  const int n = system.size();
  std::vector<double> y(static_cast<std::size_t>(n)), f1(y.size()), f2(y.size());
  for (int i = 0; i < n; ++i) y[static_cast<std::size_t>(i)] = 1e-3 * std::sin(1.0 + i);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(n, n);
  system.jacobian(0.01, y.data(), [&](int r, int c, double v) { jac(r, c) += v; });
  const double h = 1e-6;
  double worst = 0;
  for (int j = 0; j < n; ++j) {
    std::vector<double> yp = y, ym = y;
    yp[static_cast<std::size_t>(j)] += h;
    ym[static_cast<std::size_t>(j)] -= h;
    system.rhs(0.01, yp.data(), f1.data());
    system.rhs(0.01, ym.data(), f2.data());
    for (int i = 0; i < n; ++i) {
      const double fd =
          (f1[static_cast<std::size_t>(i)] - f2[static_cast<std::size_t>(i)]) / (2 * h);
      worst = std::max(worst, std::abs(fd - jac(i, j)));
    }
  }
  // Rounding: |f| ~ 1e3, h = 1e-6 → 1e-16·1e3/1e-6 ≈ 1e-7, relative to max |J| ≈ 1e8.
  EXPECT_LT(worst, 1e-8 * jac.cwiseAbs().maxCoeff());

  // The structured Newton solve against the dense matrix I − γJ.
  for (const double gamma : {1e-5, 3e-4}) {
    system.newton_factor(0.0, y.data(), gamma);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) b[i] = std::cos(0.3 * i);
    Eigen::VectorXd x = b;
    system.newton_solve(x.data());
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n) - gamma * jac;
    EXPECT_LT((a * x - b).norm(), 1e-9 * (a.norm() * x.norm()));
  }
}

/// Single disc J on a spring k to ground with loss factor η, driven by A·cos(φ) at the disc.
std::string hysteretic_sdof(double eta) {
  return fmt::format(R"({{"torsim": 1, "name": "sdof",
    "discs": [{{"id": "d", "inertia": 1.0}}],
    "shafts": [{{"id": "s", "from": "d", "to": "ground", "stiffness": 1e4, "loss_factor": {}}}],
    "excitations": [{{"disc": "d", "order": 1, "amplitude": 100}}]}})",
                     eta);
}

TEST(TimeDomainHysteretic, EquivalentViscousDampingIsExactAtItsFrequencyOnly) {
  // ω_n = sqrt(k/J) = 100 rad/s, η = 0.1, ω_eq = ω_n (--hysteretic-frequency-hz: the former
  // default, the lowest natural frequency). Closed forms of the torque amplitude k·|x| with x =
  // A/(k − Jω² + i·D):
  //   frequency domain   D = η·k            (hysteretic)
  //   time domain        D = (η·k/ω_eq)·ω   (equivalent viscous)
  const double k = 1e4, eta = 0.1, a = 100.0, wn = 100.0;
  const Model model = testing::model_from_json(hysteretic_sdof(eta));
  for (const double ratio : {1.0, 0.5}) {
    const double w = ratio * wn;
    SimulateOptions o;
    o.speed = w;
    o.cycle_tolerance = 1e-8;
    o.time_domain.relative_tolerance = kTightRtol;
    o.time_domain.hysteretic_frequency = wn;
    o.time_domain.excitation_angle = ExcitationAngle::kPrescribed;  // the linear closed form
    const SimulateResult r = run_simulate(model, o);
    EXPECT_NEAR(r.solver.hysteretic_frequency, wn, 1e-9 * wn);
    const double stiffness = k - w * w;
    const double td = k * a / std::hypot(stiffness, eta * k * ratio);
    const double fd = k * a / std::hypot(stiffness, eta * k);
    // Integration error only (tight rtol): 1e-4 relative.
    EXPECT_NEAR(r.shafts[0].vibratory_torque, td, 1e-4 * td) << "ω/ω_n = " << ratio;
    if (ratio == 1.0) {
      EXPECT_NEAR(td, fd, 1e-12 * fd);  // exact at ω_eq: both 1/η = 10 × static
    } else {
      // The stated error of the equivalent against the frequency domain at ω = ω_n/2:
      // |0.75 + 0.1i| / |0.75 + 0.05i| − 1 = +0.66 % (less dissipation below ω_eq).
      EXPECT_NEAR(td / fd - 1.0, 0.006613, 1e-5);
    }
  }
}

TEST(TimeDomainSystem, AnalyticJacobianMatchesFiniteDifferences) {
  // Prescribed excitation: the system is affine in y, so central differences are exact up to
  // rounding of the O(1e6) stiffness terms. The FE shaft "line" (3 inner nodes, clamped-clamped
  // modes from 6.7e3 rad/s) in full, Craig–Bampton reduced to its static part (cutoff
  // 4 × 600 rad/s: no mode kept), and reduced with modes (cutoff 4 × 6000 rad/s), whose Newton
  // matrix has the attached-leaf pattern (TreeStructure::from_graph).
  const Model model = testing::model_from_json(kBranched);
  for (const auto& [reduce, top] :
       {std::pair{false, 600.0}, std::pair{true, 600.0}, std::pair{true, 6000.0}}) {
    SCOPED_TRACE(::testing::Message() << "reduction " << reduce << ", ω_max " << top);
    check_jacobian_and_newton(model, reduce, top);
  }
}

TEST(TimeDomainSystem, TreeLdlWithAttachedLeavesSolvesLikeADenseFactorization) {
  // Chain 0–1–2–3 plus coordinate 4 coupled to 1 and 2 (a CB mode between a shaft's ends):
  // against Eigen's dense LU, and the negative pivots of A − λI against its eigenvalues below λ
  // (Sylvester's law of inertia).
  const auto tree = models::TreeStructure::from_graph(5, {{0, 1}, {1, 2}, {2, 3}}, 0, {{4, 1, 2}});
  ASSERT_TRUE(tree.has_value());
  EXPECT_EQ(tree->attached_count(), 1);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(5, 5);
  const double d[5] = {4.0, 5.0, 6.0, 3.0, 2.5};
  for (int i = 0; i < 5; ++i) a(i, i) = d[i];
  auto set = [&](int i, int j, double v) { a(i, j) = a(j, i) = v; };
  set(0, 1, -1.0);
  set(1, 2, -2.0);
  set(2, 3, -0.5);
  set(4, 1, 0.7);
  set(4, 2, -0.9);
  for (const double shift : {0.0, 3.3}) {
    const Eigen::MatrixXd m = a - shift * Eigen::MatrixXd::Identity(5, 5);
    Eigen::VectorXd diag(5), up(5), second(5);
    for (int v = 0; v < 5; ++v) {
      diag[v] = m(v, v);
      up[v] = tree->parent(v) >= 0 ? m(v, tree->parent(v)) : 0.0;
      second[v] = tree->second(v) >= 0 ? m(v, tree->second(v)) : 0.0;
    }
    models::TreeLdl<double> ldl(*tree);
    const int negative = ldl.factor(diag, up, second, 0.0);
    const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues();
    EXPECT_EQ(negative, (lambda.array() < 0).count()) << "shift " << shift;
    Eigen::VectorXd b(5), x(5);
    for (int i = 0; i < 5; ++i) b[i] = 1.0 + i * i;
    x = b;
    ldl.solve(x);
    const Eigen::VectorXd expected = m.fullPivLu().solve(b);
    EXPECT_LT((x - expected).norm(), 1e-12 * expected.norm()) << "shift " << shift;
  }
  // Not a forest, or the attached leaf's couplings not adjacent: refused.
  EXPECT_FALSE(models::TreeStructure::from_graph(3, {{0, 1}, {1, 2}, {2, 0}}, 0, {}));
  EXPECT_FALSE(models::TreeStructure::from_graph(4, {{0, 1}, {1, 2}}, 0, {{3, 0, 2}}));
}

/// The tree factors of a symmetric matrix a with the pattern of `tree`: diagonal, coupling to
/// the parent.
std::pair<Eigen::VectorXd, Eigen::VectorXd> tree_entries(const models::TreeStructure& tree,
                                                         const Eigen::MatrixXd& a) {
  Eigen::VectorXd diag(tree.size()), up(tree.size());
  for (int v = 0; v < tree.size(); ++v) {
    diag[v] = a(v, v);
    up[v] = tree.parent(v) >= 0 ? a(v, tree.parent(v)) : 0.0;
  }
  return {diag, up};
}

/// Stiffness matrix of a chain 0–1–…–n of springs k[i] between i and i + 1, plus `ground`
/// from coordinate 0 to ground.
Eigen::MatrixXd chain_stiffness(const std::vector<double>& k, double ground) {
  const auto n = static_cast<Eigen::Index>(k.size()) + 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  a(0, 0) = ground;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double ki = k[static_cast<std::size_t>(i)];
    a(i, i) += ki;
    a(i + 1, i + 1) += ki;
    a(i, i + 1) = a(i + 1, i) = -ki;
  }
  return a;
}

/// The pinning relative threshold of the mean torques (engine/assessment/assessment.cpp,
/// kPinnedPivot).
constexpr double kPin = 1e-9;

TEST(TreeLdlPinning, FreeChainPinsTheRigidBodyModeAndSolvesWithTheRootFixed) {
  // A free chain of 5 coordinates (no ground), rooted at 0: eliminating leaves first leaves
  // the root's pivot d_0 = (k₁ + …) − … = 0 up to rounding (the rigid-body mode q = const):
  // pinned, and only it. f is orthogonal to the rigid-body mode (Σf = 0), so K q = f is
  // solvable, and the solution with q_0 = 0 is the one of the 4 × 4 system with coordinate 0
  // fixed (row and column 0 of K dropped; positive definite: the chain grounded at 0), solved
  // densely by Eigen's full-pivoting LU. Closed form too: the spring between i and i + 1
  // carries the loads beyond it, q_{i+1} − q_i = Σ_{j>i} f_j / k_i.
  const std::vector<double> k{2e6, 5e5, 1.3e6, 7e5};
  const Eigen::MatrixXd a = chain_stiffness(k, 0.0);
  const auto tree = models::TreeStructure::from_graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, 0, {});
  ASSERT_TRUE(tree.has_value());
  const auto& [diag, up] = tree_entries(*tree, a);
  models::TreeLdl<double> ldl(*tree);
  ldl.pin_pivots_below(kPin);
  EXPECT_EQ(ldl.factor(diag, up), 0);
  EXPECT_FALSE(ldl.singular());  // pinned pivots do not count
  EXPECT_FALSE(ldl.replaced_zero_pivot());
  EXPECT_EQ(ldl.pinned_count(), 1);
  EXPECT_TRUE(ldl.pinned(0));
  for (int v = 1; v < 5; ++v) EXPECT_FALSE(ldl.pinned(v)) << v;

  Eigen::VectorXd f(5);
  f << 300.0, -1200.0, 450.0, 800.0, -350.0;  // Σ = 0
  Eigen::VectorXd q = f;
  ldl.solve(q);
  EXPECT_EQ(q[0], 0.0);
  const Eigen::VectorXd fixed = a.bottomRightCorner(4, 4).fullPivLu().solve(f.tail(4));
  EXPECT_LT((q.tail(4) - fixed).norm(), 1e-12 * fixed.norm());
  for (int i = 0; i < 4; ++i) {
    const double expected = f.tail(4 - i).sum() / k[static_cast<std::size_t>(i)];
    EXPECT_NEAR(q[i + 1] - q[i], expected, 1e-12 * std::abs(expected)) << i;
  }
  EXPECT_LT((a * q - f).norm(), 1e-12 * f.norm());  // the whole system holds

  // Without pinning the same elimination leaves the root's pivot at rounding, far below the
  // threshold (1e-9 of the largest diagonal entry, 2.5e6), and pins nothing.
  models::TreeLdl<double> plain(*tree);
  plain.factor(diag, up);
  EXPECT_LT(std::abs(plain.pivots()[0]), kPin * 2.5e6 * 1e-3);
  EXPECT_EQ(plain.pinned_count(), 0);
}

TEST(TreeLdlPinning, PartHeldOnlyByADamperIsPinned) {
  // Coordinates 0–1 grounded at 0 (k_g = 4e5, shaft 1e6); coordinate 2 is held by a damper
  // only: no stiffness at all (K row and column 2 zero). Two patterns: the stiffness pattern,
  // where 2 is a component of its own (a root, as TreeStructure::build(kUndamped) gives it),
  // and the damped pattern, where it is a leaf of 1 with coupling 0. Either way its pivot is
  // exactly 0: pinned, and only it; the solution is that of the grounded 2 × 2 system (dense
  // LU of K's upper left block) with q_2 = 0. A load on the damped part cannot be carried
  // elastically: the residual of K q = f is then exactly that load (what MeanTorqueSolver's
  // residual check reports).
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, 3);
  a.topLeftCorner(2, 2) = chain_stiffness({1e6}, 4e5);
  const Eigen::VectorXd held = a.topLeftCorner(2, 2).fullPivLu().solve(Eigen::Vector2d(250, -75));
  for (const bool damped_pattern : {false, true}) {
    SCOPED_TRACE(damped_pattern ? "leaf of the damped pattern" : "component of its own");
    const auto tree = damped_pattern ? models::TreeStructure::from_graph(3, {{0, 1}, {1, 2}}, 0, {})
                                     : models::TreeStructure::from_graph(3, {{0, 1}}, 0, {});
    ASSERT_TRUE(tree.has_value());
    EXPECT_EQ(tree->parent(2), damped_pattern ? 1 : -1);
    const auto& [diag, up] = tree_entries(*tree, a);
    models::TreeLdl<double> ldl(*tree);
    ldl.pin_pivots_below(kPin);
    ldl.factor(diag, up);
    EXPECT_EQ(ldl.pinned_count(), 1);
    EXPECT_TRUE(ldl.pinned(2));
    EXPECT_FALSE(ldl.singular());
    Eigen::VectorXd q(3);
    q << 250.0, -75.0, 0.0;
    ldl.solve(q);
    EXPECT_EQ(q[2], 0.0);
    EXPECT_LT((q.head(2) - held).norm(), 1e-12 * held.norm());
    Eigen::VectorXd f(3);
    f << 250.0, -75.0, 40.0;  // 40 N·m on the damped part
    q = f;
    ldl.solve(q);
    EXPECT_EQ(q[2], 0.0);
    EXPECT_LT((q.head(2) - held).norm(), 1e-12 * held.norm());
    EXPECT_NEAR((a * q - f).norm(), 40.0, 1e-9);
  }
}

TEST(TreeLdlPinning, GroundedChainPinsNothingAndFactorsAsWithoutPinning) {
  // A chain grounded at its root (2e5 to ground): K positive definite, no pivot near 0, so
  // pinning changes nothing — the factor and the solve are bit for bit those without pinning,
  // and agree with Eigen's dense LU of K.
  const Eigen::MatrixXd a = chain_stiffness({2e6, 5e5, 1.3e6, 7e5}, 2e5);
  const auto tree = models::TreeStructure::from_graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, 0, {});
  ASSERT_TRUE(tree.has_value());
  const auto& [diag, up] = tree_entries(*tree, a);
  models::TreeLdl<double> pinning(*tree), plain(*tree);
  pinning.pin_pivots_below(kPin);
  EXPECT_EQ(pinning.factor(diag, up), 0);
  EXPECT_EQ(plain.factor(diag, up), 0);
  EXPECT_EQ(pinning.pinned_count(), 0);
  EXPECT_FALSE(pinning.singular());
  for (int v = 0; v < 5; ++v) {
    EXPECT_FALSE(pinning.pinned(v)) << v;
    EXPECT_EQ(pinning.pivots()[v], plain.pivots()[v]) << v;
  }
  Eigen::VectorXd f(5);
  f << 300.0, -1200.0, 450.0, 800.0, 90.0;
  Eigen::VectorXd q = f, r = f;
  pinning.solve(q);
  plain.solve(r);
  for (int v = 0; v < 5; ++v) EXPECT_EQ(q[v], r[v]) << v;
  const Eigen::VectorXd expected = a.fullPivLu().solve(f);
  EXPECT_LT((q - expected).norm(), 1e-12 * expected.norm());
}

TEST(TimeDomainSteadyState, Shaftline80ReducedAndFullAgreeWithFrequencyDomain) {
  // The FE benchmark model, its 70-element line shaft (69 inner nodes) Craig–Bampton
  // reduced (default) and in full. The kept modes: the line shaft's clamped-clamped modes
  // f_k = k·c/(2L), c = √(G/ρ) = √(80e9/7850) = 3192 m/s, L = 10 m: 159.6 Hz·k, up to the cutoff
  // 4 × order 12 × 25 Hz = 1200 Hz, so k = 1..7; linear consistent-mass elements put mode k
  // higher by (kπ/N)²/24 (N = 70 elements; dispersion of the two-node element).
  const Model model = testing::model_from_json(testing::read_file(bench("shaftline80.json")));
  SimulateOptions o = steady(1500);
  const SimulateResult reduced = run_simulate(model, o);
  ASSERT_EQ(reduced.solver.reduced_shafts.size(), 1u);
  const ReducedShaft& r = reduced.solver.reduced_shafts[0];
  EXPECT_EQ(r.id, "line_shaft");
  EXPECT_EQ(r.inner_nodes, 69);
  EXPECT_EQ(r.modes, 7);
  const double f1 = std::sqrt(80e9 / 7850.0) / (2.0 * 10.0);
  auto fe_mode = [&](int k) { return k * f1 * (1.0 + std::pow(k * M_PI / 70.0, 2) / 24.0); };
  EXPECT_NEAR(r.highest_kept / (2 * M_PI), fe_mode(7), 1e-3 * fe_mode(7));
  EXPECT_NEAR(r.first_omitted / (2 * M_PI), fe_mode(8), 1e-3 * fe_mode(8));
  EXPECT_NEAR(reduced.solver.fe_cutoff, kFeCutoffRatio * 12 * 1500 * M_PI / 30, 1e-9);
  expect_agrees_with_forced(model, o);
  o.time_domain.fe_reduction = false;
  EXPECT_TRUE(run_simulate(model, o).solver.reduced_shafts.empty());
  expect_agrees_with_forced(model, o);
}

TEST(TimeDomainSystem, UndampedFreeVibrationConservesEnergy) {
  // Two discs on a spring, no damping, no excitation: E = ½(J1 θ̇1² + J2 θ̇2²) + ½k(θ1 − θ2)²
  // is constant. BDF dissipates O(h^q) per step; at rtol 1e-9 over 10 periods the measured
  // loss is below 1e-5 of E (stated tolerance).
  const double j1 = 2.0, j2 = 3.0, k = 6e4;
  const Model model = testing::model_from_json(testing::two_disc(j1, j2, k));
  ShaftLineSystem system(model, {}, SpeedProfile{10.0, 0.0}, 10.0);
  const std::vector<double> y0{1e-3, 0.0, -1e-3 * j1 / j2, 0.0};  // pure twist, no momentum
  auto energy = [&](std::span<const double> y) {
    return 0.5 * (j1 * y[1] * y[1] + j2 * y[3] * y[3]) + 0.5 * k * std::pow(y[0] - y[2], 2);
  };
  integrators::IntegratorOptions o;
  o.relative_tolerance = 1e-9;
  o.absolute_tolerance = {1e-12, 1e-10, 1e-12, 1e-10};
  o.linear_solver = integrators::LinearSolverKind::kStructured;
  integrators::Integrator integrator(system, 0.0, y0, o);
  const double omega = std::sqrt(k * (j1 + j2) / (j1 * j2));  // two-disc closed form
  const double e0 = energy(y0);
  integrator.advance_to(10 * 2 * M_PI / omega);
  EXPECT_NEAR(energy(integrator.state()), e0, 1e-5 * e0);
  // The twist is back at its start after whole periods (phase error).
  EXPECT_NEAR(integrator.state()[0] - integrator.state()[2], y0[0] - y0[2], 1e-4 * (y0[0] - y0[2]));
}

TEST(TimeDomainCli, SimulateJsonHasTheContractKeysAndRejectsShortDurations) {
  const std::string cmd =
      testing::torsim_exe() + " simulate " + bench("genset6.json") + " --json --duration 0.2";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ASSERT_EQ(pclose(p), 0);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_DOUBLE_EQ(j["speed_rpm"].get<double>(), 1500.0);  // rated speed of genset6.json
  EXPECT_TRUE(j["shafts"]["flexible_coupling"]["vibratory_torque_nm"].is_number());
  EXPECT_TRUE(j["shafts"]["flexible_coupling"]["mean_torque_nm"].is_number());
  EXPECT_TRUE(j["discs"]["generator_rotor"]["cyclic_irregularity"].is_number());
  EXPECT_GT(j["solver"]["steps"].get<long>(), 0);
  EXPECT_GT(j["solver"]["rhs_evaluations"].get<long>(), 0);
  const std::string bad = testing::torsim_exe() + " simulate " + bench("genset6.json") +
                          " --duration 0.01 > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);  // < one 80 ms cycle: bad input
}

}  // namespace
}  // namespace torsim::engine
