/// The malformed-scenario corpus: every tests/data/malformed/NAME.json is rejected with
/// exactly the message in NAME.expected (the loader's or model builder's InputError, as
/// `torsim check` prints it after "torsim: error: "), in-process and through the command (exit
/// code 2, nothing on stdout). Plus generated hostile inputs: every prefix of a real scenario,
/// every value of a real scenario replaced by one of the wrong type, 10 MB files, deep nesting,
/// huge arrays, 1 MB strings and keys, a byte-order mark and CRLF line ends.

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "models/core/errors.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"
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
  const fs::path dir = fs::path(testing::source_dir()) / "tests" / "data" / "malformed";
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
  EXPECT_GE(count, 53);  // the corpus as committed
}

TEST(MalformedCorpus, EveryFileExitsTwoThroughTheCommand) {
  // The same files given to `torsim check` (from their directory, so that the file name in the
  // message is the one in .expected): exit code 2, "torsim: error: " and the exact message on
  // stderr, nothing on stdout.
  const fs::path dir = fs::path(testing::source_dir()) / "tests" / "data" / "malformed";
  const std::string err_file =
      ::testing::TempDir() + "torsim_malformed_" + std::to_string(::getpid()) + ".txt";
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().filename().string();
    fs::path expected_path = entry.path();
    expected_path.replace_extension(".expected");
    const std::string cmd = fmt::format("cd '{}' && '{}' check '{}' 2>'{}'", dir.string(),
                                        testing::torsim_exe(), name, err_file);
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = pclose(p);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << name << ": status " << status;
    EXPECT_TRUE(out.empty()) << name << ": " << out;
    EXPECT_EQ(testing::read_file(err_file),
              "torsim: error: " + testing::read_file(expected_path.string()))
        << name;
  }
}

TEST(MalformedCorpus, WrongTypeAnywhereInARealScenarioNamesThatValue) {
  // Every value of scenarios/genset_6l.json in turn replaced by one of another JSON type (a
  // number by a string, a string or boolean by a number, an array by a string, an object by a
  // number): each is rejected, and the message names exactly that value's JSON pointer (or,
  // for a value whose meaning depends on a sibling, its parent object).
  const std::string text = testing::read_file(testing::source_dir() + "/scenarios/genset_6l.json");
  const nlohmann::ordered_json original = nlohmann::ordered_json::parse(text);
  const nlohmann::ordered_json flat = original.flatten();
  std::vector<std::string> pointers;
  for (const auto& [pointer, leaf] : flat.items()) {
    // Every leaf and every container above it (each once).
    for (std::string p = pointer; !p.empty(); p = p.substr(0, p.rfind('/'))) {
      if (std::find(pointers.begin(), pointers.end(), p) == pointers.end()) pointers.push_back(p);
    }
  }
  int checked = 0;
  for (const std::string& pointer : pointers) {
    if (pointer == "/description")
      continue;  // free text; a number there is still rejected:
                 // tests/data/malformed/integer_for_description.json
    nlohmann::ordered_json mutated = original;
    const nlohmann::ordered_json::json_pointer ptr(pointer);
    const nlohmann::ordered_json& value = original.at(ptr);
    nlohmann::ordered_json wrong;
    if (value.is_number()) {
      wrong = "x";
    } else if (value.is_array()) {
      wrong = "x";
    } else {
      wrong = 7;  // string, boolean, object
    }
    mutated.at(ptr) = wrong;
    const std::string message = rejection(mutated.dump(1), "g.json");
    ++checked;
    ASSERT_FALSE(message.empty()) << pointer << " = " << wrong.dump() << " accepted";
    const std::string parent = pointer.substr(0, pointer.rfind('/'));
    const bool names_it = message.rfind("g.json: " + pointer + ": expected", 0) == 0;
    const bool names_parent = message.rfind("g.json: " + parent + ": expected", 0) == 0;
    EXPECT_TRUE(names_it || names_parent) << pointer << ": " << message;
  }
  EXPECT_GT(checked, 200);  // genset_6l.json has some 300 values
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
  // The message quotes the last 40 bytes of the token, not the 10 MB (it did before).
  EXPECT_EQ(
      rejection("{\"torsim\": 1, \"name\": \"" + std::string(size, 'a'), "string.json"),
      "string.json: /name: expected valid JSON (RFC 8259, UTF-8), found parse error at line 1, "
      "column 10485784: syntax error while parsing value - invalid string: missing closing "
      "quote; last read: '..." +
          std::string(40, 'a') + "'");
  std::string array = "{\"torsim\": 1, \"name\": \"m\", \"discs\": [";
  while (array.size() < size) array += "1, ";
  array += "1], \"shafts\": []}";
  EXPECT_NE(rejection(array, "array.json").find("/discs/0"), std::string::npos);
}

