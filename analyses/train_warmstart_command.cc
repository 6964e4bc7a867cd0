// `landkit train-warmstart` (train_warmstart_command.h).
#include "analyses/train_warmstart_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "solvers/planning/warmstart/mlp.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/learn/dataset.h"
#include "toolkit/learn/mlp_export.h"
#include "toolkit/learn/train_config.h"
#include "toolkit/learn/train_plugin.h"
#include "toolkit/report/gnuplot.h"

#ifndef LANDKIT_TORCH_PLUGIN
#define LANDKIT_TORCH_PLUGIN ""
#endif

namespace landkit::analyses {
namespace {

namespace fs = std::filesystem;

// The plugin beside the binary (an installed tree), else the one of this build.
std::string TorchPluginPath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path() / learn::kTrainPluginFile;
    if (fs::exists(beside, ec)) return beside.string();
  }
  return LANDKIT_TORCH_PLUGIN;
}

// The output groups of a flattened plan (solvers/planning/warmstart/plan_vector.h): x (12 N),
// then c, f, q (12 (N - 1) each). N from the meta's num_knots, else from the size; empty if the
// outputs are not a plan vector (then only "all" is reported).
struct Group {
  std::string name;
  int begin = 0, end = 0;
};
std::vector<Group> OutputGroups(const nlohmann::json& meta, int n_out) {
  int n = 0;
  if (meta.contains("num_knots") && meta["num_knots"].is_number_integer()) {
    n = meta["num_knots"].get<int>();
  } else if ((n_out + 36) % 48 == 0) {
    n = (n_out + 36) / 48;
  }
  if (n < 2 || 12 * n + 36 * (n - 1) != n_out) return {};
  const int m = 12 * (n - 1);
  return {{"x", 0, 12 * n}, {"c", 12 * n, 12 * n + m}, {"f", 12 * n + m, 12 * n + 2 * m},
          {"q", 12 * n + 2 * m, 12 * n + 3 * m}};
}

}  // namespace

