// What every analysis run carries: its output directory, its seed, its manifest under
// construction and its start time. Made once by the CLI from the common options (--out,
// --seed), passed to the analysis; libraries never pick output paths themselves.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "toolkit/common/manifest.h"

namespace landkit::common {

// Default base seed when --seed is not given (recorded in the manifest either way).
inline constexpr std::uint64_t kDefaultSeed = 1;

// "out/<command>" relative to the current directory: where a run writes when --out is absent.
std::filesystem::path DefaultOutDir(const std::string& command);

class RunContext {
 public:
  // out_dir empty → DefaultOutDir(command) and out_dir_explicit() is false. Creates nothing yet.
  RunContext(std::string command, std::vector<std::string> command_line,
             std::filesystem::path out_dir, std::uint64_t seed = kDefaultSeed);

  const std::string& command() const { return manifest_.command; }
  const std::filesystem::path& out_dir() const { return out_dir_; }
  // True when the user named the directory (--out); commands whose file output is optional
  // (e.g. `model`) write only then.
  bool out_dir_explicit() const { return out_dir_explicit_; }
  std::uint64_t seed() const { return seed_; }

  // Creates the output directory and its parents if needed. Throws ConfigError naming --out if
  // it cannot be created or a non-directory is in the way.
  const std::filesystem::path& EnsureOutDir();

  // out_dir()/filename after EnsureOutDir(); records `filename` in the manifest's outputs.
  std::filesystem::path OutputPath(const std::string& filename);

  // A generator for one independent stream of draws: seeded from (seed, stream) through
  // std::seed_seq, so streams 0, 1, 2... do not overlap in practice and the whole run is
  // reproduced from the one recorded seed. Give each consumer (sampler, noise, ...) its own
  // stream number so adding a consumer does not shift the draws of the others.
  std::mt19937_64 MakeRng(std::uint64_t stream = 0) const;

  // Seconds since construction (steady clock).
  double ElapsedSeconds() const;
  void AddTiming(const std::string& name, double seconds);
  void AddVersion(const std::string& library, const std::string& version);

  Manifest& manifest() { return manifest_; }
  const Manifest& manifest() const { return manifest_; }

  // Sets the resolved config, appends the "total" timing, and writes out_dir()/manifest.json
  // (creating the directory). Returns its path. Throws ConfigError on I/O error.
  std::filesystem::path WriteManifestFile(const nlohmann::json& resolved_config);

 private:
  std::filesystem::path out_dir_;
  bool out_dir_explicit_;
  std::uint64_t seed_;
  std::chrono::steady_clock::time_point start_;
  Manifest manifest_;
};

}  // namespace landkit::common