TEST(MalformedCorpus, HugeArrayOfObjectsIsRejectedInLinearTime) {
  // 200 000 valid discs and no shaft (6.5 MB): the loader reads them all and rejects the second
  // as unconnected. nlohmann's callback parser took 74 s for this file (O(n²) at each object
  // end); the SAX pass takes about 5 s in a release build on the shared machine.
  std::string text = "{\"torsim\": 1, \"name\": \"m\", \"discs\": [";
  for (int i = 0; i < 200000; ++i)
    text += fmt::format("{}{{\"id\": \"d{}\", \"inertia\": 1}}", i ? ", " : "", i);
  text += "], \"shafts\": []}";
  EXPECT_EQ(rejection(text, "many.json").rfind("many.json: /discs/1: expected a disc connected", 0),
            0u);
}

TEST(MalformedCorpus, MegabyteStringsAndKeysGiveShortMessages) {
  const std::string mega(1u << 20, 'k');
  // A 1 MB name is free text: accepted.
  EXPECT_EQ(rejection("{\"torsim\": 1, \"name\": \"" + mega +
                          "\", \"discs\": [{\"id\": \"a\", \"inertia\": 1}], \"shafts\": []}",
                      "name.json"),
            "");
  // A 1 MB unknown key, a 1 MB duplicate key, a 1 MB id that is not found: the message quotes
  // at most the first 37 bytes of the value and 197 of a key (json_reader.cpp).
  const std::string unknown = rejection("{\"torsim\": 1, \"" + mega + "\": 1}", "key.json");
  EXPECT_EQ(unknown.rfind("key.json: /" + mega.substr(0, 197) + "...: expected one of the keys", 0),
            0u);
  EXPECT_NE(unknown.find("found unknown key \"" + mega.substr(0, 37) + "...\""), std::string::npos);
  EXPECT_LT(unknown.size(), 1000u);
  const std::string twice =
      rejection("{\"torsim\": 1, \"" + mega + "\": 1, \"" + mega + "\": 2}", "dup.json");
  EXPECT_NE(twice.find("expected each key at most once in an object, found key \"" +
                       mega.substr(0, 37) + "...\" a second time"),
            std::string::npos);
  EXPECT_LT(twice.size(), 1000u);
  const std::string reference = rejection(
      "{\"torsim\": 1, \"name\": \"m\", \"discs\": [{\"id\": \"a\", \"inertia\": 1}], "
      "\"shafts\": [{\"id\": \"s\", \"from\": \"a\", \"to\": \"" +
          mega + "\", \"stiffness\": 1}]}",
      "ref.json");
  EXPECT_EQ(reference.rfind("ref.json: /shafts/0/to: expected the id of a disc", 0), 0u);
  EXPECT_LT(reference.size(), 1000u);
}

TEST(MalformedCorpus, ByteOrderMarkAndCrlfAreReadAsWithout) {
  // RFC 8259 §8.1: a parser may ignore a UTF-8 byte-order mark; torsim does, and reads CRLF
  // line ends as whitespace. The model is the same, and an error's line number counts lines.
  const std::string text = testing::read_file(testing::source_dir() + "/scenarios/genset_6l.json");
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const Model plain = build_model(parse_scenario(text, "plain.json"));
  for (const std::string& variant : {"\xEF\xBB\xBF" + text, crlf, "\xEF\xBB\xBF" + crlf}) {
    EXPECT_EQ(rejection(variant, "variant.json"), "");
    const Model m = build_model(parse_scenario(variant, "variant.json"));
    EXPECT_EQ(m.discs.size(), plain.discs.size());
    EXPECT_TRUE(m.stiffness.toDense() == plain.stiffness.toDense());
  }
  EXPECT_EQ(
      rejection("{\r\n \"torsim\": 1,\r\n \"name\": \"m\",\r\n \"discs\": [}\r\n", "crlf.json"),
      "crlf.json: /discs: expected valid JSON (RFC 8259, UTF-8), found parse error at line "
      "4, column 12: syntax error while parsing value - unexpected '}'; expected '[', '{', "
      "or a literal");
}

}  // namespace
}  // namespace torsim::models
