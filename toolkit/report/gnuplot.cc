#include "toolkit/report/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

#include "toolkit/common/csv_writer.h"

extern char** environ;

namespace landkit::report {
namespace {

bool IsExecutableFile(const std::filesystem::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

// Keeps the first `max_lines` lines of gnuplot's stderr for a one-glance message.
std::string FirstLines(const std::string& text, int max_lines) {
  std::istringstream in(text);
  std::string line, out;
  for (int i = 0; i < max_lines && std::getline(in, line);) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!out.empty()) out += " | ";
    out += line;
    ++i;
  }
  return out;
}

struct SpawnOutcome {
  bool started = false;
  int exit_code = -1;
  std::string stderr_text;
  std::string error;  // why it could not be started / did not exit normally
};

// Runs `program script` in `dir` with stdin and stdout on /dev/null and stderr captured.
SpawnOutcome RunIn(const std::filesystem::path& program, const std::filesystem::path& dir,
                   const std::string& script) {
  SpawnOutcome out;
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) {
    out.error = std::string("pipe: ") + std::strerror(errno);
    return out;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDERR_FILENO);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  const std::string program_s = program.string();
  char* argv[] = {const_cast<char*>(program_s.c_str()), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program_s.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[1]);
  if (rc != 0) {
    ::close(pipe_fd[0]);
    out.error = "cannot start " + program_s + ": " + std::strerror(rc);
    return out;
  }
  out.started = true;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fd[0], buf, sizeof(buf));
    if (n > 0) {
      out.stderr_text.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      out.error = std::string("waitpid: ") + std::strerror(errno);
      return out;
    }
  }
  if (WIFEXITED(status)) {
    out.exit_code = WEXITSTATUS(status);
  } else {
    out.error = "gnuplot was killed by signal " + std::to_string(WTERMSIG(status));
  }
  return out;
}

}  // namespace

const char* ToString(PlotStatus status) { return common::EnumName(kPlotStatusNames, status); }

std::filesystem::path FindExecutable(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) {
    return IsExecutableFile(name) ? std::filesystem::absolute(name) : std::filesystem::path();
  }
  const char* path_env = std::getenv("PATH");
  if (path_env == nullptr) return {};
  std::string_view rest(path_env);
  while (true) {
    const std::size_t colon = rest.find(':');
    std::string_view dir = rest.substr(0, colon);
    // An empty PATH entry means the current directory (POSIX).
    const std::filesystem::path candidate =
        std::filesystem::path(dir.empty() ? std::string(".") : std::string(dir)) / name;
    if (IsExecutableFile(candidate)) return std::filesystem::absolute(candidate);
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return {};
}

std::vector<std::string> ReadCsvHeader(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  if (!in || !std::getline(in, line)) return {};
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> names;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    names.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return names;
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    if (c == '\n') {
      out += ' ';
      continue;
    }
    out += c;
  }
  out += '\'';
  return out;
}

std::string TimeSeriesScript(const std::string& data_name, const std::vector<std::string>& header,
                             const TimePlotSpec& spec, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return std::string();
  };
  if (header.empty()) return fail(data_name + ": cannot read its header row");
  if (header.front() != "t")
    return fail(data_name + ": first column is not 't'");
  if (spec.y_columns.empty()) return fail("no y columns requested");
  std::vector<std::size_t> indices;
  for (const std::string& name : spec.y_columns) {
    std::size_t i = 0;
    while (i < header.size() && header[i] != name) ++i;
    if (i == header.size()) return fail(data_name + ": no column '" + name + "'");
    indices.push_back(i + 1);  // gnuplot columns are 1-based
  }
  std::ostringstream s;
  s << "set datafile separator ','\n";
  if (!spec.title.empty()) s << "set title " << GnuplotQuote(spec.title) << "\n";
  s << "set xlabel " << GnuplotQuote(spec.x_label) << "\n";
  if (!spec.y_label.empty()) s << "set ylabel " << GnuplotQuote(spec.y_label) << "\n";
  s << "set grid\nset key outside right top\n";
  s << "plot";
  const std::string data = GnuplotQuote(data_name);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    // `skip 1` drops the header row; titles come from the spec, not from columnhead.
    s << (k ? ", \\\n     " : " ") << (k ? "''" : data) << (k ? "" : " skip 1") << " using 1:"
      << indices[k] << " with lines lw 1.5 title " << GnuplotQuote(spec.y_columns[k]);
  }
  // Limits are black and dashed, each with its own dash pattern (dt 2, 3, 4, ...).
  for (std::size_t k = 0; k < spec.limits.size(); ++k) {
    const LimitLine& lim = spec.limits[k];
    const std::string value = common::FormatDouble(lim.value);
    const std::string label = lim.label.empty() ? value : lim.label;
    const std::string style =
        " with lines dt " + std::to_string(2 + k % 4) + " lw 1.5 lc rgb 'black' ";
    s << ", \\\n     " << value << style << "title " << GnuplotQuote(label);
    if (lim.symmetric) s << ", \\\n     " << common::FormatDouble(-lim.value) << style << "notitle";
  }
  s << "\n";
  return s.str();
}

