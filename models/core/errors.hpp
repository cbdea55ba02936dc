#pragma once
/// \file
/// The two kinds of failure a user can see (STYLE.md 7, 9). Both are caught only in main().

#include <stdexcept>
#include <string>

namespace torsim {

/// Bad input: a scenario or a command line that cannot be used. Exit code 2.
/// The message names the file, the JSON path, what was expected and what was found.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string json_path, std::string expected, std::string found,
             std::string hint = {});

  const std::string& file() const { return file_; }
  const std::string& json_path() const { return json_path_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }

 private:
  std::string file_;
  std::string json_path_;
  std::string expected_;
  std::string found_;
};

/// A numerical method failed on valid input (singular system, no convergence). Exit code 3.
/// The message says where (analysis, speed, element) and why.
class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error(what) {}
};

/// Programmer-error check, active in debug builds only (STYLE.md 7).
#ifndef NDEBUG
#define TORSIM_ASSERT(cond)                                                \
  do {                                                                     \
    if (!(cond)) ::torsim::detail::assert_fail(#cond, __FILE__, __LINE__); \
  } while (false)
#else
#define TORSIM_ASSERT(cond) \
  do {                      \
  } while (false)
#endif

namespace detail {
[[noreturn]] void assert_fail(const char* condition, const char* file, int line);
}  // namespace detail

}  // namespace torsim
