#include "toolkit/common/manifest.h"

#include <chrono>
#include <ctime>
#include <fstream>
#include <system_error>

#include "toolkit/common/build_info.h"
#include "toolkit/common/error.h"

namespace landkit::common {

std::string UtcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);  // reentrant: no shared static buffer
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Manifest MakeManifest(const std::string& command, const std::vector<std::string>& command_line) {
  Manifest m;
  m.command = command;
  m.command_line = command_line;
  std::error_code ec;
  const std::filesystem::path cwd = std::filesystem::current_path(ec);
  m.working_directory = ec ? std::string("unknown") : cwd.string();
  m.started_utc = UtcTimestamp();
  m.versions.emplace_back("landkit", GetBuildInfo().landkit_version);
  for (auto& v : CommonLibraryVersions()) m.versions.push_back(std::move(v));
  return m;
}

nlohmann::ordered_json ManifestToJson(const Manifest& manifest) {
  const BuildInfo build = GetBuildInfo();
  nlohmann::ordered_json j;
  j["format_version"] = kManifestFormatVersion;
  j["command"] = manifest.command;
  j["command_line"] = manifest.command_line;
  j["working_directory"] = manifest.working_directory;
  j["started_utc"] = manifest.started_utc;
  j["git_revision"] = build.git_revision;
  j["build"] = {{"type", build.build_type},
                {"compiler", build.compiler},
                {"source_dir", build.source_dir}};
  if (manifest.seed) {
    j["seed"] = *manifest.seed;
  } else {
    j["seed"] = nullptr;
  }
  j["config"] = nlohmann::ordered_json(manifest.config);
  nlohmann::ordered_json timings = nlohmann::ordered_json::object();
  for (const auto& [name, seconds] : manifest.timings_s) timings[name] = seconds;
  j["timings_s"] = timings;
  nlohmann::ordered_json versions = nlohmann::ordered_json::object();
  for (const auto& [name, version] : manifest.versions) versions[name] = version;
  j["versions"] = versions;
  j["outputs"] = manifest.outputs;
  j["results"] = nlohmann::ordered_json(manifest.results);
  return j;
}

void WriteManifest(const std::filesystem::path& path, const Manifest& manifest) {
  // Serialize first so a serialization problem (invalid UTF-8 in a string) leaves no partial file.
  std::string text;
  try {
    text = ManifestToJson(manifest).dump(2) + "\n";
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path.string(), "manifest", std::string("cannot serialize: ") + e.what());
  }
  std::ofstream out(path, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!out) throw ConfigError(path.string(), "open", "cannot open the file for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw ConfigError(path.string(), "write", "writing the file failed");
}

}  // namespace landkit::common
