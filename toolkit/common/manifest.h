// The run manifest: one `manifest.json` beside every analysis's outputs saying
// how they were produced — command line, resolved config, git revision, seed, timings and
// library versions — so any figure can be reproduced.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace landkit::common {

// Bumped when a field changes meaning or is removed (adding fields does not bump it).
inline constexpr int kManifestFormatVersion = 1;

struct Manifest {
  std::string command;                    // subcommand, e.g. "model"
  std::vector<std::string> command_line;  // argv as given
  std::string working_directory;          // absolute cwd at start
  std::string started_utc;                // ISO 8601, e.g. "2026-12-14T19:00:00Z"
  nlohmann::json config = nlohmann::json::object();  // the resolved config actually used
  std::optional<std::uint64_t> seed;      // base seed of every random draw, if any
  // Wall-clock durations in seconds, in insertion order (e.g. "load", "solve", "total").
  std::vector<std::pair<std::string, double>> timings_s;
  // (library, version); MakeManifest() fills landkit and the common libraries, callers append.
  std::vector<std::pair<std::string, std::string>> versions;
  std::vector<std::string> outputs;       // files written, relative to the output directory
  nlohmann::json results = nlohmann::json::object();  // short machine-readable summary
};

// A manifest with command, command line, cwd, start time and versions (build info + common
// libraries) filled in. Allocates; never throws for a missing git (revision "unknown").
Manifest MakeManifest(const std::string& command, const std::vector<std::string>& command_line);

// Current UTC time in ISO 8601 with second resolution.
std::string UtcTimestamp();

// The JSON document written to disk. Top-level keys, in order: format_version, command,
// command_line, working_directory, started_utc, git_revision, build {type, compiler,
// source_dir}, seed (null when none), config, timings_s {name: seconds}, versions
// {name: version}, outputs [..], results.
nlohmann::ordered_json ManifestToJson(const Manifest& manifest);

// Writes ManifestToJson(manifest) to `path` (pretty-printed). Throws ConfigError on I/O error.
void WriteManifest(const std::filesystem::path& path, const Manifest& manifest);

}  // namespace landkit::common
