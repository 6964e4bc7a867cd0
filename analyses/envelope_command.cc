#include "analyses/envelope_command.h"

#include "analyses/plan_latency.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "analyses/envelope_mpi.h"
#include "analyses/envelope_run.h"
#include "analyses/envelope_spec.h"
#include "analyses/worker_processes.h"
#include "plant/robot_loader.h"
#include "solvers/control/plan_worker.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"
#include "toolkit/report/gnuplot.h"
#include "toolkit/sim/outcome.h"

namespace landkit::analyses {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// One-line errors: "<where>: <what>" (main() prints them as landkit: error: ...).
common::ConfigError Err(const std::string& where, const std::string& what) {
  return common::ConfigError(where + ": " + what);
}
common::ConfigError Err(const std::string& file, const std::string& key, const std::string& what) {
  return common::ConfigError(file, key, what);
}

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr int kOutcomeColumn = 2 + kNumEnvelopeAxes + 1;  // after the key, axes, latency_mode

struct EnvelopeOptions {
  CommonOptions common;
  std::string spec_path;
  std::string controllers;  // "landing,pd"; empty: the spec's
  int jobs = 0;             // 0: the number of cores
  bool resume = false;
  std::string shard;        // "I/N"
  bool mpi = false;
  bool worker = false;      // internal: a worker process of --jobs
  std::string latency_mode;
  std::string robot_dir;
  bool plots = true;
};

struct MergeOptions {
  std::string out_dir;
  std::vector<std::string> inputs;
  bool plots = true;
};

// What a run sweeps (sweep.json): a resumed run and the shards of a merge must agree on it.
struct SweepIdentity {
  std::string spec_path, spec_text, latency_mode;
  std::uint64_t seed = 0;
  std::vector<std::string> controllers;
  int shard = 0, shards = 1;
  int conditions = 0;
  nlohmann::json ToJson() const {
    return {{"spec_path", spec_path}, {"spec_text", spec_text}, {"latency_mode", latency_mode},
            {"seed", seed},           {"controllers", controllers}, {"shard", shard},
            {"shards", shards},       {"conditions", conditions}};
  }
  static SweepIdentity FromJson(const nlohmann::json& j) {
    SweepIdentity s;
    s.spec_path = j.at("spec_path").get<std::string>();
    s.spec_text = j.at("spec_text").get<std::string>();
    s.latency_mode = j.at("latency_mode").get<std::string>();
    s.seed = j.at("seed").get<std::uint64_t>();
    s.controllers = j.at("controllers").get<std::vector<std::string>>();
    s.shard = j.at("shard").get<int>();
    s.shards = j.at("shards").get<int>();
    s.conditions = j.at("conditions").get<int>();
    return s;
  }
  bool SameSweep(const SweepIdentity& o) const {
    return spec_text == o.spec_text && latency_mode == o.latency_mode && seed == o.seed &&
           controllers == o.controllers && shards == o.shards && conditions == o.conditions;
  }
};

std::string Key(int condition, const std::string& controller) {
  return std::to_string(condition) + " " + controller;
}

std::string HeaderLine() {
  std::string h;
  for (const std::string& c : EnvelopeColumns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::vector<DropControllerType> ParseControllerList(const std::string& text) {
  std::vector<DropControllerType> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const DropControllerType t = ParseDropController(item, "--controller");
    if (std::find(out.begin(), out.end(), t) != out.end())
      throw Err("--controller", "controller '" + item + "' given twice");
    out.push_back(t);
  }
  if (out.empty()) throw Err("--controller", "needs at least one of landing, pd");
  return out;
}

void ParseShard(const std::string& text, int* shard, int* shards) {
  *shard = 0;
  *shards = 1;
  if (text.empty()) return;
  int i = -1, n = -1;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
    throw Err("--shard", "expected I/N with 0 <= I < N, got '" + text + "'");
  *shard = i;
  *shards = n;
}

// Reads results.csv: the complete lines after the header (a trailing partial line is dropped).
// Throws if the header is not this version's.
std::vector<std::string> ReadResultLines(const fs::path& path, bool* had_partial = nullptr) {
  const std::string text = common::ReadText(path);
  std::vector<std::string> lines;
  std::size_t pos = 0;
  bool partial = false;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      partial = true;
      break;
    }
    lines.push_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  if (had_partial) *had_partial = partial;
  if (lines.empty() || lines.front() != HeaderLine())
    throw Err(path.string(), "header",
                              "not a results.csv of this landkit envelope (header differs)");
  lines.erase(lines.begin());
  return lines;
}

struct ParsedRow {
  int condition = 0;
  std::string controller, outcome;
  bool success = false;  // outcome is sim::OutcomeClass::kSuccess
  std::array<double, kNumEnvelopeAxes> value{};
};

ParsedRow ParseRow(const std::string& line, const std::string& source) {
  const std::vector<std::string> cells = SplitEnvelopeLine(line);
  if (cells.size() != EnvelopeColumns().size())
    throw Err(source, "row has " + std::to_string(cells.size()) + " cells, expected " +
                                          std::to_string(EnvelopeColumns().size()));
  ParsedRow r;
  char* end = nullptr;
  r.condition = static_cast<int>(std::strtol(cells[0].c_str(), &end, 10));
  if (end == cells[0].c_str() || *end != '\0' || r.condition < 0)
    throw Err(source, "bad condition index '" + cells[0] + "'");
  r.controller = cells[1];
  for (int k = 0; k < kNumEnvelopeAxes; ++k) r.value[k] = std::strtod(cells[2 + k].c_str(), nullptr);
  r.outcome = cells[kOutcomeColumn];
  r.success = r.outcome == sim::OutcomeName(sim::OutcomeClass::kSuccess);
  return r;
}

// ---------------------------------------------------------------- statistics and outputs

struct Rate {
  int n = 0, k = 0;
  double p() const { return n > 0 ? static_cast<double>(k) / n : std::nan(""); }
  // 95 % Wilson score interval.
  std::pair<double, double> Wilson() const {
    if (n == 0) return {std::nan(""), std::nan("")};
    const double z = 1.959963984540054, ph = p(), nn = n;
    const double den = 1.0 + z * z / nn;
    const double centre = (ph + z * z / (2.0 * nn)) / den;
    const double half = z / den * std::sqrt(ph * (1.0 - ph) / nn + z * z / (4.0 * nn * nn));
    return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
  }
  nlohmann::json ToJson() const {
    const auto [lo, hi] = Wilson();
    auto f = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    return {{"drops", n}, {"successes", k}, {"rate", f(p())}, {"ci95", {f(lo), f(hi)}}};
  }
};

struct Bin {
  double lo = 0.0, hi = 0.0, centre = 0.0;
};

// Bins of an axis: grid values (one bin each), or 5 equal bins of a random range.
std::vector<Bin> AxisBins(const SweepSpec& spec, const SweepAxis& a) {
  std::vector<Bin> bins;
  if (!spec.random) {
    for (int k = 0; k < a.count; ++k) {
      const double v = a.Value(k);
      const double h = a.count > 1 ? 0.5 * (a.max - a.min) / (a.count - 1) : 0.5;
      bins.push_back({v - h, v + h, v});
    }
  } else {
    const int nb = 5;
    for (int k = 0; k < nb; ++k) {
      const double lo = a.min + (a.max - a.min) * k / nb, hi = a.min + (a.max - a.min) * (k + 1) / nb;
      bins.push_back({lo, hi, 0.5 * (lo + hi)});
    }
  }
  return bins;
}

int BinIndex(const std::vector<Bin>& bins, double v) {
  for (std::size_t b = 0; b < bins.size(); ++b)
    if (v >= bins[b].lo - 1e-12 && (v < bins[b].hi || b + 1 == bins.size())) return static_cast<int>(b);
  return -1;
}

// The heatmap's colour index: the outcome class's enum value, or the class count if unknown.
int OutcomeId(const std::string& name) {
  const std::optional<sim::OutcomeClass> c = common::FindEnum(sim::kOutcomeNames, name, "outcome");
  return c ? static_cast<int>(*c) : static_cast<int>(std::size(sim::kOutcomeNames));
}

std::string Pct(const Rate& r) {
  char buf[64];
  if (r.n == 0) return "   -   ";
  const auto [lo, hi] = r.Wilson();
  std::snprintf(buf, sizeof(buf), "%5.1f%% [%4.1f,%5.1f] (%d)", 100 * r.p(), 100 * lo, 100 * hi, r.n);
  return buf;
}

void RenderPlot(const fs::path& out_dir, const std::string& name, const std::string& tmpl_rel,
                const std::string& vars, std::vector<std::string>* outputs) {
  report::GnuplotOptions go;
  go.width = 1100;
  go.height = 700;
  report::GnuplotRenderer gp(go);
  RenderPlotTemplate(gp, "envelope", tmpl_rel, out_dir / (name + ".png"), vars, outputs);
}

std::string Quote(std::string s) {
  for (char& c : s)
    if (c == '\'' || c == '\n') c = ' ';
  return "'" + s + "'";
}

// Summary (summary.json + stdout table) and plots from the rows of a run. Returns summary.json.
nlohmann::json Summarize(const SweepSpec& spec, const std::vector<std::string>& controllers,
                         const std::vector<std::string>& lines, int expected_rows,
                         const fs::path& out_dir, bool plots, std::vector<std::string>* outputs) {
  std::vector<ParsedRow> rows;
  rows.reserve(lines.size());
  for (const std::string& l : lines) rows.push_back(ParseRow(l, "results.csv"));
  nlohmann::json j;
  j["spec"] = spec.path;
  j["description"] = spec.description;
  j["mode"] = spec.random ? "random" : "grid";
  j["rows"] = rows.size();
  j["rows_expected"] = expected_rows;
  j["complete"] = static_cast<int>(rows.size()) == expected_rows;
  std::printf("envelope: %s (%s, %zu of %d drops)\n", spec.description.c_str(),
              spec.random ? "random" : "grid", rows.size(), expected_rows);
  nlohmann::json per_controller = nlohmann::json::object();
  for (const std::string& ctrl : controllers) {
    nlohmann::json cj;
    Rate all;
    std::map<std::string, int> classes;
    for (const ParsedRow& r : rows) {
      if (r.controller != ctrl) continue;
      ++all.n;
      all.k += r.success;
      ++classes[r.outcome];
    }
    cj["overall"] = all.ToJson();
    cj["outcomes"] = classes;
    std::printf("  %-8s success %s\n", ctrl.c_str(), Pct(all).c_str());
    std::string cls;
    for (const auto& [name, n] : classes) cls += " " + name + " " + std::to_string(n);
    std::printf("           outcomes:%s\n", cls.c_str());
    nlohmann::json axes = nlohmann::json::object();
    for (const SweepAxis& a : spec.axes) {
      const std::vector<Bin> bins = AxisBins(spec, a);
      std::vector<Rate> rates(bins.size());
      for (const ParsedRow& r : rows) {
        if (r.controller != ctrl) continue;
        const int b = BinIndex(bins, r.value[static_cast<int>(a.axis)]);
        if (b < 0) continue;
        ++rates[b].n;
        rates[b].k += r.success;
      }
      nlohmann::json arr = nlohmann::json::array();
      for (std::size_t b = 0; b < bins.size(); ++b) {
        nlohmann::json bj = rates[b].ToJson();
        bj["lo"] = bins[b].lo;
        bj["hi"] = bins[b].hi;
        bj["value"] = bins[b].centre;
        arr.push_back(bj);
      }
      axes[EnvelopeAxisName(a.axis)] = arr;
      if (spec.axes.size() == 1 || spec.random) {
        std::printf("           by %s:\n", EnvelopeAxisName(a.axis));
        for (std::size_t b = 0; b < bins.size(); ++b)
          std::printf("             %8.3f  %s\n", bins[b].centre, Pct(rates[b]).c_str());
      }
    }
    cj["by_axis"] = axes;
    if (!spec.random && spec.axes.size() == 2) {
      nlohmann::json cells = nlohmann::json::array();
      for (const ParsedRow& r : rows)
        if (r.controller == ctrl)
          cells.push_back({{"condition", r.condition},
                           {EnvelopeAxisName(spec.axes[0].axis), r.value[static_cast<int>(spec.axes[0].axis)]},
                           {EnvelopeAxisName(spec.axes[1].axis), r.value[static_cast<int>(spec.axes[1].axis)]},
                           {"outcome", r.outcome}});
      cj["grid"] = cells;
    }
    nlohmann::json claims = nlohmann::json::array();
    for (const SweepClaim& c : spec.claims) {
      Rate cr;
      for (const ParsedRow& r : rows) {
        if (r.controller != ctrl) continue;
        const double v = r.value[static_cast<int>(c.axis)];
        if (v < c.min - 1e-9 || v > c.max + 1e-9) continue;
        ++cr.n;
        cr.k += r.success;
      }
      const bool holds = cr.n > 0 && cr.p() >= c.required_success;
      nlohmann::json cl = cr.ToJson();
      cl["name"] = c.name;
      cl["axis"] = EnvelopeAxisName(c.axis);
      cl["range"] = {c.min, c.max};
      cl["required_success"] = c.required_success;
      cl["holds"] = holds;
      claims.push_back(cl);
      std::printf("           claim \"%s\": %s  success %s, required %.0f%%\n", c.name.c_str(),
                  cr.n == 0 ? "NO DATA" : (holds ? "holds" : "DOES NOT HOLD"), Pct(cr).c_str(),
                  100 * c.required_success);
    }
    cj["claims"] = claims;
    per_controller[ctrl] = cj;
  }
  j["controllers"] = per_controller;

  if (!plots || rows.empty()) return j;
  const std::string title = spec.description + (j["complete"].get<bool>() ? "" : " (partial)");
  // Success-rate curves: one per axis, every controller on the plot.
  for (const SweepAxis& a : spec.axes) {
    const std::string axis = EnvelopeAxisName(a.axis);
    const std::string name = "curve_" + axis;
    std::vector<std::string> cols = {"value"};
    for (const std::string& c : controllers)
      for (const char* s : {"_rate", "_lo", "_hi", "_drops"}) cols.push_back(c + s);
    const std::vector<Bin> bins = AxisBins(spec, a);
    common::CsvWriter csv(out_dir / (name + ".csv"), cols);
    for (std::size_t b = 0; b < bins.size(); ++b) {
      std::vector<common::CsvCell> cells = {bins[b].centre};
      for (const std::string& c : controllers) {
        const nlohmann::json& bj = per_controller[c]["by_axis"][axis][b];
        auto num = [](const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); };
        cells.emplace_back(num(bj["rate"]));
        cells.emplace_back(num(bj["ci95"][0]));
        cells.emplace_back(num(bj["ci95"][1]));
        cells.emplace_back(std::int64_t{bj["drops"].get<int>()});
      }
      csv.WriteRow(cells);
    }
    csv.Close();
    outputs->push_back(name + ".csv");
    std::string vars = "data = '" + name + ".csv'\ntitle_text = " + Quote(title) +
                       "\nxlabel_text = '" + axis + "'\n";
    int col = 2;
    std::string series;
    for (const std::string& c : controllers) {
      series += c + " " + std::to_string(col) + " ";
      col += 4;
    }
    vars += "series = '" + series + "'\n";
    std::string bounds;  // the claimed range(s) on this axis, drawn as dashed lines
    for (const SweepClaim& cl : spec.claims)
      if (cl.axis == a.axis) bounds += common::FormatDouble(cl.min) + " " + common::FormatDouble(cl.max) + " ";
    vars += "claim_bounds = '" + bounds + "'\n";
    RenderPlot(out_dir, name, "reports/envelope_curve.gp", vars, outputs);
  }
  if (!spec.random && spec.axes.size() == 2) {
    const SweepAxis& ax = spec.axes[0];
    const SweepAxis& ay = spec.axes[1];
    for (const std::string& c : controllers) {
      const std::string name = "heatmap_" + c;
      common::CsvWriter csv(out_dir / (name + ".csv"),
                            {EnvelopeAxisName(ax.axis), EnvelopeAxisName(ay.axis), "outcome_id"});
      std::vector<const ParsedRow*> mine;
      for (const ParsedRow& r : rows)
        if (r.controller == c) mine.push_back(&r);
      std::sort(mine.begin(), mine.end(),
                [](const ParsedRow* a, const ParsedRow* b) { return a->condition < b->condition; });
      for (const ParsedRow* r : mine)
        csv.WriteRow(std::vector<common::CsvCell>{r->value[static_cast<int>(ax.axis)],
                                                  r->value[static_cast<int>(ay.axis)],
                                                  std::int64_t{OutcomeId(r->outcome)}});
      csv.Close();
      outputs->push_back(name + ".csv");
      const double dx = ax.count > 1 ? (ax.max - ax.min) / (ax.count - 1) : 1.0;
      const double dy = ay.count > 1 ? (ay.max - ay.min) / (ay.count - 1) : 1.0;
      char buf[256];
      std::snprintf(buf, sizeof(buf), "dx = %.17g\ndy = %.17g\nxmin = %.17g\nxmax = %.17g\nymin = %.17g\nymax = %.17g\n",
                    dx, dy, ax.min - dx / 2, ax.max + dx / 2, ay.min - dy / 2, ay.max + dy / 2);
      const std::string vars = "data = '" + name + ".csv'\ntitle_text = " + Quote(title + " — " + c) +
                               "\nxlabel_text = '" + EnvelopeAxisName(ax.axis) + "'\nylabel_text = '" +
                               EnvelopeAxisName(ay.axis) + "'\n" + buf;
      RenderPlot(out_dir, name, "reports/envelope_heatmap.gp", vars, outputs);
    }
  }
  return j;
}

