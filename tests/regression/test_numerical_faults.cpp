/// Numerical faults of the time domain: a CVODE failure is reported with the
/// simulated time, the speed, the state component that dominates the weighted local error (by
/// its scenario id) and a hint, exit 3; `torsim run` keeps what was finished (results.json with
/// "complete": false and the earlier stages, their CSVs complete).

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/analysis/time/time_domain.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/core/errors.hpp"
#include "models/input/scenario_loader.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;

CommandResult run(const std::string& args) {
  return testing::run_torsim(args);
}

std::string bench(const char* name) {
  return testing::source_dir() + "/bench/models/" + name;
}

/// The number after `key` in `text` (e.g. "t = 0.0123 s"), NaN when absent.
double number_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::stod(text.substr(at + key.size()));
}

/// The ids of every disc and shaft of a scenario file.
std::set<std::string> scenario_ids(const std::string& file) {
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::set<std::string> ids;
  for (const auto& d : j["discs"]) ids.insert(d["id"].get<std::string>());
  for (const auto& s : j["shafts"]) ids.insert(s["id"].get<std::string>());
  return ids;
}

/// Checks the parts every time-domain failure message has; returns the named component's id.
std::string expect_diagnosis(const std::string& message, const std::set<std::string>& ids) {
  EXPECT_NE(message.find("CV_TOO_MUCH_WORK"), std::string::npos) << message;
  EXPECT_NE(message.find("t = "), std::string::npos) << message;
  EXPECT_NE(message.find(" rpm"), std::string::npos) << message;
  EXPECT_NE(message.find("hint: raise"), std::string::npos) << message;
  // `vibratory angle|speed of disc "id"`, `... of node k of shaft "id"`, or (Craig–Bampton
  // reduced FE shafts) `modal coordinate|velocity of fixed-interface mode k (f Hz) of shaft "id"`.
  const std::regex named(
      "(vibratory (angle|speed) of (disc|node [0-9]+ of shaft)|modal (coordinate|velocity) of "
      "fixed-interface mode [0-9]+ \\([0-9.e+-]+ Hz\\) of shaft) \"([^\"]+)\"");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(message, m, named)) << message;
  if (m.empty()) return {};
  EXPECT_EQ(ids.count(m[5].str()), 1u) << m[5].str() << " is no id of the scenario";
  return m[5].str();
}

// --- the integrator layer ------------------------------------------------------------------

/// Two uncoupled oscillators, slow (states 0, 1: ω = 1) and fast (states 2, 3: ω = 50), with
/// equal tolerances: the local error of BDF, C·h^{q+1}·y^{(q+1)}, is ω^{q+1} times larger in the
/// fast pair, so it must be the one named.
class TwoOscillators : public integrators::OdeSystem {
 public:
  int size() const override { return 4; }
  void rhs(double, const double* y, double* ydot) override {
    ydot[0] = y[1];
    ydot[1] = -y[0];
    ydot[2] = y[3];
    ydot[3] = -2500.0 * y[2];
  }
  void jacobian(double, const double*, const integrators::JacobianWriter& set) override {
    set(0, 1, 1.0);
    set(1, 0, -1.0);
    set(2, 3, 1.0);
    set(3, 2, -2500.0);
  }
  std::string state_name(int i) const override { return i < 2 ? "slow pair" : "fast pair"; }
  std::string describe_time(double t) const override { return fmt_time(t); }
  static std::string fmt_time(double t) { return "phase " + std::to_string(t); }
};

