// `landkit dataset` (dataset_command.h): set-up shared by the coordinator and its workers, the
// worker's solve of one condition, resume, and the final dataset / CSV / manifest outputs.
#include "analyses/dataset_command.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "analyses/condition_sample.h"
#include "analyses/solve_command.h"
#include "analyses/worker_processes.h"
#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/planning/landing_solver.h"
#include "solvers/planning/warmstart/plan_vector.h"
#include "toolkit/common/build_info.h"
#include "toolkit/common/cpu_time.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"
#include "toolkit/common/progress.h"
#include "toolkit/common/text_file.h"
#include "toolkit/learn/dataset.h"

namespace landkit::analyses {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kDatasetFile = "dataset.lkds";
constexpr const char* kRecordsFile = "records.jsonl";
constexpr const char* kMetaFile = "meta.json";

common::ConfigError Err(const std::string& where, const std::string& what) {
  return common::ConfigError(where + ": " + what);
}

struct DatasetOptions {
  CommonOptions common;
  int samples = 2000;
  std::string start = "two_stage";
  std::string ranges = "table1";
  double budget = 2.0;
  bool cpu_budget = false;
  int jobs = 0;  // 0: the number of cores
  bool resume = false;
  std::string robot_dir;
  bool worker = false;  // internal: a worker process
};

// Everything a run is made of, computed alike by the coordinator and every worker.
struct DatasetSetup {
  solvers::LandingNlpOptions nlp;
  std::string nlp_source;
  solvers::IpoptOptions ipopt;
  solvers::StartKind start = solvers::StartKind::kTwoStage;
  ConditionRanges ranges;
  std::vector<solvers::FallCondition> conditions;
  fs::path robot_dir;
  int num_outputs = 0;
  nlohmann::json meta;  // PlanVectorMeta + generation (no counts)
};

DatasetSetup MakeSetup(const DatasetOptions& opt) {
  if (opt.samples < 1) throw common::ConfigError("--samples", std::to_string(opt.samples), "must be >= 1");
  if (opt.jobs < 0) throw common::ConfigError("--jobs", std::to_string(opt.jobs), "must be >= 1");
  if (!std::isfinite(opt.budget) || opt.budget <= 0.0)
    throw common::ConfigError("--budget", common::FormatDouble(opt.budget), "must be a positive number of seconds");
  DatasetSetup s;
  s.start = solvers::ParseStartKind(opt.start);
  if (s.start == solvers::StartKind::kWarm)
    throw common::ConfigError("--start", opt.start, "warm needs a plan per condition; use two_stage or cold");
  if (opt.ranges == "table1") {
    s.ranges = Table1Ranges();
  } else if (opt.ranges == "beyond") {
    s.ranges = BeyondRanges();
  } else {
    throw common::ConfigError("--ranges", opt.ranges, "unknown ranges (valid: table1, beyond)");
  }
  s.nlp = ResolveNlpOptions(opt.common.config_path, "", "", &s.nlp_source);
  s.num_outputs = solvers::PlanVectorSize(s.nlp);
  s.ipopt = solvers::LandingIpoptDefaults();
  s.ipopt.wall_time_budget = opt.budget;
  s.ipopt.budget_on_cpu_time = opt.cpu_budget;
  s.ipopt.Validate();
  s.robot_dir = opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : fs::path(opt.robot_dir);
  const common::RunContext seeds("dataset", {}, {}, opt.common.seed);
  s.conditions = SampleConditions(s.ranges, opt.samples, seeds.MakeRng(kDatasetSampleStream)());

  const common::BuildInfo build = common::GetBuildInfo();
  s.meta = solvers::PlanVectorMeta(s.nlp);
  s.meta["generation"] = {
      {"command", "landkit dataset"},
      {"seed", opt.common.seed},
      {"sampler_stream", kDatasetSampleStream},
      {"samples", opt.samples},
      {"ranges_name", opt.ranges},
      {"ranges", ConditionRangesToJson(s.ranges)},
      {"start", solvers::StartKindName(s.start)},
      {"options_file", s.nlp_source},
      {"nlp", NlpOptionsToJson(s.nlp)},
      {"ipopt", IpoptOptionsToJson(s.ipopt)},
      {"budget_s", opt.budget},
      {"cpu_budget", opt.cpu_budget},
      {"robot_dir", fs::absolute(s.robot_dir).lexically_normal().string()},
      {"build",
       {{"landkit_version", build.landkit_version},
        {"git_revision", build.git_revision},
        {"build_type", build.build_type},
        {"compiler", build.compiler}}}};
  return s;
}

// ---------------------------------------------------------------- one record

// The record of one solved condition (one line of records.jsonl).
struct Record {
  int id = -1;
  std::string status, message, checker_message;
  bool checker_ok = false, kept = false;
  int iterations = 0;
  double cpu_s = 0.0, solve_cpu_s = 0.0, wall_s = 0.0;
  std::vector<double> y;  // kept only
  std::string line;       // as read or written
};

std::string SolveToLine(solvers::LandingSolver& solver, const DatasetSetup& s, int id) {
  const solvers::FallCondition& c = s.conditions.at(static_cast<std::size_t>(id));
  const double cpu0 = common::ThreadCpuSeconds();
  const solvers::LandingSolveResult r = solver.Solve(c, s.start);
  const double cpu = common::ThreadCpuSeconds() - cpu0;
  nlohmann::json j = {{"id", id},
                      {"status", solvers::SolveStatusName(r.status)},
                      {"checker_ok", r.check.ok},
                      {"message", r.message},
                      {"checker_message", r.check.message},
                      {"iterations", r.iterations},
                      {"cpu_s", cpu},
                      {"solve_cpu_s", r.solve_cpu_time},
                      {"wall_s", r.wall_time}};
  bool kept = r.Ok();
  if (kept) {
    std::vector<double> y = solvers::FlattenPlan(solvers::RotatePlanYaw(r.plan, -r.heading_yaw));
    if (!std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); })) {
      kept = false;
      j["checker_message"] = "plan vector has non-finite entries";
    } else {
      j["y"] = std::move(y);
    }
  }
  j["kept"] = kept;
  return j.dump();
}

