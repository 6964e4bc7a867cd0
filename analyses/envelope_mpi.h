// The MPI executor of `landkit envelope --mpi` (built with -DLANDKIT_MPI=ON; Debian's OpenMPI).
//
// Every rank runs the same command line and expands the same conditions; only rank 0 reads and
// writes the output directory. Rank 0 hands out tasks (a task names a condition and a
// controller) to the other ranks dynamically, keeping up to two in flight per rank so a rank
// always has its next drop while rank 0 is busy; rank 0 runs tasks itself in between and appends
// every row (its own and the ones it receives) as it arrives. No rank busy-waits: idle ranks
// poll with MPI_Iprobe and sleep 1 ms (OpenMPI's blocking receives spin a core, and on a small
// machine that core is the one the drops need).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace landkit::analyses {

// True when this binary was built with MPI.
bool EnvelopeMpiBuilt();
// MPI_Init (once); returns this rank and sets *size. Throws common::ConfigError if not built.
int EnvelopeMpiInit(int* size);
void EnvelopeMpiFinalize();

// Run on every rank after EnvelopeMpiInit. Rank 0 passes the tasks still to run (others: empty,
// ignored); `run` turns a task into its results line; `sink` (rank 0 only) receives every line.
void EnvelopeMpiRun(const std::vector<std::string>& tasks,
                    const std::function<std::string(const std::string&)>& run,
                    const std::function<void(const std::string&)>& sink);

}  // namespace landkit::analyses