// ---------------------------------------------------------------- progress

class Progress {
 public:
  Progress(int total, const std::vector<std::string>& controllers) : total_(total), start_(Clock::now()) {
    for (const std::string& c : controllers) by_ctrl_[c];
  }
  void Add(const std::string& controller, bool success) {
    ++done_;
    auto& r = by_ctrl_[controller];
    ++r.n;
    r.k += success;
    const Clock::time_point now = Clock::now();
    if (done_ < total_ && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double rate = el > 0 ? done_ / el : 0.0;
    const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
    std::string s;
    for (const auto& [c, rr] : by_ctrl_)
      if (rr.n > 0) {
        char b[64];
        std::snprintf(b, sizeof(b), " %s %.1f%%", c.c_str(), 100.0 * rr.k / rr.n);
        s += b;
      }
    std::fprintf(stderr, "envelope: %d/%d done, %.2f drops/s, ETA %dm%02ds, success so far:%s\n",
                 done_, total_, rate, static_cast<int>(eta) / 60, static_cast<int>(eta) % 60, s.c_str());
  }

 private:
  struct R {
    int n = 0, k = 0;
  };
  int total_, done_ = 0;
  Clock::time_point start_, last_{};
  std::map<std::string, R> by_ctrl_;
};

// The body of a worker process (worker_processes.h): one results line per task.
int RunWorkerLoop(const plant::RobotModel& model, const SweepSpec& spec,
                  const std::vector<EnvelopeCondition>& conditions, const std::string& latency_mode) {
  return ServeWorkerTasks([&](const std::string& task) {
    int cond = -1;
    char ctrl[32] = {0};
    if (std::sscanf(task.c_str(), "%d %31s", &cond, ctrl) != 2 || cond < 0 ||
        cond >= static_cast<int>(conditions.size()))
      throw Err("--worker", "bad task '" + task + "'");
    return RunEnvelopeDrop(model, spec, conditions[cond], ParseDropController(ctrl, "task"), latency_mode).line;
  });
}

std::string RunTaskInProcess(const plant::RobotModel& model, const SweepSpec& spec,
                             const std::vector<EnvelopeCondition>& conditions,
                             const std::string& latency_mode, const std::string& task) {
  int cond = -1;
  char ctrl[32] = {0};
  std::sscanf(task.c_str(), "%d %31s", &cond, ctrl);
  return RunEnvelopeDrop(model, spec, conditions.at(static_cast<std::size_t>(cond)),
                         ParseDropController(ctrl, "task"), latency_mode)
      .line;
}

std::vector<std::string> SortedLines(const std::vector<std::string>& lines,
                                     const std::vector<std::string>& controllers) {
  std::vector<std::pair<std::pair<int, int>, std::string>> keyed;
  for (const std::string& l : lines) {
    const ParsedRow r = ParseRow(l, "results.csv");
    const int ci = static_cast<int>(std::find(controllers.begin(), controllers.end(), r.controller) -
                                    controllers.begin());
    keyed.push_back({{r.condition, ci}, l});
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::string> out;
  for (auto& [k, l] : keyed) out.push_back(std::move(l));
  return out;
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string text = HeaderLine() + "\n";
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

void WriteSummaryAndManifest(common::RunContext& ctx, const SweepSpec& spec, const SweepIdentity& id,
                             const std::vector<std::string>& lines, int expected, bool plots,
                             const nlohmann::json& extra_results) {
  std::vector<std::string> outputs;
  nlohmann::json summary =
      Summarize(spec, id.controllers, lines, expected, ctx.out_dir(), plots, &outputs);
  summary["seed"] = id.seed;
  summary["latency_mode"] = id.latency_mode.empty() ? "controller file's" : id.latency_mode;
  summary["shard"] = std::to_string(id.shard) + "/" + std::to_string(id.shards);
  for (auto it = extra_results.begin(); it != extra_results.end(); ++it) summary[it.key()] = it.value();
  WriteTextAtomically(ctx.OutputPath("summary.json"), summary.dump(2) + "\n");
  for (const std::string& o : outputs) ctx.manifest().outputs.push_back(o);
  ctx.manifest().results = extra_results;
  ctx.manifest().results["rows"] = lines.size();
  ctx.manifest().results["rows_expected"] = expected;
  nlohmann::json config = id.ToJson();
  config["controllers_in_effect"] = EnvelopeControllersJson(spec, id.seed, id.latency_mode);
  ctx.WriteManifestFile(config);
}

int RunEnvelope(const EnvelopeOptions& opt, const CliSession& session) {
  if (opt.spec_path.empty()) throw Err("--spec", "a sweep spec is required");
  SweepSpec spec = LoadSweepSpec(opt.spec_path);
  if (!opt.controllers.empty()) spec.controllers = ParseControllerList(opt.controllers);
  if (!opt.latency_mode.empty()) ParsePlanLatencyMode(opt.latency_mode, "--latency-mode");
  if (!spec.latency_mode.empty()) ParsePlanLatencyMode(spec.latency_mode, opt.spec_path);
  int shard = 0, shards = 1;
  ParseShard(opt.shard, &shard, &shards);
  if (opt.jobs < 0) throw Err("--jobs", "must be >= 1");
  const std::uint64_t seed = opt.common.seed;
  const std::vector<EnvelopeCondition> conditions = ExpandConditions(spec, seed);
  const fs::path robot_dir =
      opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : fs::path(opt.robot_dir);

  std::vector<std::string> controllers;
  for (DropControllerType t : spec.controllers) controllers.push_back(DropControllerName(t));
  if (opt.worker) {
    const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
    return RunWorkerLoop(model, spec, conditions, opt.latency_mode);
  }

  int mpi_rank = 0, mpi_size = 1;
  if (opt.mpi) {
    mpi_rank = EnvelopeMpiInit(&mpi_size);
    const char* omp = std::getenv("OMP_NUM_THREADS");
    if (mpi_rank == 0 && (omp == nullptr || std::string(omp) != "1"))
      std::cerr << "landkit envelope: warning: OMP_NUM_THREADS is not 1 in the MPI ranks "
                   "(use mpirun -x OMP_NUM_THREADS=1); MUMPS threads will compete with the drops\n";
  }
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  auto run_task = [&](const std::string& task) {
    return RunTaskInProcess(model, spec, conditions, opt.latency_mode, task);
  };
  if (opt.mpi && mpi_rank != 0) {
    EnvelopeMpiRun({}, run_task, [](const std::string&) {});
    EnvelopeMpiFinalize();
    return common::kExitOk;
  }

  common::RunContext ctx = MakeRunContext("envelope", opt.common, session);
  SweepIdentity id;
  id.spec_path = fs::absolute(opt.spec_path).lexically_normal().string();
  id.spec_text = spec.text;
  id.latency_mode = opt.latency_mode.empty() ? spec.latency_mode : opt.latency_mode;
  id.seed = seed;
  id.controllers = controllers;
  id.shard = shard;
  id.shards = shards;
  id.conditions = static_cast<int>(conditions.size());

  std::vector<std::string> tasks;
  for (const EnvelopeCondition& c : conditions)
    if (c.index % shards == shard)
      for (const std::string& ctrl : controllers) tasks.push_back(Key(c.index, ctrl));
  const int expected = static_cast<int>(tasks.size());

  const fs::path sweep_json = ctx.out_dir() / "sweep.json";
  const fs::path results = ctx.out_dir() / "results.csv";
  std::vector<std::string> kept;
  if (opt.resume && fs::exists(results)) {
    if (!fs::exists(sweep_json))
      throw Err("--resume", results.string() + " has no sweep.json beside it");
    std::ifstream in(sweep_json);
    SweepIdentity old;
    try {
      old = SweepIdentity::FromJson(nlohmann::json::parse(in));
    } catch (const std::exception& e) {
      throw Err(sweep_json.string(), std::string("unreadable: ") + e.what());
    }
    if (!old.SameSweep(id) || old.shard != id.shard)
      throw Err("--resume", ctx.out_dir().string() +
                                                " holds a different sweep (spec, seed, controllers, "
                                                "latency mode or shard differ); use another --out");
    kept = ReadResultLines(results);
  }
  std::set<std::string> done;
  {
    std::vector<std::string> unique;
    for (const std::string& l : kept) {
      const ParsedRow r = ParseRow(l, results.string());
      if (done.insert(Key(r.condition, r.controller)).second) unique.push_back(l);
    }
    kept = unique;
  }
  std::vector<std::string> todo;
  for (const std::string& t : tasks)
    if (!done.count(t)) todo.push_back(t);

  ctx.EnsureOutDir();
  ctx.manifest().outputs.push_back("results.csv");
  ctx.manifest().outputs.push_back("sweep.json");
  WriteTextAtomically(sweep_json, id.ToJson().dump(2) + "\n");
  WriteTextAtomically(results, JoinLines(kept));  // also drops a partial last line
  FILE* out = std::fopen(results.c_str(), "a");
  if (out == nullptr) throw Err(results.string(), "cannot open for appending");

  const int jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::fprintf(stderr, "envelope: %s: %d conditions x %zu controllers, shard %d/%d: %d drops, %zu already done, "
                       "%d to run on %s\n",
               opt.spec_path.c_str(), id.conditions, controllers.size(), shard, shards, expected,
               kept.size(), static_cast<int>(todo.size()),
               opt.mpi ? (std::to_string(mpi_size) + " MPI ranks").c_str()
                       : (std::to_string(std::min<int>(jobs, std::max<int>(1, todo.size()))) + " worker processes").c_str());
  Progress progress(static_cast<int>(todo.size()), controllers);
  std::vector<std::string> lines = kept;
  auto sink = [&](const std::string& line) {
    std::fprintf(out, "%s\n", line.c_str());
    std::fflush(out);
    const ParsedRow r = ParseRow(line, "worker");
    lines.push_back(line);
    progress.Add(r.controller, r.success);
  };
  const double cpu_note = 0.0;
  (void)cpu_note;
  const Clock::time_point t0 = Clock::now();
  int lost = 0;
  if (opt.mpi) {
    EnvelopeMpiRun(todo, run_task, sink);
  } else if (!todo.empty()) {
    std::vector<std::string> argv = {"landkit", "envelope", "--worker", "--spec",
                                     fs::absolute(opt.spec_path).string(), "--seed",
                                     std::to_string(seed), "--robot", robot_dir.string()};
    if (!opt.latency_mode.empty()) {
      argv.push_back("--latency-mode");
      argv.push_back(opt.latency_mode);
    }
    lost = RunWorkerProcesses("envelope", todo, jobs, argv, sink);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::fclose(out);
  if (opt.mpi) EnvelopeMpiFinalize();

  const bool complete = static_cast<int>(lines.size()) == expected;
  if (complete) {
    lines = SortedLines(lines, controllers);
    WriteTextAtomically(results, JoinLines(lines));
  }
  const int ran = static_cast<int>(lines.size() - kept.size());
  nlohmann::json extra = {{"drops_run", ran},
                          {"wall_s", wall},
                          {"drops_per_hour", wall > 0 ? 3600.0 * ran / wall : 0.0},
                          {"workers", opt.mpi ? mpi_size : std::min<int>(jobs, std::max<int>(1, todo.size()))},
                          {"executor", opt.mpi ? "mpi" : "processes"}};
  WriteSummaryAndManifest(ctx, spec, id, lines, expected, opt.plots, extra);
  std::printf("  %d drops run in %.1f s wall (%.0f drops/hour); wrote %s\n", ran, wall,
              wall > 0 ? 3600.0 * ran / wall : 0.0, ctx.out_dir().string().c_str());
  if (lost > 0) {
    std::cerr << "landkit envelope: " << lost << " drop(s) did not finish; rerun with --resume\n";
    return common::kExitCheckFailed;
  }
  return common::kExitOk;
}

int RunMerge(const MergeOptions& opt, const CliSession& session) {
  if (opt.inputs.empty()) throw Err("merge", "give the shard directories to merge");
  std::vector<SweepIdentity> ids;
  std::map<std::string, std::string> by_key;
  for (const std::string& dir : opt.inputs) {
    const fs::path sj = fs::path(dir) / "sweep.json";
    std::ifstream in(sj);
    if (!in) throw Err(sj.string(), "cannot open file");
    try {
      ids.push_back(SweepIdentity::FromJson(nlohmann::json::parse(in)));
    } catch (const std::exception& e) {
      throw Err(sj.string(), std::string("unreadable: ") + e.what());
    }
    if (!ids.back().SameSweep(ids.front()))
      throw Err(sj.string(), "is a different sweep from " + opt.inputs.front() +
                                                 "/sweep.json (spec, seed, controllers, latency mode or shard count)");
    const fs::path rc = fs::path(dir) / "results.csv";
    for (const std::string& l : ReadResultLines(rc)) {
      const ParsedRow r = ParseRow(l, rc.string());
      const std::string key = Key(r.condition, r.controller);
      if (!by_key.emplace(key, l).second)
        throw Err("merge", "condition " + std::to_string(r.condition) + " (" + r.controller +
                                               ") is present more than once (again in " + rc.string() + ")");
    }
  }
  const SweepIdentity& first = ids.front();
  std::vector<std::string> missing;
  for (int c = 0; c < first.conditions; ++c)
    for (const std::string& ctrl : first.controllers)
      if (!by_key.count(Key(c, ctrl))) missing.push_back(Key(c, ctrl));
  for (const auto& [key, line] : by_key) {
    const ParsedRow r = ParseRow(line, "merge");
    if (r.condition >= first.conditions ||
        std::find(first.controllers.begin(), first.controllers.end(), r.controller) == first.controllers.end())
      throw Err("merge", "row " + key + " is not a condition of the sweep");
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < std::min<std::size_t>(5, missing.size()); ++i) list += " [" + missing[i] + "]";
    throw Err("merge", std::to_string(missing.size()) + " of " +
                                           std::to_string(first.conditions * first.controllers.size()) +
                                           " drops missing, e.g." + list);
  }
  SweepSpec spec = LoadSweepSpec(first.spec_path);
  if (spec.text != first.spec_text)
    throw Err(first.spec_path, "changed since the shards ran");
  spec.controllers.clear();
  for (const std::string& c : first.controllers) spec.controllers.push_back(ParseDropController(c, "sweep.json"));
  std::vector<std::string> lines;
  for (auto& [k, l] : by_key) lines.push_back(l);
  lines = SortedLines(lines, first.controllers);

  CommonOptions common;
  common.out_dir = opt.out_dir;
  common.seed = first.seed;
  common::RunContext ctx = MakeRunContext("envelope", common, session);
  ctx.EnsureOutDir();
  SweepIdentity id = first;
  id.shard = 0;
  id.shards = 1;
  WriteTextAtomically(ctx.OutputPath("results.csv"), JoinLines(lines));
  WriteTextAtomically(ctx.OutputPath("sweep.json"), id.ToJson().dump(2) + "\n");
  // The merged sweep.json says shards 1 (a whole sweep); the inputs' shard count is recorded here.
  WriteSummaryAndManifest(ctx, spec, id, lines, static_cast<int>(lines.size()), opt.plots,
                          {{"merged_from", opt.inputs}, {"input_shards", first.shards}});
  std::printf("  merged %zu shard directories: %zu rows; wrote %s\n", opt.inputs.size(), lines.size(),
              ctx.out_dir().string().c_str());
  return common::kExitOk;
}

}  // namespace

void RegisterEnvelopeCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<EnvelopeOptions>();
  auto mopt = std::make_shared<MergeOptions>();
  CLI::App* sub = app.add_subcommand(
      "envelope", "Robustness envelopes: sweeps of ODE drops (grid or random), both controllers.");
  AddCommonOptions(*sub, opt->common);
  sub->add_option("--spec", opt->spec_path, "sweep spec YAML (data/envelope/*.yaml)");
  sub->add_option("--controller", opt->controllers, "comma list of landing, pd (default: the spec's)");
  sub->add_option("--jobs", opt->jobs, "worker processes (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--resume", opt->resume, "keep the rows of --out/results.csv, run the rest");
  sub->add_option("--shard", opt->shard, "I/N: run conditions with index % N == I");
  sub->add_flag("--mpi", opt->mpi, "run on MPI ranks (mpirun -np N landkit envelope --mpi ...)");
  sub->add_option("--latency-mode", opt->latency_mode,
                  "landing plan latency mode (default: the spec's, else the controller file's)");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->add_flag("!--no-plots", opt->plots, "skip the PNG plots");
  sub->add_flag("--worker", opt->worker, "internal: run as a worker process")->group("");
  CLI::App* merge = sub->add_subcommand("merge", "Combine the output directories of --shard runs.");
  merge->add_option("--out", mopt->out_dir, "output directory (default out/envelope/)");
  merge->add_option("inputs", mopt->inputs, "shard output directories")->required();
  merge->add_flag("!--no-plots", mopt->plots, "skip the PNG plots");
  merge->callback([mopt, &session]() { session.exit_code = RunMerge(*mopt, session); });
  sub->callback([opt, merge, &session]() {
    if (merge->parsed()) return;
    session.exit_code = RunEnvelope(*opt, session);
  });
}

}  // namespace landkit::analyses