// Parses and checks one record line; throws common::ConfigError("<source>: ...").
Record ParseRecord(const std::string& line, const std::string& source, const DatasetSetup& s) {
  Record r;
  r.line = line;
  try {
    const nlohmann::json j = nlohmann::json::parse(line);
    r.id = j.at("id").get<int>();
    r.status = j.at("status").get<std::string>();
    r.checker_ok = j.at("checker_ok").get<bool>();
    r.message = j.at("message").get<std::string>();
    r.checker_message = j.at("checker_message").get<std::string>();
    r.iterations = j.at("iterations").get<int>();
    r.cpu_s = j.at("cpu_s").get<double>();
    r.solve_cpu_s = j.at("solve_cpu_s").get<double>();
    r.wall_s = j.at("wall_s").get<double>();
    r.kept = j.at("kept").get<bool>();
    if (r.kept) r.y = j.at("y").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw Err(source, std::string("malformed record: ") + e.what());
  }
  if (r.id < 0 || r.id >= static_cast<int>(s.conditions.size()))
    throw Err(source, "record id " + std::to_string(r.id) + " is not a condition of this run (0.." +
                          std::to_string(s.conditions.size() - 1) + ")");
  if (r.kept && static_cast<int>(r.y.size()) != s.num_outputs)
    throw Err(source, "record " + std::to_string(r.id) + " has " + std::to_string(r.y.size()) +
                          " plan entries, the grid needs " + std::to_string(s.num_outputs));
  return r;
}

