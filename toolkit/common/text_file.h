// Reading a whole file into a string: the one helper every reader of templates, specs, URDFs and
// manifests uses.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace landkit::common {

// The bytes of the file at `path`; nullopt if it cannot be opened or read (missing file, a
// directory, no permission).
std::optional<std::string> TryReadText(const std::filesystem::path& path);

// As TryReadText, but throws ConfigError("<path>: cannot open file") when it cannot.
std::string ReadText(const std::filesystem::path& path);

}  // namespace landkit::common
