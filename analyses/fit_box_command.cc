#include "analyses/fit_box_command.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "solvers/planning/landing_nlp.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/fit/box_fit.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultBaseBox = "data/nlp/box_hand_tuned.yaml";

std::string Num(double v) { return common::FormatDouble(v); }

// Writes `box` in the LoadBoxParams format (data/nlp/box_hand_tuned.yaml) with provenance.
void WriteBoxYaml(const std::filesystem::path& path, const solvers::BoxParams& box,
                  const std::string& provenance) {
  std::ofstream out(path);
  if (!out) throw common::ConfigError(path.string(), "", "cannot write");
  out << provenance;
  out << "b_max_x: " << Num(box.b_max_x) << "          # m\n"
      << "b_max_y: " << Num(box.b_max_y) << "          # m\n"
      << "v_max: " << Num(box.v_max) << "             # m/s\n"
      << "velocity_adaptive: " << (box.velocity_adaptive ? "true" : "false") << "\n"
      << "x_half: " << Num(box.x_half) << "            # m\n"
      << "y_outboard: " << Num(box.y_outboard) << "        # m\n"
      << "y_inboard: " << Num(box.y_inboard) << "         # m\n"
      << "z_min: " << Num(box.z_min) << "             # m\n"
      << "z_max: " << Num(box.z_max) << "             # m\n";
  if (!out) throw common::ConfigError(path.string(), "", "write failed");
}

std::string PmText(const fit::FitParam& p) {
  std::ostringstream s;
  s << Num(p.value);
  if (p.fixed) s << " (fixed)";
  else s << " +- " << Num(p.std_error) << (p.at_bound ? " (at bound)" : "");
  return s.str();
}

void WriteSampleCsv(const std::filesystem::path& path, const fit::FitResult& r,
                    const std::vector<fit::FootSample>& rows, char axis_or_angle) {
  common::CsvWriter w(path, {"leg", "pair", "speed", "velocity_angle_x", "observed", "model",
                             "residual"});
  for (size_t k = 0; k < r.residuals.size(); ++k) {
    const fit::FootSample& s = rows[static_cast<size_t>(r.sample_index[k])];
    double observed = 0.0, speed = 0.0;
    if (axis_or_angle == 'a') {
      observed = s.foot_angle_x;
      speed = std::hypot(s.v_x, s.v_y);
    } else {
      observed = fit::FootReach(s, axis_or_angle);
      speed = std::abs(axis_or_angle == 'x' ? s.v_x : s.v_y);
    }
    w.WriteRow(std::vector<common::CsvCell>{std::int64_t{s.leg}, std::int64_t{s.leg < 2 ? 0 : 1},
                                            speed, s.velocity_angle_x, observed,
                                            observed + r.residuals[k], r.residuals[k]});
  }
  w.Close();
}

}  // namespace