// The complete lines of records.jsonl (a trailing line without '\n', cut by a kill, dropped).
std::vector<Record> ReadRecords(const fs::path& path, const DatasetSetup& s, bool* dropped_partial) {
  const std::string text = common::ReadText(path);
  std::vector<Record> out;
  std::size_t pos = 0;
  int line_no = 0;
  *dropped_partial = false;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      *dropped_partial = true;
      break;
    }
    ++line_no;
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty()) continue;
    out.push_back(ParseRecord(line, path.string() + ": line " + std::to_string(line_no), s));
  }
  return out;
}

// The dotted path of the first entry where two JSON values differ ("" if equal); objects are
// compared key by key, anything else as a whole.
std::string FirstJsonDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string sub = path + "." + it.key();
      if (!b.contains(it.key())) return sub;
      const std::string d = FirstJsonDifference(it.value(), b[it.key()], sub);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path + "." + it.key();
    return "";
  }
  return a == b ? "" : path;
}

// The value at a dotted path from FirstJsonDifference ("missing" if absent), as JSON text.
std::string JsonAt(const nlohmann::json& root, const std::string& path) {
  const nlohmann::json* v = &root;
  std::size_t pos = 1;  // after the leading '.'
  while (pos <= path.size()) {
    const std::size_t dot = std::min(path.find('.', pos), path.size());
    const std::string key = path.substr(pos, dot - pos);
    if (!v->is_object() || !v->contains(key)) return "missing";
    v = &(*v)[key];
    pos = dot + 1;
  }
  return v->dump();
}

// Throws common::ConfigError naming the first generation setting of `old_meta` that differs.
void CheckSameRun(const nlohmann::json& old_meta, const DatasetSetup& s, const fs::path& meta_path) {
  solvers::CheckPlanVectorMeta(old_meta, s.nlp, meta_path.string());
  if (!old_meta.contains("generation") || !old_meta["generation"].is_object())
    throw common::ConfigError(meta_path.string(), "generation", "missing");
  nlohmann::json old_gen, gen;
  for (const char* key : {"seed", "sampler_stream", "samples", "ranges_name", "ranges", "start", "nlp", "ipopt",
                          "budget_s", "cpu_budget", "robot_dir"}) {
    old_gen[key] = old_meta["generation"].contains(key) ? old_meta["generation"][key] : nlohmann::json();
    gen[key] = s.meta["generation"][key];
  }
  const std::string d = FirstJsonDifference(old_gen, gen, "");
  if (!d.empty())
    throw Err("--resume", meta_path.string() + ": generation" + d + " was " + JsonAt(old_gen, d) +
                              ", this run has " + JsonAt(gen, d) + "; use the same options or another --out");
}

// ---------------------------------------------------------------- outputs

struct Counts {
  int kept = 0, failed = 0;
  std::map<std::string, int> by_status;
  double cpu_s = 0.0;
  nlohmann::json ToJson(int samples) const {
    return {{"samples", samples}, {"kept", kept}, {"failed", failed}, {"by_status", by_status}};
  }
};

const std::vector<std::string>& ConditionColumns() {
  static const std::vector<std::string> c = {"roll", "pitch", "yaw", "wx", "wy", "wz", "vx", "vy", "vz"};
  return c;
}

void AddCondition(std::vector<common::CsvCell>& cells, const solvers::FallCondition& c) {
  for (int i = 0; i < 3; ++i) cells.emplace_back(c.rpy(i));
  for (int i = 0; i < 3; ++i) cells.emplace_back(c.omega_B(i));
  for (int i = 0; i < 3; ++i) cells.emplace_back(c.v_W(i));
}

