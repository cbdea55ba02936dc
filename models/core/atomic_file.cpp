#include "models/core/atomic_file.hpp"

#include <filesystem>
#include <fstream>
#include <system_error>

#include "models/core/errors.hpp"

namespace torsim {

namespace fs = std::filesystem;

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw InputError(path, "", "a writable output file", "it cannot be written",
                       "check the --out directory and the free disk space");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, "", "a writable output file", "it cannot be renamed into place");
  }
}

}  // namespace torsim