GnuplotRenderer::GnuplotRenderer(GnuplotOptions options)
    : options_(std::move(options)), gnuplot_path_(FindExecutable(options_.executable)) {}

PlotResult GnuplotRenderer::Skipped(PlotResult result) {
  result.status = PlotStatus::kSkipped;
  result.message = "gnuplot not found ('" + options_.executable + "'); plot skipped, script written";
  if (options_.warn && !warned_) {
    std::ostream& w = options_.warnings != nullptr ? *options_.warnings : std::cerr;
    w << "landkit: warning: gnuplot not found; plots skipped (CSV files and .gp scripts are "
         "still written; install gnuplot-nox and run `gnuplot <name>.gp` in the output "
         "directory)\n";
    warned_ = true;
  }
  return result;
}

PlotResult GnuplotRenderer::RenderPng(const std::filesystem::path& png,
                                      const std::string& script_body) {
  PlotResult result;
  result.png = png;
  result.script = std::filesystem::path(png).replace_extension(".gp");
  const std::filesystem::path dir =
      png.has_parent_path() ? png.parent_path() : std::filesystem::path(".");
  {
    std::ofstream out(result.script, std::ios::out | std::ios::trunc);
    out << "# Re-render: cd into this directory and run `gnuplot "
        << result.script.filename().string() << "`.\n"
        << "set terminal pngcairo noenhanced size " << options_.width << "," << options_.height
        << "\n"
        << "set output " << GnuplotQuote(png.filename().string()) << "\n"
        << script_body;
    if (!script_body.empty() && script_body.back() != '\n') out << "\n";
    out.close();
    if (!out) {
      result.message = "cannot write " + result.script.string();
      return result;
    }
  }
  if (!available()) return Skipped(std::move(result));
  // gnuplot does not always exit non-zero on errors after `set output`, so a stale PNG must
  // not be mistaken for a new one.
  std::error_code ec;
  std::filesystem::remove(png, ec);
  const SpawnOutcome run = RunIn(gnuplot_path_, dir, result.script.filename().string());
  if (!run.started || !run.error.empty()) {
    result.message = run.error;
    return result;
  }
  if (run.exit_code != 0 || !std::filesystem::exists(png, ec)) {
    std::filesystem::remove(png, ec);  // a partial PNG from `set output` is not a plot
    result.message = "gnuplot exited with code " + std::to_string(run.exit_code) + " on " +
                     result.script.string();
    const std::string first = FirstLines(run.stderr_text, 3);
    if (!first.empty()) result.message += ": " + first;
    return result;
  }
  result.status = PlotStatus::kRendered;
  return result;
}

PlotResult GnuplotRenderer::PlotTimeSeries(const std::filesystem::path& csv,
                                           const std::filesystem::path& png,
                                           const TimePlotSpec& spec) {
  std::error_code ec;
  const std::filesystem::path png_dir = png.has_parent_path() ? png.parent_path() : ".";
  const std::filesystem::path csv_dir = csv.has_parent_path() ? csv.parent_path() : ".";
  // equivalent() compares the directories themselves (symlinks, "a/./b" and trailing slashes).
  const bool same_dir = std::filesystem::equivalent(csv_dir, png_dir, ec) && !ec;
  const std::string data_name =
      same_dir ? csv.filename().string()
               : std::filesystem::absolute(csv, ec).lexically_normal().string();
  std::string error;
  const std::string body = TimeSeriesScript(data_name, ReadCsvHeader(csv), spec, &error);
  if (body.empty()) {
    PlotResult result;
    result.png = png;
    result.message = error;
    return result;
  }
  return RenderPng(png, body);
}

}  // namespace landkit::report
