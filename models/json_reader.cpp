#include "models/json_reader.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "models/errors.hpp"

namespace torsim::models::json {

std::string Bound::describe(const char* what) const {
  std::string s = what;
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo) s += fmt::format(" {} {:g}", lo_open ? ">" : ">=", lo);
  if (has_lo && has_hi) s += " and";
  if (has_hi) s += fmt::format(" {} {:g}", hi_open ? "<" : "<=", hi);
  return s;
}

bool Bound::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

Bound any_number() {
  return {};
}
Bound positive() {
  return {0.0, true};
}
Bound non_negative() {
  return {0.0, false};
}
Bound closed(double lo, double hi) {
  return {lo, false, hi, false};
}
Bound half_open(double lo, double hi) {
  return {lo, false, hi, true};
}

std::string describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case Json::value_t::number_integer:
      return fmt::format("{}", value.get<std::int64_t>());
    case Json::value_t::number_unsigned:
      return fmt::format("{}", value.get<std::uint64_t>());
    case Json::value_t::number_float:
      return fmt::format("{}", value.get<double>());
    case Json::value_t::string: {
      std::string s = value.get<std::string>();
      if (s.size() > 40) {
        std::size_t cut = 37;  // back up to the start of a UTF-8 character
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
        s = s.substr(0, cut) + "...";
      }
      std::string out = "\"";
      for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(u));
        } else {
          out += c;
        }
      }
      return out + "\"";
    }
    case Json::value_t::array:
      return fmt::format("an array of {} element{}", value.size(), value.size() == 1 ? "" : "s");
    case Json::value_t::object:
      return "an object";
    default:
      return "an unsupported value";
  }
}

std::string child_path(const std::string& path, const std::string& key) {
  std::string escaped;
  for (char c : key) {
    if (c == '~') {
      escaped += "~0";
    } else if (c == '/') {
      escaped += "~1";
    } else {
      escaped += c;
    }
  }
  return path + "/" + escaped;
}

std::string child_path(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

namespace {

/// Tracks the JSON pointer of the value being parsed, so that syntax errors and
/// duplicate keys can name where they are.
class PathTracker {
 public:
  explicit PathTracker(const std::string& file) : file_(file) {}

  bool on_event(int depth, Json::parse_event_t event, const Json& parsed) {
    using E = Json::parse_event_t;
    switch (event) {
      case E::object_start:
        enter_value();
        check_depth(depth);
        frames_.push_back(Frame{false, 0, {}, {}});
        break;
      case E::array_start:
        enter_value();
        check_depth(depth);
        frames_.push_back(Frame{true, 0, {}, {}});
        break;
      case E::key: {
        Frame& f = frames_.back();
        const std::string key = parsed.get<std::string>();
        f.key = key;
        if (!f.keys.insert(key).second) {
          throw InputError(file_, path(), "each key at most once in an object",
                           fmt::format("key \"{}\" a second time", key));
        }
        break;
      }
      case E::value:
        enter_value();
        break;
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        break;
    }
    return true;
  }

  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        if (f.count > 0) p = child_path(p, f.count - 1);
      } else if (!f.keys.empty()) {
        p = child_path(p, f.key);
      }
    }
    return p;
  }

 private:
  struct Frame {
    bool is_array;
    std::size_t count;  // arrays: elements started so far
    std::string key;    // objects: the current key
    std::set<std::string> keys;
  };

  void enter_value() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().count;
  }
  void check_depth(int depth) const {
    if (depth >= kMaxDepth) {
      throw InputError(file_, path(), fmt::format("at most {} levels of nesting", kMaxDepth),
                       "deeper nesting");
    }
  }
  const std::string& file_;
  std::vector<Frame> frames_;
};

}  // namespace

