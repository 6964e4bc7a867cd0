// `landkit`: the one binary of the project. Parses the command line with CLI11, runs the chosen
// subcommand and maps outcomes to exit codes:
//   0 ok, 1 the analysis ran but a requested check failed, 2 usage/config/input error,
//   3 internal error (a bug).
// Setup errors arrive as common::ConfigError, bugs as common::InternalError (or any other
// exception); either is printed as one line on stderr (toolkit/common/error.h).
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "analyses/cli_common.h"
#include "analyses/commands.h"
#include "toolkit/common/build_info.h"
#include "toolkit/common/error.h"

namespace {

// Error messages are printed on one line so scripts can grep them.
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  using landkit::common::kExitUsage;
  landkit::analyses::CliSession session;
  session.command_line.assign(argv, argv + argc);

  CLI::App app{"landkit: real-time optimal landing control of the MIT Mini Cheetah and the toolkit "
               "that verifies it.",
               "landkit"};
  app.require_subcommand(1);
  const landkit::common::BuildInfo build = landkit::common::GetBuildInfo();
  app.set_version_flag("--version", "landkit " + build.landkit_version + " (" + build.git_revision + ")");
  app.footer("Exit codes: 0 ok, 1 a requested check failed, 2 usage/config/input error, "
             "3 internal error.\n"
             "Run `landkit <command> --help` for the options of a command.\n");

  landkit::analyses::RegisterModelCommand(app, session);
  landkit::analyses::RegisterSolveCommand(app, session);
  landkit::analyses::RegisterBenchSolveCommand(app, session);
  landkit::analyses::RegisterEulerErrorCommand(app, session);
  landkit::analyses::RegisterDropCommand(app, session);
  landkit::analyses::RegisterFitBoxCommand(app, session);
  landkit::analyses::RegisterFootSweepCommand(app, session);
  landkit::analyses::RegisterBoxValidateCommand(app, session);
  landkit::analyses::RegisterEnvelopeCommand(app, session);
  landkit::analyses::RegisterLogCommand(app, session);
  landkit::analyses::RegisterDatasetCommand(app, session);
  landkit::analyses::RegisterTrainWarmStartCommand(app, session);

  try {
    // CLI11 would print the top-level help for `landkit foo --help` and report "A subcommand
    // is required" for `landkit foo`; name the unknown subcommand instead.
    landkit::analyses::CheckSubcommandName(app, session.command_line);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version are "errors" with exit code 0: let CLI11 print them.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "landkit: error: " << OneLine(e.what()) << " (run with --help for usage)\n";
    return kExitUsage;
  } catch (const landkit::common::ConfigError& e) {
    std::cerr << "landkit: error: " << OneLine(e.what()) << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    // A bug or an unexpected library failure, not a user error; still one line, no trace.
    std::cerr << "landkit: internal error: " << OneLine(e.what()) << "\n";
    return landkit::common::kExitInternal;
  }
  return session.exit_code;
}