int RunTrainWarmStartCommand(const TrainWarmStartOptions& opt, const CliSession& session) {
  // Every input check before LibTorch is loaded and before any file is written.
  const std::string config_path = opt.common.config_path.empty()
                                      ? ResolveDefaultDataPath(kDefaultTrainConfig).string()
                                      : opt.common.config_path;
  learn::TrainConfig config = learn::LoadTrainConfig(config_path);
  if (opt.seed_given) config.seed = opt.common.seed;
  if (opt.data_path.empty()) throw common::ConfigError("--data", "", "a dataset file is required");
  const learn::WarmStartDataset data = learn::ReadWarmStartDataset(opt.data_path);
  if (data.inputs.rows() == 0) throw common::ConfigError(opt.data_path, "n", "the dataset has no samples");
  const learn::DatasetSplit split = learn::SplitByCondition(
      data.ids, config.train_fraction, config.validation_fraction, config.seed, opt.data_path);

  CommonOptions common = opt.common;
  common.seed = config.seed;  // the manifest records the seed in effect
  common::RunContext ctx = MakeRunContext("train-warmstart", common, session);
  ctx.EnsureOutDir();
  std::cerr << "train-warmstart: " << data.inputs.rows() << " samples (" << split.train_ids.size()
            << " / " << split.validation_ids.size() << " / " << split.test_ids.size()
            << " conditions train / validation / test), MLP " << data.inputs.cols();
  for (const int h : config.hidden) std::cerr << " -> " << h;
  std::cerr << " -> " << data.outputs.cols() << " (" << config.activation << "), up to "
            << config.epochs << " epochs\n";

  const double t_train = ctx.ElapsedSeconds();
  const learn::TrainResult result = learn::TrainWarmStartInPlugin(
      TorchPluginPath(), data, config, split, ctx.OutputPath("warmstart.pt").string());
  ctx.AddTiming("train_wall", ctx.ElapsedSeconds() - t_train);
  ctx.AddTiming("train_cpu", result.train_cpu_seconds);
  if (result.weights.meta.contains("training") &&
      result.weights.meta["training"].contains("torch_version")) {
    ctx.AddVersion("libtorch", result.weights.meta["training"]["torch_version"].get<std::string>());
  }

  const fs::path mlp_path = ctx.OutputPath("warmstart.mlp");
  learn::WriteMlpFile(mlp_path.string(), result.weights);
  const solvers::Mlp net = solvers::Mlp::Load(mlp_path.string());  // what the controller reads

  // The test set through the weights file: physical RMS per group, normalized MSE.
  const int n_out = static_cast<int>(data.outputs.cols());
  const std::vector<Group> groups = OutputGroups(data.meta, n_out);
  std::vector<double> sq(groups.size(), 0.0);
  double sq_all = 0.0, sq_norm = 0.0;
  std::vector<double> z(static_cast<std::size_t>(data.inputs.cols())), y(static_cast<std::size_t>(n_out));
  for (const int row : split.test_rows) {
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = data.inputs(row, static_cast<Eigen::Index>(i));
    net.Predict(z, y);
    for (int j = 0; j < n_out; ++j) {
      const double e = y[static_cast<std::size_t>(j)] - data.outputs(row, j);
      sq_all += e * e;
      sq_norm += (e / data.output_std(j)) * (e / data.output_std(j));
      for (std::size_t g = 0; g < groups.size(); ++g) {
        if (j >= groups[g].begin && j < groups[g].end) sq[g] += e * e;
      }
    }
  }
  const double n_test = static_cast<double>(split.test_rows.size());
  nlohmann::json rms;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    rms[groups[g].name] = std::sqrt(sq[g] / (n_test * (groups[g].end - groups[g].begin)));
  }
  rms["all"] = std::sqrt(sq_all / (n_test * n_out));
  const double test_loss_file = sq_norm / (n_test * n_out);

  {
    common::CsvWriter w(ctx.OutputPath("loss.csv"), {"epoch", "train_loss", "validation_loss"});
    for (const learn::EpochLoss& e : result.curve) {
      w.WriteRow(std::vector<common::CsvCell>{std::int64_t{e.epoch}, e.train, e.validation});
    }
    w.Close();
  }
  {
    common::CsvWriter w(ctx.OutputPath("split.csv"), {"id", "part", "samples"});
    std::map<std::int64_t, std::int64_t> count;
    for (const std::int64_t id : data.ids) ++count[id];
    for (const auto& [ids, part] : {std::pair{&split.train_ids, "train"},
                                    std::pair{&split.validation_ids, "validation"},
                                    std::pair{&split.test_ids, "test"}}) {
      for (const std::int64_t id : *ids) w.WriteRow(std::vector<common::CsvCell>{id, std::string(part), count[id]});
    }
    w.Close();
  }
  report::GnuplotRenderer gp;
  RenderPlotTemplate(ctx, gp, "reports/train_warmstart_loss.gp", "loss.png",
                     "best_epoch = " + std::to_string(result.best_epoch) + "\n");

  nlohmann::json summary;
  summary["samples"] = {{"train", split.train_rows.size()},
                        {"validation", split.validation_rows.size()},
                        {"test", split.test_rows.size()}};
  summary["conditions"] = {{"train", split.train_ids.size()},
                           {"validation", split.validation_ids.size()},
                           {"test", split.test_ids.size()}};
  summary["layers"] = net.LayerSizes();
  summary["activation"] = config.activation;
  summary["epochs_run"] = result.curve.size();
  summary["best_epoch"] = result.best_epoch;
  summary["stopped_early"] = result.stopped_early;
  summary["train_cpu_seconds"] = result.train_cpu_seconds;
  summary["loss_normalized"] = {{"train", result.train_loss},
                                {"validation", result.validation_loss},
                                {"test", result.test_loss},
                                {"test_through_weights_file", test_loss_file}};
  summary["test_rms_physical"] = rms;
  summary["files"] = {{"weights", "warmstart.mlp"}, {"module", "warmstart.pt"}};
  {
    std::ofstream out(ctx.OutputPath("summary.json"));
    out << summary.dump(2) << "\n";
    if (!out) throw common::ConfigError((ctx.out_dir() / "summary.json").string(), "write", "write failed");
  }

  nlohmann::json manifest_config = {{"data", opt.data_path},
                                    {"config", config_path},
                                    {"training", learn::TrainConfigJson(config)},
                                    {"torch_plugin", TorchPluginPath()}};
  ctx.WriteManifestFile(manifest_config);

  std::cout << "train-warmstart: " << result.curve.size() << " epochs (best " << result.best_epoch
            << (result.stopped_early ? ", stopped early" : "") << "), loss train "
            << common::FormatDouble(result.train_loss) << ", validation "
            << common::FormatDouble(result.validation_loss) << ", test "
            << common::FormatDouble(result.test_loss) << " (normalized MSE); "
            << common::FormatDouble(result.train_cpu_seconds) << " s CPU\n"
            << "  test RMS (physical):";
  for (auto it = rms.begin(); it != rms.end(); ++it) {
    std::cout << " " << it.key() << " " << common::FormatDouble(it.value().get<double>());
  }
  std::cout << "\n  wrote " << mlp_path.string() << "\n";
  return common::kExitOk;
}

void RegisterTrainWarmStartCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<TrainWarmStartOptions>();
  CLI::App* sub = app.add_subcommand(
      "train-warmstart",
      "train the warm-start network (LibTorch MLP) on a dataset and export it for solvers::Mlp");
  sub->add_option("--data", opt->data_path, "dataset file of `landkit dataset`")
      ->capture_default_str()
      ->type_name("FILE");
  AddCommonOptions(*sub, opt->common);
  sub->callback([opt, sub, &session] {
    opt->seed_given = sub->get_option("--seed")->count() > 0;
    session.exit_code = RunTrainWarmStartCommand(*opt, session);
  });
}

}  // namespace landkit::analyses
