#include "models/input/json_reader.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "models/core/errors.hpp"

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

namespace {

/// `text` with every byte that is not part of a well-formed UTF-8 sequence (RFC 3629: no
/// overlong forms, no surrogates, at most U+10FFFF) written as \xNN: nlohmann's message quotes
/// the bytes it last read, and an error message must itself be valid text.
std::string printable_utf8(const std::string& text) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t n = 0;              // continuation bytes
    unsigned lo = 0x80, hi = 0xBF;  // range of the first continuation byte
    if (b < 0x80) {
      n = 0;
    } else if (b >= 0xC2 && b <= 0xDF) {
      n = 1;
    } else if (b >= 0xE0 && b <= 0xEF) {
      n = 2;
      if (b == 0xE0) lo = 0xA0;
      if (b == 0xED) hi = 0x9F;
    } else if (b >= 0xF0 && b <= 0xF4) {
      n = 3;
      if (b == 0xF0) lo = 0x90;
      if (b == 0xF4) hi = 0x8F;
    } else {
      n = std::string::npos;
    }
    // All n continuation bytes present (at i + 1 .. i + n), the first in [lo, hi].
    bool ok = n != std::string::npos && i + n < text.size();
    for (std::size_t k = 1; ok && k <= n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      ok = k == 1 ? (c >= lo && c <= hi) : (c >= 0x80 && c <= 0xBF);
    }
    if (ok) {
      out.append(text, i, n + 1);
      i += n + 1;
    } else {
      out += fmt::format("\\x{:02X}", static_cast<unsigned>(b));
      ++i;
    }
  }
  return out;
}

/// A SAX handler (nlohmann's sax_parse interface) that tracks the JSON pointer of the value
/// being parsed, so that syntax errors, duplicate keys and too deep nesting can name where they
/// are, and hands every event, once it passed these checks, to nlohmann's own DOM builder (the
/// handler of Json::parse without a callback), so one pass reads the text and builds the
/// document (the former second pass, a plain Json::parse, was 0.49 M of the 2.7 M
/// instructions of `torsim check genset6`). Not nlohmann's callback parser: it scans the parent
/// container at every object end, O(n²) for an array of n objects (200 000 discs
/// took 74 s); this pass is linear.
class PathTracker {
 public:
  PathTracker(const std::string& file, Json& document) : file_(file), dom_(document, true) {}

  bool null() { return value() && dom_.null(); }
  bool boolean(bool v) { return value() && dom_.boolean(v); }
  bool number_integer(Json::number_integer_t v) { return value() && dom_.number_integer(v); }
  bool number_unsigned(Json::number_unsigned_t v) { return value() && dom_.number_unsigned(v); }
  bool number_float(Json::number_float_t v, const Json::string_t& text) {
    return value() && dom_.number_float(v, text);
  }
  bool string(Json::string_t& v) { return value() && dom_.string(v); }
  bool binary(Json::binary_t& v) { return value() && dom_.binary(v); }
  bool start_object(std::size_t n) { return start(false) && dom_.start_object(n); }
  bool start_array(std::size_t n) { return start(true) && dom_.start_array(n); }
  bool end_object() { return end() && dom_.end_object(); }
  bool end_array() { return end() && dom_.end_array(); }
  bool key(Json::string_t& key) {
    Frame& f = frames_.back();
    f.key = key;
    if (!f.keys.insert(key).second) {
      throw InputError(file_, path(), "each key at most once in an object",
                       fmt::format("key {} a second time", describe(Json(key))));
    }
    return dom_.key(key);
  }
  bool parse_error(std::size_t, const std::string& last_token,
                   const nlohmann::detail::exception& e) {
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    // It quotes the whole token it last read ("last read: '...'"), 10 MB for an unterminated
    // 10 MB string: keep its last kTokenTail bytes, where the error is.
    constexpr std::size_t kTokenTail = 40;
    if (last_token.size() > kTokenTail) {
      const auto at = what.find(last_token);
      if (at != std::string::npos) {
        std::size_t cut = last_token.size() - kTokenTail;  // forward to a UTF-8 character start
        while (cut < last_token.size() &&
               (static_cast<unsigned char>(last_token[cut]) & 0xC0) == 0x80) {
          ++cut;
        }
        what.replace(at, last_token.size(), "..." + last_token.substr(cut));
      }
    }
    // 406: a number beyond the range of a double ("1e999"), which nlohmann refuses to store.
    if (e.id == 406) throw InputError(file_, path(), "a finite number", what);
    throw InputError(file_, path(), "valid JSON (RFC 8259, UTF-8)", printable_utf8(what));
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

  bool value() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().count;
    return true;
  }
  bool start(bool is_array) {
    value();
    if (frames_.size() >= static_cast<std::size_t>(kMaxDepth)) {
      throw InputError(file_, path(), fmt::format("at most {} levels of nesting", kMaxDepth),
                       "deeper nesting");
    }
    frames_.push_back(Frame{is_array, 0, {}, {}});
    return true;
  }
  bool end() {
    frames_.pop_back();
    return true;
  }
  const std::string& file_;
  std::vector<Frame> frames_;
  nlohmann::detail::json_sax_dom_parser<Json> dom_;
};

}  // namespace

Json parse_strict(const std::string& text, const std::string& file) {
  // One pass: syntax, duplicate keys and depth, with the JSON pointer of any error (throws),
  // and the document.
  Json document;
  PathTracker tracker(file, document);
  (void)Json::sax_parse(text, &tracker, Json::input_format_t::json, /*strict=*/true,
                        /*ignore_comments=*/false);
  return document;
}

void Value::fail(const std::string& expected, const std::string& hint) const {
  throw InputError(*file_, path_, expected, describe(*j_), hint);
}

double Value::number(const Bound& bound) const {
  if (!j_->is_number()) fail(bound.describe());
  const double v = j_->get<double>();
  if (!std::isfinite(v)) fail(bound.describe("a finite number"));
  if (!bound.contains(v)) fail(bound.describe());
  // A subnormal number (0 < |v| < 2.2e-308) is no physical quantity and overflows what it
  // divides (a subnormal inertia gives ω² = inf).
  if (v != 0 && std::abs(v) < std::numeric_limits<double>::min()) {
    fail(bound.describe("a number") + " of magnitude 0 or >= 2.2e-308 (not subnormal)");
  }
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
                       fmt::format("unknown key {}", describe(Json(item.key()))));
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
