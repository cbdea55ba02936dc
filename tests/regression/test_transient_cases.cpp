/// \file
/// The transient cases of `torsim run` and `torsim sweep` (analyses.transient_cases,
/// engine/jobs/transient_cases.hpp, docs/run.md "Transient cases"): a case's peaks are those of
/// `torsim simulate` of the same content (the command, an independent route), its checks enter
/// the verdict, M68 τ_T by hand, the sweep's cases on 2 threads equal those on one, bad input.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/jobs/run_job.hpp"
#include "engine/jobs/sweep_run.hpp"
#include "engine/output/sweep_report.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/input/sweep_plan.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

/// Two discs on a damped shaft, a generic order-2 excitation (for the forced scan), a braking
/// load step of 1000 N·m at b from 0.05 s, a PI governor at a; the shaft has coupling and peak
/// torque limits and M68 at the limit's diameter 60 mm. One case: the step at 700 rpm (λ = 0.7)
/// for 0.5 s. The scenario's own time domain is off: only the case runs in the time domain.
std::string step_scenario(double tkmax, const std::string& kind = "load_step",
                          const std::string& events = "[0]") {
  return fmt::format(R"({{"torsim": 1, "name": "step",
    "discs": [{{"id": "a", "inertia": 50}}, {{"id": "b", "inertia": 50, "damping": 10}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", "stiffness": 1e6, "damping": 500}}],
    "excitations": [{{"disc": "a", "order": 2, "amplitude": 100}}],
    "events": [{{"disc": "b", "start_s": 0.05, "time_s": [0, 0.001], "torque_nm": [0, -1000]}}],
    "governor": {{"disc": "a", "rated_torque_nm": 10000, "proportional_gain_nm_s_per_rad": 2000,
                 "integral_gain_nm_per_rad": 20000, "rack_min_percent": -100}},
    "operating": {{"reference_disc": "a", "speed_min_rpm": 800, "speed_max_rpm": 1200,
                  "rated_speed_rpm": 1000}},
    "limits": {{"couplings": {{"s": {{"tkmax_nm": {}}}}},
               "shafts": {{"s": {{"rule": "iacs-m68", "tensile_strength_mpa": 600, "ck": 1,
                               "diameter_mm": 60, "allowable_peak_torque_nm": 1e5}}}}}},
    "analyses": {{"time_domain": false, "speed_step_rpm": 20,
      "transient_cases": [{{"name": "step", "kind": "{}", "speed_rpm": 700, "duration_s": 0.5,
                           "events": {}}}]}}}})",
                     tkmax, kind, events);
}

/// Writes nothing: the job's numbers are what the tests read.
class NoFiles : public engine::RunSink {
 public:
  void prepare() override {}
  engine::WrittenFiles write_report(const models::Model&, const models::Study&,
                                    const engine::RunJobResults&) override {
    return {};
  }
  void write_results(const models::Model&, const models::Study&, const engine::RunJobResults&,
                     bool) override {}
};