TEST(IntegratorFaults, TooMuchWorkNamesTimeAndTheDominantComponent) {
  TwoOscillators system;
  integrators::IntegratorOptions o;
  o.relative_tolerance = 1e-8;
  o.absolute_tolerance = {1e-8, 1e-8, 1e-8, 1e-8};
  o.linear_solver = integrators::LinearSolverKind::kDense;
  o.max_steps = 200;  // the fast pair needs ~ 50/(2π) periods × tens of steps per time unit
  o.max_steps_source = "the test's limit";
  const std::vector<double> y0{1.0, 0.0, 1.0, 0.0};
  integrators::Integrator integrator(system, 0.0, y0, o);
  try {
    integrator.advance_to(100.0);
    FAIL() << "expected a NumericalError";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("CV_TOO_MUCH_WORK"), std::string::npos) << m;
    EXPECT_NE(m.find("limit of 200 steps"), std::string::npos) << m;
    EXPECT_NE(m.find("fast pair"), std::string::npos) << m;
    EXPECT_EQ(m.find("slow pair"), std::string::npos) << m;
    EXPECT_NE(m.find("hint: raise the test's limit"), std::string::npos) << m;
    // The time named is where the integration stopped (the integrator's time).
    EXPECT_NEAR(number_after(m, "t = "), integrator.time(), 1e-6 * (1 + integrator.time())) << m;
    EXPECT_NE(m.find("phase "), std::string::npos) << m;
  }
  EXPECT_GE(integrator.statistics().steps, 200);
  // The limit is for the whole integration: step() refuses after it as well.
  EXPECT_THROW(integrator.step(200.0), NumericalError);
}

// --- simulate and runup ----------------------------------------------------------------------

