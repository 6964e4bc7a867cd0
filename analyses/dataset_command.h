// `landkit dataset`: the training data of the learned warm start — a seeded sample of falling
// conditions, each solved with the landing NLP, stored as (network input z, plan vector y).
//
//   landkit dataset [--samples 2000] [--seed S] [--ranges table1|beyond]
//                   [--start two_stage|cold] [--budget 2] [--cpu-budget] [--config NLP.yaml]
//                   [--robot DIR] [--jobs N] [--resume] [--out DIR]
//
// Conditions: SampleConditions (condition_sample.h) over the Table 1 ranges (--ranges beyond:
// the wider sample of bench-solve --beyond), n = --samples, seeded by stream 3 of --seed
// (kDatasetSampleStream). bench-solve, euler-error and box-validate draw their samples from
// stream 0, so a dataset never holds the benchmark sample of the same seed; condition i of a
// dataset is the same for any --samples > i. Each condition is solved with
// solvers::LandingSolver (the --config NLP options, default data/nlp/default.yaml;
// LandingIpoptDefaults() with the --budget, on wall or --cpu-budget CPU time) from --start. A
// sample is kept when LandingSolveResult::Ok() (converged and plan checker clean): its input
// is z = solvers::NetworkInput(condition) and its output
// y = solvers::FlattenPlan(RotatePlanYaw(plan, -heading_yaw)), the plan in the heading frame
// (plan_vector.h).
//
// Parallelism and resume, as the envelope sweeps (worker_processes.h): --jobs N (default: the
// number of cores) worker processes `landkit dataset --worker ...` with OMP_NUM_THREADS=1,
// one condition per task; the coordinator solves nothing itself. Every finished condition is
// appended and flushed to records.jsonl (one JSON object per line: id, status, checker_ok,
// message, checker_message, iterations, cpu_s (the worker thread's CPU time of the solve),
// solve_cpu_s, wall_s and, for a kept sample, y). --resume keeps the complete lines of
// records.jsonl (a line cut short by a kill is dropped) and solves only the missing
// conditions; it refuses (exit 2) a directory made for another grid or formulation
// (solvers::CheckPlanVectorMeta names the field) or with other generation settings (seed,
// samples, ranges, start, NLP or Ipopt options, budget, robot). Without --resume the
// directory's earlier records are discarded.
//
// Output (in --out, default out/dataset/), written once every condition has a record:
//   dataset.lkds    the WarmStartDataset (toolkit/learn/dataset.h), kept samples in id order;
//                   meta = PlanVectorMeta(options) + "generation" {seed, sampler_stream,
//                   samples, ranges, ranges_name, start, options_file, nlp, ipopt, budget_s,
//                   cpu_budget, robot_dir, build, counts {samples, kept, failed, by_status}}
//   samples.csv     every condition: id, roll..vz (as drawn), z_roll..z_vz, status,
//                   checker_ok, iterations, cpu_time, solve_cpu_time, wall_time, kept
//   failures.csv    the conditions not kept: id, roll..vz, status, checker_ok, message,
//                   checker_message, iterations, cpu_time
//   meta.json       the meta without counts, written at the start (what --resume checks)
//   records.jsonl   the appended records (above)
//   manifest.json   with results: kept, failed, by_status, wall_s, cpu_s_solves (sum over
//                   solves), cpu_s_workers (the worker processes' user + system time),
//                   dataset_bytes
// Progress on stderr, a summary on stdout. Exit 0 when every condition has a record (whatever
// was kept: the dataset is a measurement), 1 if a worker died or a task failed (the records so
// far are kept: rerun with --resume), 2 on bad input (unknown option, malformed YAML,
// --samples <= 0, a resume mismatch).
#pragma once

#include <CLI/CLI.hpp>

#include "analyses/cli_common.h"

namespace landkit::analyses {

inline constexpr int kDatasetSampleStream = 3;  // RunContext::MakeRng stream of the conditions

void RegisterDatasetCommand(CLI::App& app, CliSession& session);

}  // namespace landkit::analyses