engine::RunJobResults run_cases(const std::string& text) {
  const models::Model m = testing::model_from_json(text);
  const models::Study s = testing::study_from_json(text);
  engine::RunJobOptions o;
  o.plots = false;
  o.threads = 1;
  NoFiles sink;
  return engine::run_job(m, s, o, sink);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(TransientCases, PeaksEqualThoseOfTheSimulateCommand) {
  const std::string text = step_scenario(1e5);
  const engine::RunJobResults r = run_cases(text);
  ASSERT_EQ(r.transient_cases.size(), 1u);
  const engine::TransientCaseResult& c = r.transient_cases[0];
  // The same content by the other route: `torsim simulate` of the scenario (its events and
  // governor are the case's) at the case's speed and duration.
  const std::string file = write_temp("transient_case_step.json", text);
  const testing::CommandResult cmd =
      testing::run_torsim("simulate " + file + " --speed-rpm 700 --duration 0.5 --json");
  ASSERT_EQ(cmd.exit_code, 0) << cmd.err;
  const json j = json::parse(cmd.out);
  const json& s = j["shafts"]["s"];
  const engine::ShaftSteady& x = c.simulate.shafts[0];
  // To rounding (the JSON's shortest round-trip digits): the same integration.
  EXPECT_NEAR(x.peak_torque, s["peak_torque_nm"].get<double>(), 1e-12 * x.peak_torque);
  EXPECT_NEAR(x.peak_transmitted_torque, s["peak_transmitted_torque_nm"].get<double>(),
              1e-12 * x.peak_transmitted_torque);
  EXPECT_NEAR(x.peak_time, s["peak_time_s"].get<double>(), 1e-12);
  EXPECT_NEAR(x.vibratory_torque, s["vibratory_torque_nm"].get<double>(),
              1e-12 * x.vibratory_torque);
  ASSERT_TRUE(c.simulate.governor.has_value());
  EXPECT_NEAR(units::rad_per_s_to_rpm(c.simulate.governor->min_speed),
              j["transient"]["governor"]["min_speed_rpm"].get<double>(), 1e-9);
  // The peak is a real transient: the step's rigid-body share J_a/(J_a + J_b)·1000 = 500 N·m
  // at least (the dynamic overshoot adds to it), well above the excitation's (100 N·m at a).
  EXPECT_GT(x.peak_torque, 500.0);
  EXPECT_GT(x.peak_time, 0.05);  // after the step's start
  // The lowest speed of disc a from the history: below 700 rpm (the step brakes the line), at
  // the governor's sensor disc it is the governor's own minimum to the CSV's 9 digits.
  ASSERT_EQ(c.speeds.size(), 2u);
  EXPECT_LT(units::rad_per_s_to_rpm(c.speeds[0].min), 700.0);
  EXPECT_NEAR(c.speeds[0].min, c.simulate.governor->min_speed, 1e-7 * c.speeds[0].min);
  // The command's transient.assessment is the same function's: the same ratios.
  const json& checks = j["transient"]["assessment"];
  ASSERT_EQ(checks.size(), 2u);  // T_Kmax and the allowable peak torque (no rated speed: no M68)
  EXPECT_EQ(checks[0]["limit"], "coupling T_Kmax");
  EXPECT_NEAR(checks[0]["ratio"].get<double>(), c.checks[0].check.worst_ratio, 1e-12);
}

TEST(TransientCases, ChecksByHandAndTheirVerdict) {
  const engine::RunJobResults pass = run_cases(step_scenario(1e5));
  ASSERT_EQ(pass.transient_cases.size(), 1u);
  const engine::TransientCaseResult& c = pass.transient_cases[0];
  ASSERT_EQ(c.checks.size(), 3u);
  const engine::ShaftSteady& x = c.simulate.shafts[0];
  // T_Kmax against the peak transmitted torque (the shaft is damped and coupling-limited).
  EXPECT_EQ(c.checks[0].check.kind, "transient_tkmax");
  EXPECT_DOUBLE_EQ(c.checks[0].check.worst_ratio, x.peak_transmitted_torque / 1e5);
  EXPECT_DOUBLE_EQ(c.checks[0].time, x.peak_transmitted_time);
  EXPECT_EQ(c.checks[1].check.kind, "transient_peak_torque");
  EXPECT_DOUBLE_EQ(c.checks[1].check.worst_ratio, x.peak_torque / 1e5);
  // M68 τ_T at λ = 700/1000 by hand (docs/references.md §1.3): d = 60 mm, σ_B = 600 N/mm²,
  // C_K = 1: C_D = 0.35 + 0.93·60^−0.2, τ_C = (600 + 160)/18·C_K·C_D·(3 − 2λ²) N/mm²,
  // τ_T = 1.7·τ_C/√C_K; the case's stress τ = 16·T/(π d³) of its half-range T.
  EXPECT_EQ(c.checks[2].check.kind, "m68_transient");
  const double lambda = 0.7, cd = 0.35 + 0.93 * std::pow(60.0, -0.2);
  const double tau_t = 1.7 * (760.0 / 18.0) * cd * (3 - 2 * lambda * lambda) * 1e6;
  const double tau = 16 * x.vibratory_torque / (kPi * std::pow(0.06, 3));
  EXPECT_NEAR(c.checks[2].check.worst_ratio, tau / tau_t, 1e-12 * tau / tau_t);
  EXPECT_EQ(pass.verdict.status, engine::Verdict::Status::kPass);
  EXPECT_EQ(pass.verdict.transient_cases, 1u);
  EXPECT_NE(pass.verdict.headline().find("and 1 transient case"), std::string::npos)
      << pass.verdict.headline();

  // T_Kmax between the steady state's largest |mean| + vibratory torque (about 500 N·m at the
  // order-2 resonance near 955 rpm) and the case's peak (about 1200 N·m): the normal-firing
  // case passes, the transient case fails, and the verdict is a failure naming it.
  const engine::RunJobResults fail = run_cases(step_scenario(800));
  EXPECT_EQ(fail.verdict.status, engine::Verdict::Status::kFail);
  ASSERT_EQ(fail.verdict.failures.size(), 1u);
  EXPECT_EQ(fail.verdict.failures[0].case_name, "transient case step");
  EXPECT_EQ(fail.verdict.failures[0].kind, "transient_tkmax");
  EXPECT_EQ(fail.verdict.failures[0].element, "s");
  EXPECT_DOUBLE_EQ(fail.verdict.failures[0].worst_ratio,
                   fail.transient_cases[0].simulate.shafts[0].peak_transmitted_torque / 800);
  EXPECT_GT(fail.verdict.failures[0].worst_ratio, 1.0);
  // The normal-firing assessment is the same in both (T_Kmax of the steady state passes).
  EXPECT_TRUE(fail.assessment.pass());
}

TEST(TransientCases, BadInputExitsTwoWithThePath) {
  const auto check = [](const std::string& text, const std::string& path,
                        const std::string& expected) {
    const std::string file = write_temp("transient_case_bad.json", text);
    const testing::CommandResult r = testing::run_torsim("check " + file);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(path + ": expected " + expected), std::string::npos) << r.err;
  };
  check(step_scenario(1e5, "clutch"), "/analyses/transient_cases/0/kind",
        "one of \"ice\", \"short_circuit\", \"load_step\"");
  check(step_scenario(1e5, "load_step", "[1]"), "/analyses/transient_cases/0/events/0",
        "an index into \"events\" as written there, 0 to 0");
  check(step_scenario(1e5, "ice", "[0]"), "/analyses/transient_cases/0/ice",
        "the case's ice sequences");
  check(step_scenario(1e5, "short_circuit", "[0]"), "/analyses/transient_cases/0/events",
        "a reference to a built-in short-circuit event");
}