Json parse_strict(const std::string& text, const std::string& file) {
  PathTracker tracker(file);
  try {
    return Json::parse(
        text,
        [&tracker](int depth, Json::parse_event_t event, Json& parsed) {
          return tracker.on_event(depth, event, parsed);
        },
        /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const Json::parse_error& e) {
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(file, tracker.path(), "valid JSON (RFC 8259, UTF-8)", what);
  } catch (const Json::out_of_range& e) {
    // A number beyond the range of a double ("1e999"): nlohmann refuses to store it.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(file, tracker.path(), "a finite number", what);
  }
}

void Value::fail(const std::string& expected, const std::string& hint) const {
  throw InputError(*file_, path_, expected, describe(*j_), hint);
}

double Value::number(const Bound& bound) const {
  if (!j_->is_number()) fail(bound.describe());
  const double v = j_->get<double>();
  if (!std::isfinite(v)) fail(bound.describe("a finite number"));
  if (!bound.contains(v)) fail(bound.describe());
  return v;
}

int Value::integer(int lo, int hi) const {
  const std::string expected = fmt::format("a whole number from {} to {}", lo, hi);
  if (!j_->is_number()) fail(expected);
  const double v = j_->get<double>();
  if (!std::isfinite(v) || v != std::floor(v) || v < lo || v > hi) fail(expected);
  return static_cast<int>(v);
}

std::string Value::string() const {
  if (!j_->is_string() || j_->get_ref<const std::string&>().empty()) fail("a non-empty string");
  return j_->get<std::string>();
}

bool Value::boolean() const {
  if (!j_->is_boolean()) fail("true or false");
  return j_->get<bool>();
}

std::vector<Value> Value::array(std::size_t min_size) const {
  if (!j_->is_array() || j_->size() < min_size) {
    fail(min_size == 0 ? std::string("an array")
                       : fmt::format("an array of at least {} element{}", min_size,
                                     min_size == 1 ? "" : "s"));
  }
  std::vector<Value> out;
  out.reserve(j_->size());
  for (std::size_t i = 0; i < j_->size(); ++i)
    out.emplace_back((*j_)[i], child_path(path_, i), *file_);
  return out;
}

std::vector<double> Value::number_array(const Bound& bound, std::size_t min_size) const {
  std::vector<double> out;
  for (const Value& v : array(min_size)) out.push_back(v.number(bound));
  return out;
}

Object::Object(const Value& v) : self_(v) {
  if (!v.json().is_object()) v.fail("an object");
}

Object::Object(const Value& v, std::initializer_list<const char*> allowed) : Object(v) {
  for (const char* k : allowed) known_.insert(k);
  finish();
}

bool Object::has(const std::string& key) const {
  return self_.json().contains(key);
}

Value Object::required(const std::string& key) const {
  known_.insert(key);
  if (!has(key)) {
    throw InputError(self_.file(), child_path(self_.path(), key),
                     fmt::format("the required key \"{}\"", key), "nothing");
  }
  return Value(self_.json().at(key), child_path(self_.path(), key), self_.file());
}

std::optional<Value> Object::optional(const std::string& key) const {
  known_.insert(key);
  if (!has(key)) return std::nullopt;
  return Value(self_.json().at(key), child_path(self_.path(), key), self_.file());
}

double Object::number(const std::string& key, const Bound& bound) const {
  return required(key).number(bound);
}

double Object::number_or(const std::string& key, double fallback, const Bound& bound) const {
  const auto v = optional(key);
  return v ? v->number(bound) : fallback;
}

std::optional<double> Object::optional_number(const std::string& key, const Bound& bound) const {
  const auto v = optional(key);
  if (!v) return std::nullopt;
  return v->number(bound);
}

std::string Object::string(const std::string& key) const {
  return required(key).string();
}

std::string Object::string_or(const std::string& key, const std::string& fallback) const {
  const auto v = optional(key);
  if (!v) return fallback;
  if (!v->json().is_string()) v->fail("a string");
  return v->json().get<std::string>();
}

bool Object::boolean_or(const std::string& key, bool fallback) const {
  const auto v = optional(key);
  return v ? v->boolean() : fallback;
}

int Object::integer_or(const std::string& key, int fallback, int lo, int hi) const {
  const auto v = optional(key);
  return v ? v->integer(lo, hi) : fallback;
}

void Object::finish() const {
  for (const auto& item : self_.json().items()) {
    if (known_.count(item.key()) == 0) {
      std::string list;
      for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw InputError(self_.file(), child_path(self_.path(), item.key()),
                       fmt::format("one of the keys {}", list),
                       fmt::format("unknown key \"{}\"", item.key()));
    }
  }
}

void Object::fail_key(const std::string& key, const std::string& expected,
                      const std::string& hint) const {
  if (has(key)) {
    Value(self_.json().at(key), child_path(self_.path(), key), self_.file()).fail(expected, hint);
  }
  throw InputError(self_.file(), child_path(self_.path(), key), expected, "nothing", hint);
}

}  // namespace torsim::models::json
