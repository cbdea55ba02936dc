/// `torsim import` and `torsim check --csv` end to end (docs/import.md, docs/cli.md): the table
/// of a shipped scenario imported back has its natural frequencies; bad tables and models a table
/// cannot hold exit 2 with row and column and write nothing; an existing scenario is replaced
/// only with --force.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::run_torsim;

/// A fresh directory unique to this process and test.
std::string work_dir(const std::string& test) {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("torsim_import_" + test + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::vector<double> frequencies(const std::string& scenario) {
  const CommandResult r = run_torsim("modes " + scenario + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<double> f;
  const nlohmann::json doc = nlohmann::json::parse(r.out);  // alive through the loop
  for (const nlohmann::json& m : doc.at("modes")) f.push_back(m.at("frequency_hz").get<double>());
  return f;
}

TEST(Import, TableOfAShippedScenarioImportsBackWithItsFrequencies) {
  // Both shipped chains: genset_6l (derived throw inertias and crank-throw stiffnesses) and
  // marine_propulsion (a reduction gear, referred to the engine speed). The imported chain has
  // the original's natural frequencies (the referred system's, models/referred.hpp).
  const std::string dir = work_dir("roundtrip");
  for (const char* name : {"genset_6l", "marine_propulsion"}) {
    const std::string scenario = testing::source_dir() + "/scenarios/" + name + ".json";
    const std::string table = dir + "/" + name + ".csv";
    const std::string imported = dir + "/" + name + ".json";
    const CommandResult check = run_torsim("check " + scenario + " --json --csv " + table);
    ASSERT_EQ(check.exit_code, 0) << check.err;
    EXPECT_EQ(nlohmann::json::parse(check.out).at("discs").size(),  // --json output as before
              nlohmann::json::parse(testing::read_file(scenario)).at("discs").size());
    const CommandResult r = run_torsim("import " + table + " --out " + imported + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("scenario"), imported);
    EXPECT_EQ(j.at("name"), name);  // the table's file name
    const std::vector<double> a = frequencies(scenario);
    const std::vector<double> b = frequencies(imported);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_NEAR(b[i], a[i], 1e-9 * a.back()) << name << " mode " << i + 1;
  }
}

TEST(Import, ExistingScenarioIsReplacedOnlyWithForce) {
  const std::string dir = work_dir("force");
  const std::string table = dir + "/t.csv";
  const std::string out = dir + "/s.json";
  std::ofstream(table) << "name,inertia_kgm2,damping_nms_per_rad,stiffness_to_next_nm_per_rad,"
                          "damping_to_next_nms_per_rad\na,1,0,1e6,0\nb,2,0,,\n";
  std::ofstream(out) << "keep me";
  const CommandResult r = run_torsim("import " + table + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(out + ": /: expected a scenario file that does not exist yet, found an "
                             "existing file (hint: give --force to replace it)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(testing::read_file(out), "keep me");
  const CommandResult f = run_torsim("import " + table + " --out " + out + " --force --name Rig");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(nlohmann::json::parse(testing::read_file(out)).at("name"), "Rig");
}

TEST(Import, BadTablesAndUnbuildableChainsWriteNothing) {
  const std::string dir = work_dir("bad");
  const std::string out = dir + "/s.json";
  const struct {
    const char* table;
    const char* message;
  } cases[] = {
      {"name,inertia_kgm2,stiffness_to_next_nm_per_rad\na,1,1e6\nb,x,\n",
       "t.csv: row 3, column inertia_kgm2: expected a number"},
      // A zero-inertia station held only by a viscous coupling: the table is well-formed, the
      // model is not (build_model's check, named at the scenario that would have been written).
      {"name,inertia_kgm2,stiffness_to_next_nm_per_rad,damping_to_next_nms_per_rad\n"
       "a,0,0,10\nb,1,,\n",
       "s.json: /discs/0"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir + "/t.csv") << c.table;
    const CommandResult r = run_torsim("import " + dir + "/t.csv --out " + out + " --json");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out + ".tmp"));
  }
}

TEST(Import, CheckCsvOfABranchedModelIsBadInputAndWritesNothing) {
  const std::string dir = work_dir("branched");
  const std::string scenario = dir + "/b.json";
  std::ofstream(scenario) << R"({"torsim": 1, "name": "branched",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 1},
              {"id": "d", "inertia": 1}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1e6},
               {"id": "ac", "from": "a", "to": "c", "stiffness": 1e6},
               {"id": "ad", "from": "a", "to": "d", "stiffness": 1e6}]})";
  const CommandResult r = run_torsim("check " + scenario + " --csv " + dir + "/b.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << "the table is checked before any output";
  EXPECT_NE(r.err.find(scenario + ": /shafts/2: expected a chain of stations joined by plain "
                                  "shafts (a mass-elastic table), found a branch"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir + "/b.csv"));
}

}  // namespace
}  // namespace torsim
