// Helpers of the CLI end-to-end tests: run the built `landkit` binary through the shell and read
// what it wrote. The including test target defines LANDKIT_BINARY (tests/analyses/CMakeLists.txt).
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "toolkit/common/text_file.h"

#ifndef LANDKIT_BINARY
#error "tests/analyses/cli_run.h needs LANDKIT_BINARY (the path of the built landkit)"
#endif

namespace landkit::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// The file's text; empty if it cannot be read.
inline std::string ReadAll(const std::filesystem::path& p) {
  return common::TryReadText(p).value_or(std::string());
}

// Number of '\n' in s (a one-line error message has 1).
inline int Lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// One CSV line split at commas (the project's CSV files have no quoted cells).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  return cells;
}

// Runs `[env] landkit <args>` through the shell in `cwd`; stdout and stderr go through files in
// `scratch` and come back separately. `env` is a prefix such as "OMP_NUM_THREADS=1 " (or empty).
inline RunResult RunLandkit(const std::string& args, const std::filesystem::path& cwd,
                            const std::filesystem::path& scratch, const std::string& env = "") {
  const auto out = scratch / "stdout.txt";
  const auto err = scratch / "stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && " + env + "'" +
                          std::string(LANDKIT_BINARY) + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

}  // namespace landkit::testing
