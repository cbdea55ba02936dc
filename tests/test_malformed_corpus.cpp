/// The malformed-scenario corpus (issue 6): every tests/malformed/NAME.json is rejected with
/// exactly the message in NAME.expected (the loader's or model builder's InputError, as
/// `torsim check` prints it after "torsim: error: "; the CLI turns it into exit code 2). Plus
/// generated hostile inputs: every prefix of a real scenario, 10 MB files, deep nesting.
// ctest-label: regression

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "models/errors.hpp"
#include "models/model.hpp"
#include "models/scenario_loader.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim::models {
namespace {

namespace fs = std::filesystem;

/// The InputError message for `text` read as file `name`, or "" when it is accepted.
std::string rejection(const std::string& text, const std::string& name) {
  try {
    (void)build_model(parse_scenario(text, name));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MalformedCorpus, EveryFileGivesItsExactMessage) {
  const fs::path dir = fs::path(testing::source_dir()) / "tests" / "malformed";
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    const std::string name = entry.path().filename().string();
    fs::path expected_path = entry.path();
    expected_path.replace_extension(".expected");
    ASSERT_TRUE(fs::exists(expected_path)) << name << " has no .expected file";
    std::string expected = testing::read_file(expected_path.string());
    while (!expected.empty() && expected.back() == '\n') expected.pop_back();
    EXPECT_EQ(rejection(testing::read_file(entry.path().string()), name), expected) << name;
  }
  EXPECT_GE(count, 18);  // the corpus as committed
}

TEST(MalformedCorpus, EveryPrefixOfARealScenarioIsRejected) {
  // Truncation anywhere: never a crash, never an accepted half file (except the whole file,
  // and prefixes that end after its last closing brace).
  const std::string text = testing::read_file(testing::source_dir() + "/scenarios/genset_6l.json");
  const std::size_t end = text.find_last_of('}');
  ASSERT_NE(end, std::string::npos);
  int rejected = 0;
  for (std::size_t n = 0; n < end; n += 7) {
    const std::string message = rejection(text.substr(0, n), "prefix.json");
    EXPECT_FALSE(message.empty()) << "prefix of " << n << " bytes accepted";
    if (!message.empty()) ++rejected;
  }
  EXPECT_GT(rejected, 100);
  EXPECT_EQ(rejection(text, "genset_6l.json"), "");
}

TEST(MalformedCorpus, TenMegabyteFilesAreRejected) {
  // 10 MB of nesting, of an unterminated string, and of a huge discs array of wrong items.
  const std::size_t size = 10u << 20;
  EXPECT_NE(rejection(std::string(size, '['), "deep.json").find("levels of nesting"),
            std::string::npos);
  EXPECT_NE(rejection("{\"torsim\": 1, \"name\": \"" + std::string(size, 'a'), "string.json")
                .find("expected valid JSON"),
            std::string::npos);
  std::string array = "{\"torsim\": 1, \"name\": \"m\", \"discs\": [";
  while (array.size() < size) array += "1, ";
  array += "1], \"shafts\": []}";
  EXPECT_NE(rejection(array, "array.json").find("/discs/0"), std::string::npos);
}

}  // namespace
}  // namespace torsim::models