// samples.csv, failures.csv and (when every condition has a record) dataset.lkds, from the
// records sorted by id. Returns the counts.
Counts WriteOutputs(common::RunContext& ctx, const DatasetSetup& s, std::vector<Record>& records, bool complete,
                    std::uintmax_t* dataset_bytes) {
  std::sort(records.begin(), records.end(), [](const Record& a, const Record& b) { return a.id < b.id; });
  Counts counts;
  std::vector<std::string> sample_cols = {"id"};
  for (const std::string& c : ConditionColumns()) sample_cols.push_back(c);
  for (const std::string& c : ConditionColumns()) sample_cols.push_back("z_" + c);
  for (const char* c : {"status", "checker_ok", "iterations", "cpu_time", "solve_cpu_time", "wall_time", "kept"})
    sample_cols.push_back(c);
  std::vector<std::string> failure_cols = {"id"};
  for (const std::string& c : ConditionColumns()) failure_cols.push_back(c);
  for (const char* c : {"status", "checker_ok", "message", "checker_message", "iterations", "cpu_time"})
    failure_cols.push_back(c);
  common::CsvWriter samples(ctx.OutputPath("samples.csv"), sample_cols);
  common::CsvWriter failures(ctx.OutputPath("failures.csv"), failure_cols);

  int n_kept = 0;
  for (const Record& r : records) n_kept += r.kept ? 1 : 0;
  learn::WarmStartDataset data;
  data.inputs.resize(n_kept, solvers::kNetworkInputs);
  data.outputs.resize(n_kept, s.num_outputs);
  int row = 0;
  for (const Record& r : records) {
    const solvers::FallCondition& c = s.conditions[static_cast<std::size_t>(r.id)];
    const std::array<double, solvers::kNetworkInputs> z = solvers::NetworkInput(c);
    ++counts.by_status[r.status];
    counts.cpu_s += r.cpu_s;
    std::vector<common::CsvCell> cells = {std::int64_t{r.id}};
    AddCondition(cells, c);
    for (double v : z) cells.emplace_back(v);
    cells.insert(cells.end(), {r.status, std::int64_t{r.checker_ok}, std::int64_t{r.iterations}, r.cpu_s,
                               r.solve_cpu_s, r.wall_s, std::int64_t{r.kept}});
    samples.WriteRow(cells);
    if (r.kept) {
      ++counts.kept;
      data.ids.push_back(r.id);
      for (int j = 0; j < solvers::kNetworkInputs; ++j) data.inputs(row, j) = z[static_cast<std::size_t>(j)];
      for (int j = 0; j < s.num_outputs; ++j) data.outputs(row, j) = r.y[static_cast<std::size_t>(j)];
      ++row;
    } else {
      ++counts.failed;
      std::vector<common::CsvCell> f = {std::int64_t{r.id}};
      AddCondition(f, c);
      f.insert(f.end(), {r.status, std::int64_t{r.checker_ok}, r.message, r.checker_message,
                         std::int64_t{r.iterations}, r.cpu_s});
      failures.WriteRow(f);
    }
  }
  samples.Close();
  failures.Close();
  if (complete) {
    data.meta = s.meta;
    data.meta["generation"]["counts"] = counts.ToJson(static_cast<int>(s.conditions.size()));
    learn::ComputeStatistics(data);
    const fs::path path = ctx.OutputPath(kDatasetFile);
    learn::WriteWarmStartDataset(path.string(), data);
    *dataset_bytes = fs::file_size(path);
  }
  return counts;
}

