#include "toolkit/common/text_file.h"

#include <fstream>
#include <sstream>
#include <system_error>

#include "toolkit/common/error.h"

namespace landkit::common {

std::optional<std::string> TryReadText(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return std::move(text).str();
}

std::string ReadText(const std::filesystem::path& path) {
  std::optional<std::string> text = TryReadText(path);
  if (!text) throw ConfigError(path.string() + ": cannot open file");
  return std::move(*text);
}

}  // namespace landkit::common
