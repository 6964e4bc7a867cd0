// Pieces every `landkit` subcommand shares: the common options (--config, --out, --seed), the session that carries the command line and the exit code back to main(),
// and how default data paths are found.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "toolkit/common/error.h"
#include "toolkit/common/run_context.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {

// Filled by CLI11 while parsing; one instance per subcommand.
struct CommonOptions {
  std::string config_path;                      // --config FILE (empty: the command's default)
  std::string out_dir;                          // --out DIR (empty: out/<cmd>/)
  std::uint64_t seed = common::kDefaultSeed;    // --seed N
};

// State shared by main() and the subcommand callbacks. A callback stores its exit code
// (common::kExitOk / kExitCheckFailed) here; setup errors are thrown as common::ConfigError and
// turned into exit code 2 by main().
struct CliSession {
  std::vector<std::string> command_line;  // argv as given
  int exit_code = common::kExitOk;
};

// The first argument after argv[0] that is not an option names the subcommand: throws
// ConfigError("unknown subcommand 'foo' (valid: model, solve, ...)") if `app` has no subcommand
// of that name. Called before parsing so `landkit foo --help` is an error too, not the help.
void CheckSubcommandName(const CLI::App& app, const std::vector<std::string>& argv);

// Adds --config, --out and --seed to `sub`, bound to `options` (which must outlive parsing).
void AddCommonOptions(CLI::App& sub, CommonOptions& options);

// The run context of one command run: output dir, seed, manifest pre-filled with the command
// line and the versions of the libraries the binary links (landkit, Eigen, Ipopt, CLI11 ...).
common::RunContext MakeRunContext(const std::string& command, const CommonOptions& options,
                                  const CliSession& session);

// Source directory compiled into the binary (fallback for default data files).
std::filesystem::path SourceDir();

// Resolves a default data path (e.g. "data/robots/mini_cheetah"): relative to the current
// directory if it exists there, else relative to the source directory compiled in. Returns
// the current-directory form if neither exists (so the error message names what was tried).
std::filesystem::path ResolveDefaultDataPath(const std::string& relative);

// "a,b,,c" -> {"a", "b", "c"}: the comma-separated list options (--starts, --analyses ...).
std::vector<std::string> SplitList(const std::string& s);

// Linear-interpolated percentile (p in [0, 100]) of the finite entries of v; NaN if none.
double Percentile(std::vector<double> v, double p);

// The OMP_NUM_THREADS this process runs with, for the manifest ("unset" if it is not set).
std::string OmpNumThreadsText();

// Throws ConfigError("--config", ...) if a config file was given to a command that has none.
void RejectConfigFile(const std::string& command, const CommonOptions& options);

// Draws out_dir/<png_name> from the gnuplot template `template_rel` (e.g. "reports/drop_body.gp",
// found like default data) with `variables` (gnuplot assignments, one per line) put before it.
// The script is kept beside the PNG as <name>.gp and listed in the manifest with the PNG. A
// missing template or a failed plot is a warning on stderr ("landkit <command>: warning: ..."),
// never an error: the CSV files stand on their own. Returns the plot's status (kFailed for a
// missing template).
report::PlotStatus RenderPlotTemplate(common::RunContext& ctx, report::GnuplotRenderer& gnuplot,
                                      const std::string& template_rel, const std::string& png_name,
                                      const std::string& variables);

// The same for a command without a RunContext: draws `png` (its directory must exist) and, unless
// the plot failed, appends "<name>.gp" (and "<name>.png" when rendered) to *outputs. The
// warnings start with "landkit <command>:".
report::PlotStatus RenderPlotTemplate(report::GnuplotRenderer& gnuplot, const std::string& command,
                                      const std::string& template_rel,
                                      const std::filesystem::path& png,
                                      const std::string& variables,
                                      std::vector<std::string>* outputs);

}  // namespace landkit::analyses
