#include "models/input/json_pointer.hpp"

#include <fmt/format.h>

#include "models/core/errors.hpp"

namespace torsim::engine {

namespace {

/// RFC 6901 §4: an array index is "0" or digits without a leading zero.
bool array_index(const std::string& token, std::size_t& index) {
  if (token.empty() || token.size() > 18) return false;
  if (token.size() > 1 && token[0] == '0') return false;
  std::size_t v = 0;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  index = v;
  return true;
}

/// Shared walk for const and non-const documents.
template <class J>
J* walk(J& doc, const JsonPointer& p, std::string& why, bool create_member) {
  J* at = &doc;
  std::string so_far;
  for (std::size_t t = 0; t < p.tokens.size(); ++t) {
    const std::string& token = p.tokens[t];
    const bool last = t + 1 == p.tokens.size();
    if (at->is_object()) {
      auto it = at->find(token);
      if (it == at->end()) {
        if constexpr (!std::is_const_v<J>) {
          if (last && create_member) {
            at = &(*at)[token];
            return at;
          }
        }
        why =
            fmt::format("{} has no member \"{}\"", so_far.empty() ? "the document" : so_far, token);
        return nullptr;
      }
      at = &*it;
    } else if (at->is_array()) {
      std::size_t index = 0;
      if (!array_index(token, index)) {
        why = fmt::format("{} is an array, \"{}\" is not an index", so_far, token);
        return nullptr;
      }
      if (index >= at->size()) {
        why =
            fmt::format("{} has {} elements, index {} is past its end", so_far, at->size(), index);
        return nullptr;
      }
      at = &(*at)[index];
    } else {
      why = fmt::format("{} is a {}, it has no member \"{}\"", so_far, at->type_name(), token);
      return nullptr;
    }
    so_far += "/";
    for (char c : token)
      so_far += c == '~' ? std::string("~0") : c == '/' ? "~1" : std::string(1, c);
  }
  return at;
}

}  // namespace

JsonPointer parse_json_pointer(const std::string& text, const std::string& file,
                               const std::string& path) {
  const char* expected = "a JSON pointer (RFC 6901), e.g. \"/shafts/9/stiffness\"";
  JsonPointer p;
  p.text = text;
  if (text.empty()) return p;
  if (text[0] != '/') throw InputError(file, path, expected, fmt::format("\"{}\"", text));
  std::string token;
  for (std::size_t i = 1; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '/') {
      p.tokens.push_back(token);
      token.clear();
    } else if (text[i] == '~') {
      if (i + 1 < text.size() && (text[i + 1] == '0' || text[i + 1] == '1')) {
        token += text[i + 1] == '0' ? '~' : '/';
        ++i;
      } else {
        throw InputError(file, path, expected, fmt::format("\"{}\"", text),
                         "'~' must be followed by 0 ('~') or 1 ('/')");
      }
    } else {
      token += text[i];
    }
  }
  return p;
}

const nlohmann::json* resolve_json_pointer(const nlohmann::json& doc, const JsonPointer& p,
                                           std::string& why) {
  return walk(doc, p, why, false);
}

nlohmann::json* resolve_json_pointer(nlohmann::json& doc, const JsonPointer& p, std::string& why,
                                     bool create_member) {
  return walk(doc, p, why, create_member);
}

}  // namespace torsim::engine
