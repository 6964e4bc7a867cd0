#include "analyses/cli_common.h"

#include <system_error>

namespace landkit::analyses {

void AddCommonOptions(CLI::App& sub, CommonOptions& options) {
  sub.add_option("--config", options.config_path, "YAML config file (strict: unknown keys are errors)")
      ->type_name("FILE");
  sub.add_option("--out", options.out_dir, "output directory (default: out/" + sub.get_name() + "/)")
      ->type_name("DIR");
  sub.add_option("--seed", options.seed, "base seed of every random draw (recorded in the manifest)")
      ->type_name("N")
      ->capture_default_str();
}

common::RunContext MakeRunContext(const std::string& command, const CommonOptions& options,
                                  const CliSession& session) {
  common::RunContext ctx(command, session.command_line, options.out_dir, options.seed);
#ifdef LANDKIT_IPOPT_VERSION
  ctx.AddVersion("ipopt", LANDKIT_IPOPT_VERSION);
#endif
#ifdef LANDKIT_URDFDOM_VERSION
  ctx.AddVersion("urdfdom", LANDKIT_URDFDOM_VERSION);
#endif
  ctx.AddVersion("cli11", CLI11_VERSION);
  return ctx;
}

std::filesystem::path SourceDir() { return LANDKIT_SOURCE_DIR; }

std::filesystem::path ResolveDefaultDataPath(const std::string& relative) {
  std::error_code ec;
  const std::filesystem::path local(relative);
  if (std::filesystem::exists(local, ec)) return local;
  const std::filesystem::path in_source = SourceDir() / relative;
  if (std::filesystem::exists(in_source, ec)) return in_source;
  return local;
}

void RejectConfigFile(const std::string& command, const CommonOptions& options) {
  if (!options.config_path.empty())
    throw common::ConfigError("--config", options.config_path,
                              "`landkit " + command + "` reads no config file");
}

}  // namespace landkit::analyses
