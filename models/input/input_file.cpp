/// \file
/// Reading an input file whole (input_file.hpp).

#include "models/input/input_file.hpp"

#include <fstream>

#include <fmt/format.h>

#include "models/core/errors.hpp"

namespace torsim::models {

std::string read_input_file(const std::string& path, const char* what,
                            const std::string& location) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, location, fmt::format("a readable {}", what), "none (cannot open it)");
  }
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(in.tellg());
  if (size < 0)
    throw InputError(path, location, fmt::format("a readable {}", what), "a read error");
  if (static_cast<std::size_t>(size) > kMaxScenarioBytes) {
    throw InputError(path, location,
                     fmt::format("a {} of at most {} MiB", what, kMaxScenarioBytes >> 20),
                     fmt::format("{} bytes", size));
  }
  in.seekg(0, std::ios::beg);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) throw InputError(path, location, fmt::format("a readable {}", what), "a read error");
  return text;
}

}  // namespace torsim::models
