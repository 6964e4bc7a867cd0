// `landkit envelope`: robustness envelopes — sweeps of ODE drops (the drop of `landkit drop`) over
// a grid or a seeded random sample of conditions, under the landing stack and the PD baseline.
//
//   landkit envelope --spec data/envelope/X.yaml [--controller landing,pd] [--jobs N]
//                    [--resume] [--shard I/N] [--mpi] [--latency-mode MODE] [--seed S]
//                    [--no-plots] [--out DIR]
//   landkit envelope merge --out DIR SHARD_DIR...
//
// Spec format and condition numbering: envelope_spec.h. Row format: envelope_run.h.
//
// Parallelism (worker_processes.h). --jobs N (default: the number of cores) starts N worker processes, each a
// fork/exec of this same binary (/proc/self/exe) as `landkit envelope --worker ...` with
// OMP_NUM_THREADS=1 put in its environment before exec — the only way to give MUMPS's OpenMP one
// thread, since libgomp reads the variable when it loads. Why processes and not threads: MUMPS
// is not thread-safe and every landing drop already runs its own plan thread; why exec and not a
// bare fork: a clean address space and environment per worker, and the worker is the same code
// path a user can run by hand. Workers pull their work: the coordinator writes one task
// ("<condition> <controller>") at a time to a worker's stdin and sends the next when the
// worker's result line arrives on fd 3, so slow drops (high falls, many re-plans) do not leave
// other workers idle. Workers die with the coordinator (PR_SET_PDEATHSIG). The coordinator runs
// no drop itself. --mpi replaces the workers by MPI ranks (envelope_mpi.h).
//
// Output (in --out, default out/envelope/): results.csv, one row per drop, appended and flushed
// as each drop finishes (in completion order while running; rewritten in (condition,
// controller) order once every task of the run is done); sweep.json (what was swept: spec text,
// seed, controllers, shard, so --resume and merge can check they continue the same sweep);
// summary.json and a table on stdout (success rate with 95 % Wilson intervals overall, per axis
// bin and per grid cell, failure classes, each claim of the spec: holds or not, per controller);
// plots (gnuplot PNG + script) from reports/envelope_*.gp: success-rate curves with intervals
// per axis (both controllers on one plot) and, for 2-D grids, one heatmap per controller
// coloured by outcome class; manifest.json.
//
// --resume keeps the rows already in results.csv (a line cut short by a kill is dropped) and runs
// only the missing (condition, controller) pairs; the sweep must be the same (else exit 2).
// --shard I/N (0 <= I < N) runs the conditions with index % N == I; `merge` combines the shard
// directories into one, checking that they come from one sweep and that every condition and
// controller is present exactly once (exit 2 naming what is missing or doubled).
//
// Progress goes to stderr: done/total, drops/s, ETA, success so far per controller. Exit 0 when
// every task ran (whatever the outcomes: the envelope is a measurement), 1 if a worker died, 2
// on bad input — a bad spec is rejected before anything is written.
#pragma once

#include <CLI/CLI.hpp>

#include "analyses/cli_common.h"

namespace landkit::analyses {

void RegisterEnvelopeCommand(CLI::App& app, CliSession& session);

}  // namespace landkit::analyses
