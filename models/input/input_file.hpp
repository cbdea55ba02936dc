#pragma once
/// \file
/// Reading an input file (scenario, sweep file, mass-elastic table) whole, with one size limit.

#include <cstddef>
#include <string>

namespace torsim::models {

/// Largest input file accepted [bytes]; larger files are rejected before parsing.
inline constexpr std::size_t kMaxScenarioBytes = 64u * 1024u * 1024u;

/// The whole text of the file at `path`; `what` names it in messages ("scenario file"),
/// `location` is the path within the file that the messages name ("/" for JSON files).
/// \throws InputError when it cannot be opened or read, or is larger than kMaxScenarioBytes.
std::string read_input_file(const std::string& path, const char* what,
                            const std::string& location = "/");

}  // namespace torsim::models
