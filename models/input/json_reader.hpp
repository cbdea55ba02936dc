#pragma once
/// \file
/// Strict reading of JSON objects with JSON-pointer paths in every error (STYLE.md 8).
/// Used only at the scenario boundary; nothing past models/ sees JSON.

#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/core/json_path.hpp"

namespace torsim::models::json {

using Json = nlohmann::json;

/// Allowed interval of a number; open or closed at either end.
struct Bound {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = false;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = false;
  /// "a number > 0", "a number >= 0 and < 1", ...
  std::string describe(const char* what = "a number") const;
  bool contains(double v) const;
};
Bound any_number();
Bound positive();
Bound non_negative();
Bound closed(double lo, double hi);
Bound half_open(double lo, double hi);  ///< [lo, hi)

/// Short description of a JSON value for "found ..." (numbers with full precision,
/// strings quoted and truncated).
std::string describe(const Json& value);

/// Parses text strictly: syntax errors, duplicate keys and nesting deeper than
/// kMaxDepth are InputErrors naming the file, line, column and JSON path.
Json parse_strict(const std::string& text, const std::string& file);
inline constexpr int kMaxDepth = 64;

/// A JSON value with its path; the typed accessors throw InputError on mismatch.
class Value {
 public:
  Value(const Json& j, std::string path, const std::string& file)
      : j_(&j), path_(std::move(path)), file_(&file) {}

  const Json& json() const { return *j_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }

  [[noreturn]] void fail(const std::string& expected, const std::string& hint = {}) const;

  double number(const Bound& bound = any_number()) const;
  /// An integral number (2 and 2.0 both accepted) within [lo, hi].
  int integer(int lo, int hi) const;
  std::string string() const;  ///< a non-empty string
  bool boolean() const;
  /// Checks it is an array and returns its elements with their paths.
  std::vector<Value> array(std::size_t min_size = 0) const;
  std::vector<double> number_array(const Bound& bound, std::size_t min_size = 1) const;

 private:
  const Json* j_;
  std::string path_;
  const std::string* file_;
};

/// An object whose keys are read at most once; finish() rejects any key not read.
class Object {
 public:
  explicit Object(const Value& v);
  /// Also rejects at once any key not in `allowed`, listing all of them (so that a
  /// misspelt key is reported as such before any rule about the keys that are there).
  Object(const Value& v, std::initializer_list<const char*> allowed);

  const Value& self() const { return self_; }
  bool has(const std::string& key) const;
  /// Marks the key as known and returns it; fails when it is missing.
  Value required(const std::string& key) const;
  std::optional<Value> optional(const std::string& key) const;

  double number(const std::string& key, const Bound& bound) const;
  double number_or(const std::string& key, double fallback, const Bound& bound) const;
  std::optional<double> optional_number(const std::string& key, const Bound& bound) const;
  std::string string(const std::string& key) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  int integer_or(const std::string& key, int fallback, int lo, int hi) const;

  /// Call after reading every key: unknown keys are errors listing the known ones.
  void finish() const;
  /// Fails for `key` with the given expectation (the value found is described).
  [[noreturn]] void fail_key(const std::string& key, const std::string& expected,
                             const std::string& hint = {}) const;

 private:
  Value self_;
  mutable std::set<std::string> known_;
};

}  // namespace torsim::models::json
