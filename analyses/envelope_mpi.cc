#include "analyses/envelope_mpi.h"

#include <deque>

#include "toolkit/common/error.h"

#ifdef LANDKIT_HAVE_MPI
#include <mpi.h>

#include <chrono>
#include <thread>
#endif

namespace landkit::analyses {

#ifndef LANDKIT_HAVE_MPI

bool EnvelopeMpiBuilt() { return false; }
int EnvelopeMpiInit(int*) {
  throw common::ConfigError("--mpi", "build",
                            "this landkit was built without MPI (configure with -DLANDKIT_MPI=ON)");
}
void EnvelopeMpiFinalize() {}
void EnvelopeMpiRun(const std::vector<std::string>&,
                    const std::function<std::string(const std::string&)>&,
                    const std::function<void(const std::string&)>&) {
  throw common::ConfigError("--mpi", "build", "this landkit was built without MPI");
}

#else

// Debian's sequential MUMPS (which Ipopt links) carries a dummy MPI that exports the C symbols
// MPI_Init, MPI_Comm_rank, MPI_Finalize and MPI_Wtime, and it comes before libmpi in the
// binary's symbol lookup order, so those four names would resolve to the dummy (every rank
// rank 0). The standard's profiling entry points PMPI_* exist only in the real MPI: this file
// calls those for the four and MPI_* for everything else.
namespace {
constexpr int kTagTask = 1, kTagStop = 2, kTagRow = 3;
constexpr int kInFlight = 2;

void Nap() { std::this_thread::sleep_for(std::chrono::milliseconds(1)); }

void SendString(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// Receives the probed message.
std::string ReceiveString(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return s;
}
}  // namespace

bool EnvelopeMpiBuilt() { return true; }

int EnvelopeMpiInit(int* size) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) PMPI_Init(nullptr, nullptr);
  int rank = 0;
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  return rank;
}

void EnvelopeMpiFinalize() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) PMPI_Finalize();
}

void EnvelopeMpiRun(const std::vector<std::string>& tasks,
                    const std::function<std::string(const std::string&)>& run,
                    const std::function<void(const std::string&)>& sink) {
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    std::deque<std::string> queue;
    bool stop = false;
    while (!stop || !queue.empty()) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        std::string msg = ReceiveString(st);
        if (st.MPI_TAG == kTagStop) stop = true;
        else queue.push_back(std::move(msg));
        continue;
      }
      if (queue.empty()) {
        Nap();
        continue;
      }
      const std::string row = run(queue.front());
      queue.pop_front();
      SendString(row, 0, kTagRow);
    }
    return;
  }
  std::deque<std::string> pending(tasks.begin(), tasks.end());
  std::vector<int> in_flight(static_cast<std::size_t>(size), 0);
  std::vector<bool> stopped(static_cast<std::size_t>(size), false);
  std::size_t done = 0;
  auto feed = [&](int r) {
    while (in_flight[r] < kInFlight && !pending.empty()) {
      SendString(pending.front(), r, kTagTask);
      pending.pop_front();
      ++in_flight[r];
    }
    if (pending.empty() && in_flight[r] == 0 && !stopped[r]) {
      SendString("", r, kTagStop);
      stopped[r] = true;
    }
  };
  for (int r = 1; r < size; ++r) feed(r);
  while (done < tasks.size()) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRow, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      const std::string row = ReceiveString(st);
      --in_flight[st.MPI_SOURCE];
      ++done;
      sink(row);
      feed(st.MPI_SOURCE);
      continue;
    }
    if (!pending.empty()) {
      const std::string task = pending.front();
      pending.pop_front();
      sink(run(task));
      ++done;
      continue;
    }
    Nap();
  }
  for (int r = 1; r < size; ++r) feed(r);  // every rank gets its stop
}

#endif

}  // namespace landkit::analyses
