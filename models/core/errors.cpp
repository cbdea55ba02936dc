#include "models/core/errors.hpp"

#include <cstdio>
#include <cstdlib>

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

namespace detail {
void assert_fail(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "torsim: internal error: assertion '%s' failed at %s:%d\n", condition, file,
               line);
  std::abort();
}
}  // namespace detail

}  // namespace torsim
