/// \file
/// The bad-input checks the tests share (input_errors.hpp).

#include "tests/support/input_errors.hpp"

#include "tests/support/sample_models.hpp"

namespace torsim::testing {

namespace {
/// The file name scenario_from_json() and model_from_json() give in messages.
const std::string kFile = "test.json";
}  // namespace

std::string edited(const std::string& text, const std::function<void(nlohmann::json&)>& change) {
  nlohmann::json j = nlohmann::json::parse(text);
  change(j);
  return j.dump();
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

void check_error(const InputError& e, const std::string& file, const std::string& path,
                 const std::string& expected_part, const std::string& found_part) {
  SCOPED_TRACE(std::string("what(): ") + e.what());
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.json_path(), path);
  EXPECT_TRUE(contains(e.expected(), expected_part));
  EXPECT_TRUE(contains(e.found(), found_part));
  EXPECT_FALSE(e.expected().empty());
  EXPECT_FALSE(e.found().empty());
  const std::string head =
      file + ": " + path + ": expected " + e.expected() + ", found " + e.found();
  EXPECT_EQ(std::string(e.what()).substr(0, head.size()), head);
}

void expect_input_error(const std::function<void()>& load, const std::string& file,
                        const std::string& path, const std::string& expected_part,
                        const std::string& found_part) {
  try {
    load();
  } catch (const InputError& e) {
    check_error(e, file, path, expected_part, found_part);
    return;
  }
  ADD_FAILURE() << "no InputError was thrown";
}

void expect_rejected(const std::string& text, const std::string& path,
                     const std::string& expected_part, const std::string& found_part) {
  SCOPED_TRACE("scenario: " + text);
  expect_input_error([&] { (void)scenario_from_json(text); }, kFile, path, expected_part,
                     found_part);
}

void expect_model_rejected(const std::string& text, const std::string& path,
                           const std::string& expected_part, const std::string& found_part) {
  SCOPED_TRACE("scenario: " + text);
  EXPECT_NO_THROW((void)scenario_from_json(text)) << "the loader, not the builder, rejected it";
  expect_input_error([&] { (void)model_from_json(text); }, kFile, path, expected_part, found_part);
}

}  // namespace torsim::testing
