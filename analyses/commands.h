// The explicit list of `landkit` subcommands (no static self-registration): each subcommand
// file defines one Register<Name>Command; main.cc calls them in this order, which is the order
// of `landkit --help`. Adding a subcommand: declare it here, call it in main.cc, add its source
// to commands.cmake.
#pragma once

#include <CLI/CLI.hpp>

#include "analyses/cli_common.h"

namespace landkit::analyses {

// Each adds its subcommand to `app`; its callback runs the command and stores the exit code in
// `session` (which must outlive parsing).
void RegisterModelCommand(CLI::App& app, CliSession& session);
void RegisterSolveCommand(CLI::App& app, CliSession& session);
void RegisterBenchSolveCommand(CLI::App& app, CliSession& session);
void RegisterEulerErrorCommand(CLI::App& app, CliSession& session);
void RegisterDropCommand(CLI::App& app, CliSession& session);
void RegisterFitBoxCommand(CLI::App& app, CliSession& session);
void RegisterFootSweepCommand(CLI::App& app, CliSession& session);
void RegisterBoxValidateCommand(CLI::App& app, CliSession& session);
void RegisterEnvelopeCommand(CLI::App& app, CliSession& session);
void RegisterLogCommand(CLI::App& app, CliSession& session);
void RegisterDatasetCommand(CLI::App& app, CliSession& session);
void RegisterTrainWarmStartCommand(CLI::App& app, CliSession& session);

}  // namespace landkit::analyses
