#pragma once

#include <string>

namespace torsim {

/// Writes `text` to `path` through `path.tmp` and a rename (never a half-written file).
/// \throws InputError when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace torsim
