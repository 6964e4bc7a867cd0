#include "analyses/cli_common.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <system_error>

#include "toolkit/common/text_file.h"

namespace landkit::analyses {

void CheckSubcommandName(const CLI::App& app, const std::vector<std::string>& argv) {
  // The top-level command has flags only (--help, --version), so the first non-option
  // argument is the subcommand's name.
  const auto first = std::find_if(argv.begin() + std::min<std::size_t>(1, argv.size()), argv.end(),
                                  [](const std::string& a) { return a.empty() || a[0] != '-'; });
  if (first == argv.end()) return;
  std::string valid;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == *first) return;
    valid += (valid.empty() ? "" : ", ") + sub->get_name();
  }
  throw common::ConfigError("unknown subcommand '" + *first + "' (valid: " + valid + ")");
}

void AddCommonOptions(CLI::App& sub, CommonOptions& options) {
  sub.add_option("--config", options.config_path, "YAML config file (strict: unknown keys are errors)")
      ->type_name("FILE");
  sub.add_option("--out", options.out_dir, "output directory (default: out/" + sub.get_name() + "/)")
      ->type_name("DIR");
  // Parsed here, not by CLI11: CLI11 2.1 turns "-1" into 2^64 - 1 and wraps values above
  // 2^64 - 1 silently for an unsigned target. Anything but a plain decimal in range is an error.
  sub.add_option_function<std::string>(
         "--seed",
         [&options](const std::string& text) {
           std::uint64_t value = 0;
           const char* end = text.data() + text.size();
           const auto res = std::from_chars(text.data(), end, value);
           if (text.empty() || res.ec != std::errc() || res.ptr != end)
             throw CLI::ValidationError("--seed", "'" + text + "' is not an integer in [0, 2^64-1]");
           options.seed = value;
         },
         "base seed of every random draw (recorded in the manifest)")
      ->type_name("N")
      ->default_str(std::to_string(common::kDefaultSeed));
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

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string OmpNumThreadsText() {
  const char* v = std::getenv("OMP_NUM_THREADS");
  return v ? std::string(v) : std::string("unset");
}

double Percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }),
          v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

namespace {

// The template's text; nullopt (with the warning) if it is missing.
std::optional<std::string> LoadPlotTemplate(const std::string& command,
                                            const std::string& template_rel,
                                            const std::string& name) {
  std::optional<std::string> body = common::TryReadText(ResolveDefaultDataPath(template_rel));
  if (!body || body->empty()) {
    std::cerr << "landkit " << command << ": warning: plot template " << template_rel
              << " not found; plot " << name << " skipped\n";
    return std::nullopt;
  }
  return body;
}

// Runs the template with the variables before it; prints the warning of a failed plot.
report::PlotStatus RenderLoadedTemplate(report::GnuplotRenderer& gnuplot, const std::string& command,
                                        const std::string& template_rel, const std::string& body,
                                        const std::filesystem::path& png,
                                        const std::string& variables) {
  const report::PlotResult pr =
      gnuplot.RenderPng(png, "# Template: " + template_rel + "\n" + variables + body);
  if (pr.status == report::PlotStatus::kFailed) {
    std::cerr << "landkit " << command << ": warning: plot " << png.stem().string()
              << " failed: " << pr.message << "\n";
  }
  return pr.status;
}

}  // namespace

report::PlotStatus RenderPlotTemplate(common::RunContext& ctx, report::GnuplotRenderer& gnuplot,
                                      const std::string& template_rel, const std::string& png_name,
                                      const std::string& variables) {
  const std::string name = std::filesystem::path(png_name).stem().string();
  const std::optional<std::string> body = LoadPlotTemplate(ctx.command(), template_rel, name);
  if (!body) return report::PlotStatus::kFailed;
  const report::PlotStatus status = RenderLoadedTemplate(
      gnuplot, ctx.command(), template_rel, *body, ctx.OutputPath(png_name), variables);
  if (status != report::PlotStatus::kFailed) ctx.manifest().outputs.push_back(name + ".gp");
  return status;
}

report::PlotStatus RenderPlotTemplate(report::GnuplotRenderer& gnuplot, const std::string& command,
                                      const std::string& template_rel,
                                      const std::filesystem::path& png,
                                      const std::string& variables,
                                      std::vector<std::string>* outputs) {
  const std::string name = png.stem().string();
  const std::optional<std::string> body = LoadPlotTemplate(command, template_rel, name);
  if (!body) return report::PlotStatus::kFailed;
  const report::PlotStatus status =
      RenderLoadedTemplate(gnuplot, command, template_rel, *body, png, variables);
  if (status != report::PlotStatus::kFailed) outputs->push_back(name + ".gp");
  if (status == report::PlotStatus::kRendered) outputs->push_back(name + ".png");
  return status;
}

}  // namespace landkit::analyses
