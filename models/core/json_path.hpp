#pragma once

/// JSON pointers (RFC 6901) as the text of error messages: every layer that names a scenario
/// key in an InputError builds its path with these, without seeing any JSON.

#include <cstddef>
#include <string>

namespace torsim::models::json {

/// Appends an object key or array index to a JSON pointer, escaping '~' and '/'.
std::string child_path(const std::string& path, const std::string& key);
std::string child_path(const std::string& path, std::size_t index);

}  // namespace torsim::models::json
