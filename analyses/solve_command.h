// `landkit solve`: one landing trajectory optimization for one falling condition.
//
//   landkit solve --roll R --pitch P --yaw Y --wx .. --wy .. --wz .. --vx .. --vy .. --vz ..
//                 [--start cold|two-stage|warm] [--warm-from knots.csv] [--config NLP.yaml]
//                 [--scenario S.yaml] [--box-params BOX.yaml] [--transcription NAME]
//                 [--budget S] [--linear-solver mumps|structured] [--robot DIR] [--out DIR]
//
// The condition comes from the scenario file (if given) and the flags override single values.
// Writes to --out (default out/solve/): knots.csv (one row per knot: t, state, and the
// interval's feet, forces, joint angles, torques — nan on the last knot, which has no
// interval), multipliers.csv (index, lambda, z_l, z_u of the final NLP iterate, nan past
// each vector's length; --warm-from reads it back from beside knots.csv), summary.json, plots (grf, body_height, pitch_roll, foot_heights, joint_torques;
// PNG + gnuplot script each) and manifest.json. Exit 0 if the solve converged and the plan
// checker is clean, 1 otherwise (files are written either way), 2 on bad input.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "analyses/cli_common.h"
#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/landing_solver.h"

namespace landkit::analyses {

// The shipped warm-start network (`landkit train-warmstart` output, data/warmstart/README.md),
// the default of `solve --start nn`, `bench-solve --starts nn` and the controller's planner.
inline constexpr const char* kDefaultWarmStartNetwork = "data/warmstart/warmstart.mlp";

struct SolveCommandOptions {
  CommonOptions common;
  std::string scenario_path;   // --scenario
  std::string box_params_path; // --box-params
  std::string robot_dir;       // --robot (empty: data/robots/mini_cheetah)
  std::string start = "two_stage";
  std::string warm_from;       // --warm-from: knots.csv of an earlier solve (start = warm)
  std::string network;         // --network: weights file of --start nn (default: the shipped one)
  std::string transcription;   // empty: the config's
  std::string objective;       // --objective: empty = the config's
  bool warm_primal_only = false;  // --warm-primal-only: ignore multipliers.csv
  double budget = 2.0;         // s, whole solve
  int print_level = 0;         // Ipopt console output
  std::string linear_solver = "structured";  // --linear-solver: structured | mumps
  std::string nlp_solver = "ipopt";          // --nlp-solver: ipopt | ipm
  // Condition flags; NaN = not given (scenario value or 0; v_z default -3).
  double roll, pitch, yaw, wx, wy, wz, vx, vy, vz;
  SolveCommandOptions();
};

// Scenario file (data/scenarios/*.yaml), strict: `description` (string), `condition` with
// `rpy`, `omega_B`, `v_W` (3 numbers each), optional `start`. Throws common::ConfigError.
struct Scenario {
  std::string description;
  solvers::FallCondition condition;
  std::string start;  // empty if absent
};
Scenario LoadScenario(const std::string& path);

// The NLP options: --config if given, else data/nlp/default.yaml if present, else the
// built-in defaults; then --box-params and --transcription overrides. `source` says which.
solvers::LandingNlpOptions ResolveNlpOptions(const std::string& config_path,
                                             const std::string& box_params_path,
                                             const std::string& transcription,
                                             std::string* source);

nlohmann::json ConditionToJson(const solvers::FallCondition& c);
nlohmann::json NlpOptionsToJson(const solvers::LandingNlpOptions& o);
nlohmann::json IpoptOptionsToJson(const solvers::IpoptOptions& o);
nlohmann::json SolveResultToJson(const solvers::LandingSolveResult& r);

// knots.csv as described above. Throws common::ConfigError on I/O error.
void WriteKnotsCsv(const std::filesystem::path& path, const solvers::LandingPlan& plan);
// Reads a knots.csv written by WriteKnotsCsv back into a plan (the warm start of the CLI).
solvers::LandingPlan ReadKnotsCsv(const std::filesystem::path& path);
// multipliers.csv: one row per index 0..max(n, m)-1. Read fills warm.lambda (m), z_l, z_u (n);
// throws common::ConfigError for a malformed file, non-finite entries or other sizes.
void WriteMultipliersCsv(const std::filesystem::path& path, const std::vector<double>& lambda,
                         const std::vector<double>& z_l, const std::vector<double>& z_u);
void ReadMultipliersCsv(const std::filesystem::path& path, int n, int m,
                        solvers::LandingWarmStart& warm);

int RunSolveCommand(const SolveCommandOptions& options, const CliSession& session);

}  // namespace landkit::analyses