TEST(TimeDomainFaults, SimulateTooMuchWorkNamesSpeedAndComponent) {
  // 1500 rpm for 1 s needs ~ 5.5 k steps on genset6 (bench/README.md): 300 cannot do it.
  const CommandResult r =
      run("simulate " + bench("genset6.json") + " --speed-rpm 1500 --duration 1 --max-steps 300");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // nothing printed that was not computed
  expect_diagnosis(r.err, scenario_ids(bench("genset6.json")));
  EXPECT_NE(r.err.find("reference disc at 1500 rpm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hint: raise --max-steps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("limit of 300 steps"), std::string::npos) << r.err;
}

TEST(TimeDomainFaults, SimulateOnAnFeModelCanNameAnFeNodeOrDisc) {
  // The full FE model (its coordinates are discs and inner nodes) and the default Craig–Bampton
  // reduced one (discs and the line shaft's fixed-interface modes): both name a component.
  for (const char* reduction : {" --fe-reduction off", ""}) {
    const CommandResult r =
        run("simulate " + bench("shaftline80.json") +
            " --speed-rpm 1500 --duration 1 --max-steps 500 --json" + reduction);
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    expect_diagnosis(r.err, scenario_ids(bench("shaftline80.json")));
  }
}

TEST(TimeDomainFaults, RunupFailureNamesTheSpeedOfTheRampAtTheTimeOfFailure) {
  const CommandResult r =
      run("runup " + bench("genset6.json") + " --from 300 --to 1800 --rate 75 --max-steps 4000");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  expect_diagnosis(r.err, scenario_ids(bench("genset6.json")));
  // The speed named is the ramp's at the time named: 300 rpm + 75 rpm/s · t (to the 6
  // significant digits printed), and inside the ramp.
  const double t = number_after(r.err, "t = ");
  const double rpm = number_after(r.err, "reference disc at ");
  ASSERT_TRUE(std::isfinite(t) && std::isfinite(rpm)) << r.err;
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 20.0);
  EXPECT_NEAR(rpm, 300.0 + 75.0 * t, 1e-5 * rpm) << r.err;
}

TEST(TimeDomainFaults, ScenarioKeySetsTheLimitAndTheHintNamesIt) {
  std::ifstream in(bench("genset6.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  j["analyses"]["time_domain_max_steps"] = 300;
  const fs::path file = fs::path(::testing::TempDir()) /
                        ("torsim_faults_limit_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << j.dump();
  const CommandResult r =
      run("simulate " + file.string() + " --speed-rpm 1500 --duration 1 --json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("limit of 300 steps (analyses.time_domain_max_steps)"), std::string::npos)
      << r.err;
  // --max-steps overrides the scenario: 10⁶ steps are plenty for 1 s (about 5.5 k needed).
  const CommandResult ok = run("simulate " + file.string() +
                               " --speed-rpm 1500 --duration 1 --json --max-steps 1000000");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  fs::remove(file);
}

TEST(TimeDomainFaults, MalformedStepLimitIsAnInputError) {
  // analyses.time_domain_max_steps: an integer from 1 (docs/scenario-format.md).
  for (const char* bad : {"0", "-5", "2.5", "\"many\""}) {
    std::ifstream in(bench("genset6.json"));
    nlohmann::json j = nlohmann::json::parse(in);
    j["analyses"]["time_domain_max_steps"] = nlohmann::json::parse(bad);
    try {
      (void)models::parse_scenario(j.dump(), "limit.json");
      ADD_FAILURE() << "accepted time_domain_max_steps = " << bad;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("limit.json"), std::string::npos) << m;
      EXPECT_NE(m.find("/analyses/time_domain_max_steps"), std::string::npos) << m;
    }
  }
}

// --- torsim run: partial results are kept ------------------------------------------------------

TEST(RunFaults, TimeDomainFailureKeepsTheFrequencyDomainResultsAndFiles) {
  std::ifstream in(testing::source_dir() + "/scenarios/genset_6l.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["analyses"]["time_domain_max_steps"] = 200;
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("torsim_faults_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "scenario.json";
  std::ofstream(file) << j.dump();
  const fs::path out = dir / "out";
  const CommandResult r = run("run " + file.string() + " --out " + out.string() + " --no-plots");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  std::set<std::string> ids;
  for (const auto& d : j["discs"]) ids.insert(d["id"].get<std::string>());
  for (const auto& s : j["shafts"]) ids.insert(s["id"].get<std::string>());
  expect_diagnosis(r.err, ids);

  // results.json: incomplete, with the stages before the time domain and the failure in notes.
  const nlohmann::json res =
      nlohmann::json::parse(testing::read_file((out / "results.json").string()));
  EXPECT_FALSE(res["complete"].get<bool>());
  EXPECT_TRUE(res.contains("modes"));
  EXPECT_TRUE(res.contains("forced"));
  EXPECT_TRUE(res.contains("assessment"));
  EXPECT_FALSE(res.contains("simulate") && !res["simulate"].is_null());
  bool noted = false;
  for (const auto& n : res["notes"]) {
    noted = noted || n.get<std::string>().find("CV_TOO_MUCH_WORK") != std::string::npos;
  }
  EXPECT_TRUE(noted) << res["notes"].dump();

  // The earlier stages' CSVs: listed in results.json, present, and complete — every row has
  // the header's number of fields, the forced scan one row per speed of results.json.
  int csvs = 0;
  for (const auto& f : res["files"]) {
    const std::string name = f.get<std::string>();
    ASSERT_TRUE(fs::exists(out / name)) << name;
    if (name.size() < 4 || name.substr(name.size() - 4) != ".csv") continue;
    ++csvs;
    std::istringstream text(testing::read_file((out / name).string()));
    std::string line;
    ASSERT_TRUE(std::getline(text, line)) << name;
    const auto fields = std::count(line.begin(), line.end(), ',');
    int rows = 0;
    while (std::getline(text, line)) {
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << name << ": " << line;
      ++rows;
    }
    // The speed-scan tables: one row per speed of results.json (others may be empty tables,
    // e.g. no barred speed range).
    if (name.rfind("forced_", 0) == 0 || name.rfind("limit_", 0) == 0) {
      EXPECT_EQ(rows, static_cast<int>(res["forced"]["speeds_rpm"].size())) << name;
    }
    EXPECT_NE(name, "runup.csv");  // the failed stage wrote nothing
  }
  EXPECT_GT(csvs, 2);  // at least modes, Campbell and the forced scan
  EXPECT_TRUE(fs::exists(out / "forced_shafts.csv"));
  // No temporary file left behind (every file is written to a temporary name and renamed).
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  if (!std::getenv("TORSIM_KEEP_TEST_OUTPUT")) fs::remove_all(dir);
}

}  // namespace
}  // namespace torsim
