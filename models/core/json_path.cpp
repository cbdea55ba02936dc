#include "models/core/json_path.hpp"

namespace torsim::models::json {

std::string child_path(const std::string& path, const std::string& key) {
  // A key longer than any id (a hostile 1 MB key) is cut, so that messages stay readable.
  constexpr std::size_t kLongestKey = 200;
  std::string cut = key;
  if (cut.size() > kLongestKey) {
    std::size_t at = kLongestKey - 3;  // back up to the start of a UTF-8 character
    while (at > 0 && (static_cast<unsigned char>(cut[at]) & 0xC0) == 0x80) --at;
    cut = cut.substr(0, at) + "...";
  }
  std::string escaped;
  for (char c : cut) {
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

}  // namespace torsim::models::json