int RunFitBoxCommand(const FitBoxOptions& opt, const CliSession& session) {
  RejectConfigFile("fit-box", opt.common);
  if (opt.data_path.empty()) throw common::ConfigError("--data", "", "a foot table CSV is required");
  fit::FitOptions fo;
  fo.loss = fit::ParseLoss(opt.loss);
  fo.loss_scale = opt.loss_scale;
  fo.fit_v_max = opt.fit_v_max;
  const std::filesystem::path base_path =
      opt.base_box.empty() ? ResolveDefaultDataPath(kDefaultBaseBox) : std::filesystem::path(opt.base_box);
  const solvers::BoxParams base = solvers::LoadBoxParams(base_path.string());
  fo.v_max = base.v_max;
  fo.Validate();

  // All input checks (and fits, which reject degenerate data) before any file is written.
  const fit::FootTable table = fit::ReadFootTable(opt.data_path);
  const fit::FitResult angle = fit::FitFootAngle(table.rows, fo);
  const fit::FitResult bx = fit::FitBoxWidening(table.rows, 'x', fo);
  const fit::FitResult by = fit::FitBoxWidening(table.rows, 'y', fo);
  if (opt.bootstrap < 0 || opt.bootstrap == 1)
    throw common::ConfigError("--bootstrap", std::to_string(opt.bootstrap), "must be 0 (off) or >= 2");
  // Condition-level bootstrap standard errors, one independent seeded stream per fit.
  std::map<std::string, fit::BootstrapResult> boot;
  if (opt.bootstrap > 0) {
    boot["foot_angle"] = fit::BootstrapFit(
        table.rows, [&](const std::vector<fit::FootSample>& r) { return fit::FitFootAngle(r, fo); },
        opt.bootstrap, opt.common.seed * 3 + 0);
    boot["box_x"] = fit::BootstrapFit(
        table.rows, [&](const std::vector<fit::FootSample>& r) { return fit::FitBoxWidening(r, 'x', fo); },
        opt.bootstrap, opt.common.seed * 3 + 1);
    boot["box_y"] = fit::BootstrapFit(
        table.rows, [&](const std::vector<fit::FootSample>& r) { return fit::FitBoxWidening(r, 'y', fo); },
        opt.bootstrap, opt.common.seed * 3 + 2);
  }
  auto boot_se = [&](const fit::FitResult& r, size_t k) {
    auto it = boot.find(r.problem);
    return it == boot.end() ? std::nan("") : it->second.std_error[k];
  };
  auto boot_text = [&](const fit::FitResult& r, const std::string& name) {
    for (size_t k = 0; k < r.params.size(); ++k)
      if (r.params[k].name == name && !r.params[k].fixed && std::isfinite(boot_se(r, k)))
        return " (bootstrap +- " + Num(boot_se(r, k)) + ")";
    return std::string();
  };

  common::RunContext ctx = MakeRunContext("fit-box", opt.common, session);
  ctx.EnsureOutDir();

  solvers::BoxParams fitted = base;
  fitted.b_max_x = bx.Param("b_max").value;
  fitted.b_max_y = by.Param("b_max").value;
  if (opt.fit_v_max) fitted.v_max = bx.Param("v_max").value;
  fitted.velocity_adaptive = true;
  std::ostringstream prov;
  prov << "# Kinematic box fitted by `landkit fit-box` (toolkit/fit/box_fit.h) from "
       << opt.data_path << "\n# (" << table.rows.size() << " usable rows of " << table.rows_read
       << "), loss " << fit::LossName(fo.loss) << "; base box " << base_path.string() << ".\n"
       << "# b_max_x = " << PmText(bx.Param("b_max")) << boot_text(bx, "b_max") << " m (base "
       << PmText(bx.Param("base"))
       << ", residual RMS " << Num(bx.rms) << " m)\n"
       << "# b_max_y = " << PmText(by.Param("b_max")) << boot_text(by, "b_max") << " m (base "
       << PmText(by.Param("base"))
       << ", residual RMS " << Num(by.rms) << " m)\n"
       << "# v_max = " << PmText(bx.Param("v_max")) << " m/s. Other keys copied from the base box.\n";
  const std::filesystem::path yaml_path = ctx.OutputPath("box_fitted.yaml");
  WriteBoxYaml(yaml_path, fitted, prov.str());
  solvers::LoadBoxParams(yaml_path.string());  // the file must be what `solve` reads

  {
    common::CsvWriter w(ctx.OutputPath("fit_params.csv"),
                        {"problem", "param", "value", "std_error", "lower", "upper", "fixed",
                         "at_bound", "rms", "sigma_hat", "num_residuals", "bootstrap_std_error"});
    for (const fit::FitResult* r : {&angle, &bx, &by}) {
      for (size_t k = 0; k < r->params.size(); ++k) {
        const fit::FitParam& p = r->params[k];
        w.WriteRow(std::vector<common::CsvCell>{
            r->problem, p.name, p.value, p.std_error, p.lower, p.upper,
            std::int64_t{p.fixed ? 1 : 0}, std::int64_t{p.at_bound ? 1 : 0}, r->rms,
            r->sigma_hat, static_cast<std::int64_t>(r->residuals.size()), boot_se(*r, k)});
      }
    }
    w.Close();
  }
  WriteSampleCsv(ctx.OutputPath("foot_angle.csv"), angle, table.rows, 'a');
  WriteSampleCsv(ctx.OutputPath("box_x.csv"), bx, table.rows, 'x');
  WriteSampleCsv(ctx.OutputPath("box_y.csv"), by, table.rows, 'y');
  {
    common::CsvWriter w(ctx.OutputPath("box_curves.csv"),
                        {"speed", "b_x_fitted", "b_x_hand", "b_y_fitted", "b_y_hand"});
    double v_hi = 3.0;  // the curves cover the data's speeds
    for (const fit::FootSample& s : table.rows) v_hi = std::max({v_hi, std::abs(s.v_x), std::abs(s.v_y)});
    for (int i = 0; i <= 60; ++i) {
      const double v = v_hi * i / 60.0;
      w.WriteRow({v, fit::WideningModel(0.0, fitted.b_max_x, fitted.v_max, v),
                  fit::WideningModel(0.0, base.b_max_x, base.v_max, v),
                  fit::WideningModel(0.0, fitted.b_max_y, fitted.v_max, v),
                  fit::WideningModel(0.0, base.b_max_y, base.v_max, v)});
    }
    w.Close();
  }

  std::ostringstream rep;
  rep << "# fit-box report\n\nData: " << opt.data_path << " (" << table.rows.size()
      << " usable rows, " << table.rows_skipped << " skipped). Loss: " << fit::LossName(fo.loss)
      << ". Standard errors: Ceres covariance (DENSE_SVD) x sigma_hat^2 (assumes independent "
         "rows); bootstrap: "
      << (boot.empty() ? std::string("off")
                       : std::to_string(opt.bootstrap) + " condition-level resamples (" +
                             std::to_string(boot.begin()->second.clusters) +
                             " conditions; the legs of a condition stay together)")
      << ".\n\n| problem | parameter | value | std. error | bootstrap std. error | note |\n"
         "|---|---|---|---|---|---|\n";
  for (const fit::FitResult* r : {&angle, &bx, &by}) {
    for (size_t k = 0; k < r->params.size(); ++k) {
      const fit::FitParam& p = r->params[k];
      rep << "| " << r->problem << " | " << p.name << " | " << Num(p.value) << " | "
          << (p.fixed ? std::string("fixed") : Num(p.std_error)) << " | "
          << (p.fixed || !std::isfinite(boot_se(*r, k)) ? std::string("") : Num(boot_se(*r, k)))
          << " | " << (p.at_bound ? "at bound" : "") << " |\n";
    }
  }
  rep << "\n| problem | residuals | RMS | sigma_hat | converged |\n|---|---|---|---|---|\n";
  for (const fit::FitResult* r : {&angle, &bx, &by})
    rep << "| " << r->problem << " | " << r->residuals.size() << " | " << Num(r->rms) << " | "
        << Num(r->sigma_hat) << " | " << (r->converged ? "yes" : "no") << " |\n";
  rep << "\nFitted box: b_max_x = " << Num(fitted.b_max_x) << " m (hand-tuned "
      << Num(base.b_max_x) << "), b_max_y = " << Num(fitted.b_max_y) << " m (hand-tuned "
      << Num(base.b_max_y) << "), v_max = " << Num(fitted.v_max) << " m/s -> box_fitted.yaml\n";
  {
    std::ofstream out(ctx.OutputPath("report.md"));
    out << rep.str();
  }

  // Plots from the templates in reports/ (variables prepended, like `landkit drop`).
  report::GnuplotRenderer gp;
  report::GnuplotRenderer gp_tall(report::GnuplotOptions{"gnuplot", 1000, 1000, false, nullptr});
  const std::string vars =
      "slope_front = " + Num(angle.Param("slope_front").value) +
      "\noffset_front = " + Num(angle.Param("offset_front").value) +
      "\nslope_hind = " + Num(angle.Param("slope_hind").value) +
      "\noffset_hind = " + Num(angle.Param("offset_hind").value) +
      "\nbase_x = " + Num(bx.Param("base").value) + "\nbase_y = " + Num(by.Param("base").value) +
      "\nb_max_x = " + Num(fitted.b_max_x) + "\nb_max_y = " + Num(fitted.b_max_y) +
      "\nv_max = " + Num(fitted.v_max) + "\n";
  for (const std::string name : {"foot_angle", "residuals", "box"}) {
    // Three stacked panels need the height (their y tics overlap at 600 px).
    RenderPlotTemplate(ctx, name == "residuals" ? gp_tall : gp, "reports/fit_box_" + name + ".gp",
                       "fit_box_" + name + ".png", vars);
  }

  nlohmann::json config = {{"data", opt.data_path},    {"loss", fit::LossName(fo.loss)},
                           {"loss_scale", opt.loss_scale}, {"fit_v_max", opt.fit_v_max},
                           {"base_box", base_path.string()}, {"bootstrap", opt.bootstrap},
                           {"seed", opt.common.seed}};
  ctx.WriteManifestFile(config);

  std::cout << "fit-box: " << table.rows.size() << " rows, loss " << fit::LossName(fo.loss) << "\n"
            << "  foot angle front: slope " << PmText(angle.Param("slope_front"))
            << boot_text(angle, "slope_front") << ", offset "
            << PmText(angle.Param("offset_front")) << " rad\n"
            << "  foot angle hind:  slope " << PmText(angle.Param("slope_hind"))
            << boot_text(angle, "slope_hind") << ", offset "
            << PmText(angle.Param("offset_hind")) << " rad (RMS " << Num(angle.rms) << ")\n"
            << "  box x: b_max " << PmText(bx.Param("b_max")) << boot_text(bx, "b_max") << " m, base "
            << PmText(bx.Param("base")) << " m (RMS " << Num(bx.rms) << ")\n"
            << "  box y: b_max " << PmText(by.Param("b_max")) << boot_text(by, "b_max") << " m, base "
            << PmText(by.Param("base")) << " m (RMS " << Num(by.rms) << ")\n"
            << "  wrote " << yaml_path.string() << "\n";
  return common::kExitOk;
}

void RegisterFitBoxCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<FitBoxOptions>();
  CLI::App* sub = app.add_subcommand(
      "fit-box", "fit the velocity-dependent kinematic box (Ceres) from a foot table CSV");
  sub->add_option("--data", opt->data_path, "foot table CSV (landkit foot-sweep; columns in "
                                            "toolkit/fit/box_fit.h)")
      ->type_name("F.csv");
  sub->add_option("--loss", opt->loss, "robust loss: huber, cauchy or none (default huber)");
  sub->add_option("--loss-scale", opt->loss_scale,
                  "loss scale in residual units (default 0: tuned from the data)");
  sub->add_flag("--fit-v-max", opt->fit_v_max, "also fit v_max (needs data beyond the kink)");
  sub->add_option("--bootstrap", opt->bootstrap,
                  "condition-level bootstrap replicates for standard errors (0: off)")
      ->capture_default_str();
  sub->add_option("--base-box", opt->base_box,
                  "box YAML whose other keys are kept (default data/nlp/box_hand_tuned.yaml)");
  AddCommonOptions(*sub, opt->common);
  sub->callback([opt, &session] { session.exit_code = RunFitBoxCommand(*opt, session); });
}

}  // namespace landkit::analyses
