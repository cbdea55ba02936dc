#include "models/core/errors.hpp"

#include <cstdio>
#include <cstdlib>
#include <utility>

namespace torsim {

namespace {
std::string compose(const std::string& file, const std::string& path, const std::string& expected,
                    const std::string& found, const std::string& hint) {
  std::string m = file.empty() ? std::string("input") : file;
  m += ": ";
  m += path.empty() ? std::string("/") : path;
  m += ": expected ";
  m += expected;
  m += ", found ";
  m += found;
  if (!hint.empty()) {
    m += " (hint: ";
    m += hint;
    m += ")";
  }
  return m;
}
}  // namespace

InputError::InputError(std::string file, std::string json_path, std::string expected,
                       std::string found, std::string hint)
    : std::runtime_error(compose(file, json_path, expected, found, hint)),
      file_(std::move(file)),
      json_path_(json_path.empty() ? std::string("/") : std::move(json_path)),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

std::string render_option_text(const std::string& text,
                               const std::function<std::string(const std::string&)>& name) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t open = text.find('`', pos);
    const std::size_t close = open == std::string::npos ? open : text.find('`', open + 1);
    if (close == std::string::npos) {
      out += text.substr(pos);
      break;
    }
    out += text.substr(pos, open - pos);
    out += name(text.substr(open + 1, close - open - 1));
    pos = close + 1;
  }
  return out;
}

namespace {
std::string qualified(const std::string& options, const std::string& text) {
  return render_option_text(text, [&](const std::string& f) { return options + "." + f; });
}
}  // namespace

OptionProblem nested_option_problem(const std::string& prefix, OptionProblem problem) {
  const auto name = [&](const std::string& f) { return "`" + prefix + "." + f + "`"; };
  problem.field = prefix + "." + problem.field;
  problem.expected = render_option_text(problem.expected, name);
  problem.hint = render_option_text(problem.hint, name);
  return problem;
}

OptionError::OptionError(std::string options, OptionProblem problem)
    : InputError("analysis options", options + "." + problem.field,
                 qualified(options, problem.expected), problem.found,
                 qualified(options, problem.hint)),
      options_(std::move(options)),
      problem_(std::move(problem)) {}

InputError option_input_error(const OptionProblem& problem, const OptionSource& source,
                              const std::function<std::string(const std::string&)>& name) {
  return InputError(source.file, source.path, render_option_text(problem.expected, name),
                    problem.found, render_option_text(problem.hint, name));
}

namespace detail {
void assert_fail(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "torsim: internal error: assertion '%s' failed at %s:%d\n", condition, file,
               line);
  std::abort();
}
}  // namespace detail

}  // namespace torsim
