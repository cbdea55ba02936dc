#pragma once
/// \file
/// RFC 6901 JSON pointers ("/shafts/9/stiffness") into a parsed JSON document, for the sweep's
/// variations (docs/sweep.md). Tokens are separated by '/', "~1" stands for '/' and "~0" for
/// '~'; an array index is "0" or a decimal number without leading zeros (RFC 6901 §4).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace torsim::engine {

/// A parsed pointer: its reference tokens, unescaped.
struct JsonPointer {
  std::string text;                 ///< as written, e.g. "/shafts/9/stiffness".
  std::vector<std::string> tokens;  ///< unescaped, e.g. {"shafts", "9", "stiffness"}.
};

/// Parses a pointer (RFC 6901 §3): "" (the whole document) or '/'-prefixed tokens; '~' only in
/// "~0" and "~1". \throws InputError(file, path, ...) for anything else.
JsonPointer parse_json_pointer(const std::string& text, const std::string& file,
                               const std::string& path);

/// The value the pointer refers to (RFC 6901 §4), or nullptr when a token does not resolve;
/// `why` then says which token and why (for an error message).
const nlohmann::json* resolve_json_pointer(const nlohmann::json& doc, const JsonPointer& p,
                                           std::string& why);

/// The same for writing. With `create_member`, a last token naming a member that is missing
/// from an existing object creates it (null), as JSON Patch "add" (RFC 6902 §4.1) does.
nlohmann::json* resolve_json_pointer(nlohmann::json& doc, const JsonPointer& p, std::string& why,
                                     bool create_member);

}  // namespace torsim::engine
