#pragma once
/// \file
/// The two kinds of failure a user can see (STYLE.md 7, 9). Both are caught only in main().

#include <functional>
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

/// What is wrong with one field of an analysis's options struct (SimulateOptions, RunupOptions,
/// TimeDomainOptions, ...), as its validate() returns it: pure data, no flag or scenario key, so
/// that each caller names the field its own way (OptionError for a library caller; engine/app
/// maps it to a command-line flag, engine/jobs to a scenario key).
///
/// `expected` and `hint` may name other fields of the same struct (or the field itself) as
/// `field` between backquotes, e.g. "a speed > 0 rpm other than `from`"; a caller renders
/// them with render_option_text(). `found` is verbatim.
struct OptionProblem {
  std::string field;  ///< the failing field, relative to its struct, e.g. "duration".
  std::string expected;
  std::string found;
  std::string hint;  ///< empty: none.
};

/// `text` with every `field` (between backquotes) replaced by name(field).
std::string render_option_text(const std::string& text,
                               const std::function<std::string(const std::string&)>& name);

/// `problem` of a struct nested as `prefix` (e.g. "time_domain") in another: its field and
/// the fields its texts name prefixed with "prefix.".
OptionProblem nested_option_problem(const std::string& prefix, OptionProblem problem);

/// A bad analysis option, as a library caller sees it: an InputError of file "analysis options"
/// whose path is the struct and field, e.g. "SimulateOptions.duration"; fields named in the
/// texts are qualified the same way. Exit code 2, like every InputError.
class OptionError : public InputError {
 public:
  /// \param options the struct that holds the field, e.g. "SimulateOptions".
  OptionError(std::string options, OptionProblem problem);

  const std::string& options() const { return options_; }
  const OptionProblem& problem() const { return problem_; }

 private:
  std::string options_;
  OptionProblem problem_;
};

/// Where a caller took an option's value from (a command-line flag, a scenario key): the file
/// and path that the InputError about it names.
struct OptionSource {
  std::string file;  ///< e.g. "command line" or the scenario's file.
  std::string path;  ///< e.g. "--duration" or "/analyses/runup_rate_rpm_per_s".
};

/// The InputError of `problem` at `source`, the fields named in its texts rendered by `name`
/// (e.g. as their flags): how engine/app and engine/jobs report a validate() problem.
InputError option_input_error(const OptionProblem& problem, const OptionSource& source,
                              const std::function<std::string(const std::string&)>& name);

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