// User + system CPU time of the terminated, waited-for children (the workers), s.
double ChildrenCpuSeconds() {
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// ---------------------------------------------------------------- the command

int RunWorker(const DatasetSetup& s) {
  const plant::RobotModel model = plant::LoadRobotModel(s.robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);
  solvers::LandingSolver solver(model, srbm, s.nlp, s.ipopt);
  return ServeWorkerTasks([&](const std::string& task) {
    char* end = nullptr;
    const long id = std::strtol(task.c_str(), &end, 10);
    if (end == task.c_str() || *end != '\0' || id < 0 || id >= static_cast<long>(s.conditions.size()))
      throw Err("--worker", "bad task '" + task + "'");
    return SolveToLine(solver, s, static_cast<int>(id));
  });
}

std::vector<std::string> WorkerArgv(const DatasetOptions& opt, const DatasetSetup& s) {
  std::vector<std::string> argv = {"landkit",   "dataset",
                                   "--worker",  "--samples",
                                   std::to_string(opt.samples), "--seed",
                                   std::to_string(opt.common.seed), "--start",
                                   solvers::StartKindName(s.start), "--ranges",
                                   opt.ranges, "--budget",
                                   common::FormatDouble(opt.budget), "--robot",
                                   fs::absolute(s.robot_dir).string()};
  if (opt.cpu_budget) argv.push_back("--cpu-budget");
  if (!opt.common.config_path.empty()) {
    argv.push_back("--config");
    argv.push_back(fs::absolute(opt.common.config_path).string());
  }
  return argv;
}

int RunDataset(const DatasetOptions& opt, const CliSession& session) {
  const DatasetSetup s = MakeSetup(opt);
  if (opt.worker) return RunWorker(s);
  // The robot loads here too, so a bad --robot is an error before any worker starts.
  plant::LoadRobotModel(s.robot_dir.string());

  common::RunContext ctx = MakeRunContext("dataset", opt.common, session);
  const fs::path meta_path = ctx.out_dir() / kMetaFile;
  const fs::path records_path = ctx.out_dir() / kRecordsFile;
  std::vector<Record> records;
  bool dropped_partial = false;
  if (opt.resume && fs::exists(records_path)) {
    if (!fs::exists(meta_path)) throw Err("--resume", records_path.string() + " has no " + kMetaFile + " beside it");
    nlohmann::json old_meta;
    try {
      old_meta = nlohmann::json::parse(common::ReadText(meta_path));
    } catch (const nlohmann::json::exception& e) {
      throw Err(meta_path.string(), std::string("unreadable: ") + e.what());
    }
    CheckSameRun(old_meta, s, meta_path);
    std::vector<Record> read = ReadRecords(records_path, s, &dropped_partial);
    std::vector<bool> seen(s.conditions.size(), false);
    for (Record& r : read) {
      if (seen[static_cast<std::size_t>(r.id)]) continue;  // a condition recorded twice: the first
      seen[static_cast<std::size_t>(r.id)] = true;
      records.push_back(std::move(r));
    }
  }
  std::vector<bool> done(s.conditions.size(), false);
  for (const Record& r : records) done[static_cast<std::size_t>(r.id)] = true;
  std::vector<std::string> todo;
  for (std::size_t i = 0; i < s.conditions.size(); ++i)
    if (!done[i]) todo.push_back(std::to_string(i));

  ctx.EnsureOutDir();
  ctx.manifest().outputs.push_back(kMetaFile);
  ctx.manifest().outputs.push_back(kRecordsFile);
  WriteTextAtomically(meta_path, s.meta.dump(2) + "\n");
  {
    std::string text;
    for (const Record& r : records) text += r.line + "\n";
    WriteTextAtomically(records_path, text);  // also drops a partial last line
  }
  FILE* out = std::fopen(records_path.c_str(), "a");
  if (out == nullptr) throw Err(records_path.string(), "cannot open for appending");

  const int jobs = opt.jobs > 0 ? opt.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::min<int>(jobs, static_cast<int>(todo.size()));
  std::fprintf(stderr, "dataset: %zu conditions (%s, seed %llu, %s start), %zu already done%s, %zu to solve on %d worker processes\n",
               s.conditions.size(), opt.ranges.c_str(), static_cast<unsigned long long>(opt.common.seed),
               solvers::StartKindName(s.start), records.size(), dropped_partial ? " (a partial last line dropped)" : "",
               todo.size(), workers);
  std::optional<common::Progress> progress;
  if (!todo.empty()) progress.emplace("dataset", todo.size());
  std::vector<bool> have = done;
  int duplicates = 0;
  auto sink = [&](const std::string& line) {
    Record r = ParseRecord(line, "worker", s);
    progress->Increment();
    if (have[static_cast<std::size_t>(r.id)]) {
      ++duplicates;
      return;
    }
    have[static_cast<std::size_t>(r.id)] = true;
    std::fprintf(out, "%s\n", line.c_str());
    std::fflush(out);
    records.push_back(std::move(r));
  };
  const Clock::time_point t0 = Clock::now();
  int lost = 0;
  if (!todo.empty()) lost = RunWorkerProcesses("dataset", todo, jobs, WorkerArgv(opt, s), sink);
  if (progress) progress->Finish();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu_workers = ChildrenCpuSeconds();
  if (std::fclose(out) != 0) throw Err(records_path.string(), "write error");
  if (duplicates > 0) throw common::InternalError("landkit dataset", "a worker returned a condition twice");

  const bool complete = records.size() == s.conditions.size();
  std::uintmax_t dataset_bytes = 0;
  const Counts counts = WriteOutputs(ctx, s, records, complete, &dataset_bytes);
  ctx.manifest().results = counts.ToJson(static_cast<int>(s.conditions.size()));
  ctx.manifest().results["complete"] = complete;
  ctx.manifest().results["solved_this_run"] = static_cast<int>(todo.size()) - lost;
  ctx.manifest().results["wall_s"] = wall;
  ctx.manifest().results["cpu_s_solves"] = counts.cpu_s;
  ctx.manifest().results["cpu_s_workers"] = cpu_workers;
  ctx.manifest().results["workers"] = workers;
  ctx.manifest().results["dataset_bytes"] = dataset_bytes;
  ctx.AddTiming("solve", wall);
  nlohmann::json config = s.meta["generation"];
  config["jobs"] = jobs;
  config["resume"] = opt.resume;
  config["omp_num_threads"] = OmpNumThreadsText();
  config["plan_vector"] = s.meta;
  config["plan_vector"].erase("generation");
  ctx.WriteManifestFile(config);

  std::string statuses;
  for (const auto& [name, n] : counts.by_status) statuses += " " + name + " " + std::to_string(n);
  std::printf("dataset: %d of %zu conditions kept, %d failed (status:%s); %.1f s wall, %.1f s CPU in solves "
              "(%.1f s in workers)\n",
              counts.kept, s.conditions.size(), counts.failed, statuses.c_str(), wall, counts.cpu_s, cpu_workers);
  if (!complete) {
    std::cerr << "landkit dataset: " << s.conditions.size() - records.size()
              << " condition(s) have no record (a worker died or a task failed); rerun with --resume\n";
    return common::kExitCheckFailed;
  }
  std::printf("wrote %s (%ju bytes, %d x %d inputs, %d x %d outputs) and %s\n",
              (ctx.out_dir() / kDatasetFile).string().c_str(), dataset_bytes, counts.kept, solvers::kNetworkInputs,
              counts.kept, s.num_outputs, ctx.out_dir().string().c_str());
  return common::kExitOk;
}

}  // namespace

void RegisterDatasetCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<DatasetOptions>();
  CLI::App* sub = app.add_subcommand(
      "dataset", "Training data of the learned warm start: seeded conditions solved, condition -> plan.");
  AddCommonOptions(*sub, opt->common);
  sub->add_option("--samples", opt->samples, "number of conditions")->capture_default_str();
  sub->add_option("--ranges", opt->ranges, "condition ranges: table1 | beyond")->capture_default_str();
  sub->add_option("--start", opt->start, "two_stage | cold")->capture_default_str();
  sub->add_option("--budget", opt->budget, "budget per solve, s")->capture_default_str();
  sub->add_flag("--cpu-budget", opt->cpu_budget,
                "count the budget in solver-thread CPU time (shared, overloaded machines)");
  sub->add_option("--jobs", opt->jobs, "worker processes (default: the number of cores)");
  sub->add_flag("--resume", opt->resume, "keep the records of --out/records.jsonl, solve the rest");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->add_flag("--worker", opt->worker, "internal: run as a worker process")->group("");
  sub->callback([opt, &session]() { session.exit_code = RunDataset(*opt, session); });
}

}  // namespace landkit::analyses
