#include "toolkit/common/run_context.h"

#include <algorithm>
#include <system_error>

#include "toolkit/common/error.h"

namespace landkit::common {

std::filesystem::path DefaultOutDir(const std::string& command) {
  return std::filesystem::path("out") / command;
}

RunContext::RunContext(std::string command, std::vector<std::string> command_line,
                       std::filesystem::path out_dir, std::uint64_t seed)
    : out_dir_(out_dir.empty() ? DefaultOutDir(command) : out_dir),
      out_dir_explicit_(!out_dir.empty()),
      seed_(seed),
      start_(std::chrono::steady_clock::now()),
      manifest_(MakeManifest(command, command_line)) {
  manifest_.seed = seed_;
}

const std::filesystem::path& RunContext::EnsureOutDir() {
  std::error_code ec;
  if (std::filesystem::exists(out_dir_, ec) && !std::filesystem::is_directory(out_dir_, ec))
    throw ConfigError("--out", out_dir_.string(), "exists and is not a directory");
  std::filesystem::create_directories(out_dir_, ec);
  if (ec) throw ConfigError("--out", out_dir_.string(), "cannot create directory: " + ec.message());
  return out_dir_;
}

std::filesystem::path RunContext::OutputPath(const std::string& filename) {
  EnsureOutDir();
  auto& outs = manifest_.outputs;
  if (std::find(outs.begin(), outs.end(), filename) == outs.end()) outs.push_back(filename);
  return out_dir_ / filename;
}

std::mt19937_64 RunContext::MakeRng(std::uint64_t stream) const {
  std::seed_seq seq{static_cast<std::uint32_t>(seed_), static_cast<std::uint32_t>(seed_ >> 32),
                    static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
  return std::mt19937_64(seq);
}

double RunContext::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunContext::AddTiming(const std::string& name, double seconds) {
  manifest_.timings_s.emplace_back(name, seconds);
}

void RunContext::AddVersion(const std::string& library, const std::string& version) {
  manifest_.versions.emplace_back(library, version);
}

std::filesystem::path RunContext::WriteManifestFile(const nlohmann::json& resolved_config) {
  manifest_.config = resolved_config;
  const std::filesystem::path path = OutputPath("manifest.json");
  Manifest copy = manifest_;
  copy.timings_s.emplace_back("total", ElapsedSeconds());
  WriteManifest(path, copy);
  return path;
}

}  // namespace landkit::common