TEST(TransientCases, EventReferencesAreIndicesAsWritten) {
  // The loader keeps tabulated events first and built-in ones after them (Scenario::events); a
  // case names them by their place in `events` as written. The shipped short-circuit scenario
  // with a load step written after its fault: event 1 is the load step, event 0 the fault.
  json j = json::parse(
      testing::read_file(testing::source_dir() + "/scenarios/genset_6l_short_circuit.json"));
  j["events"].push_back(json::parse(
      R"({"disc": "generator_rotor", "start_s": 0.1, "time_s": [0, 0.01], "torque_nm": [0, -500]})"));
  j["analyses"]["transient_cases"].push_back(
      json::parse(R"({"name": "step", "kind": "load_step", "duration_s": 0.5, "events": [1]})"));
  const models::Scenario sc = testing::scenario_from_json(j.dump());
  const auto& cases = sc.analyses.transient_cases;
  ASSERT_EQ(cases.size(), 2u);
  ASSERT_EQ(cases[0].events.size(), 1u);
  ASSERT_EQ(cases[1].events.size(), 1u);
  EXPECT_TRUE(sc.events[cases[0].events[0]].short_circuit.has_value());
  EXPECT_FALSE(sc.events[cases[1].events[0]].short_circuit.has_value());
  EXPECT_EQ(sc.events[cases[1].events[0]].torque.back(), -500.0);
  // Default speed: the rated speed; all keys as given.
  EXPECT_DOUBLE_EQ(cases[1].speed, units::rpm_to_rad_per_s(1500));
  EXPECT_EQ(cases[1].path, "/analyses/transient_cases/1");
}

TEST(TransientCases, SweepOnTwoThreadsEqualsOne) {
  const fs::path dir = fs::path(::testing::TempDir()) / "transient_case_sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.json") << step_scenario(700);
  std::ofstream(dir / "sweep.json") << R"({"torsim_sweep": 1, "name": "step sweep",
    "scenario": "base.json", "transient_cases": true,
    "variations": [{"name": "k", "pointer": "/shafts/0/stiffness", "factors": [0.8, 1.0, 1.25]}]})";
  const engine::SweepPlan plan = engine::load_sweep((dir / "sweep.json").string());
  ASSERT_TRUE(plan.transient_cases);
  const auto run = [&](int threads) {
    engine::SweepOptions o;
    o.out_dir = (dir / fmt::format("t{}", threads)).string();
    o.write_outputs = engine::write_sweep_outputs;
    o.threads = threads;
    o.plots = false;
    engine::run_sweep(plan, o);
    return testing::read_file(o.out_dir + "/cases.json");
  };
  const std::string one = run(1), two = run(2);
  EXPECT_EQ(one, two);
  // Every case has its transient checks, named CASE/SHAFT; the base values' case (factor 1.0)
  // has the ratios of `run`'s case.
  const json cases = json::parse(one)["cases"];
  ASSERT_EQ(cases.size(), 3u);
  const engine::RunJobResults base = run_cases(step_scenario(700));
  for (const json& k : cases[1]["checks"]) {
    if (k["element"] != "step/s" || k["kind"] != "transient_tkmax") continue;
    EXPECT_NEAR(k["worst_ratio"].get<double>(), base.transient_cases[0].checks[0].check.worst_ratio,
                1e-12);
  }
  int transient = 0;
  for (const json& c : cases) {
    for (const json& k : c["checks"]) transient += k["element"] == "step/s" ? 1 : 0;
  }
  EXPECT_EQ(transient, 9);  // 3 cases × (T_Kmax, peak torque, M68 τ_T)
  // "transient_cases": true needs cases in the base scenario.
  json without = json::parse(step_scenario(700));
  without["analyses"].erase("transient_cases");
  std::ofstream(dir / "base_none.json") << without.dump();
  std::ofstream(dir / "sweep_none.json") << R"({"torsim_sweep": 1, "name": "none",
    "scenario": "base_none.json", "transient_cases": true})";
  try {
    engine::load_sweep((dir / "sweep_none.json").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/transient_cases: expected false"), std::string::npos)
        << e.what();
  }
  if (!std::getenv("TORSIM_KEEP_TEST_OUTPUT")) fs::remove_all(dir);
}

}  // namespace
}  // namespace torsim
