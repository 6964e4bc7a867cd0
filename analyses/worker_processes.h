// Worker processes of the long sweeps (`landkit envelope`, `landkit dataset`): a coordinator
// that hands tasks one at a time to N fork/exec'd copies of this binary, and the loop such a
// worker runs. Also the atomic whole-file write the sweeps use for their side files.
//
// Why processes and not threads: MUMPS is not thread-safe and a landing drop already runs its
// own plan thread; why exec and not a bare fork: a clean address space and environment per
// worker (OMP_NUM_THREADS=1 put in the environment before exec — the only way to give MUMPS's
// OpenMP one thread, since libgomp reads the variable when it loads), and the worker is the
// same code path a user can run by hand. Workers pull their work: the coordinator writes one
// task line to a worker's stdin and sends the next when the worker's result line arrives on
// fd 3, so slow tasks do not leave other workers idle. Workers die with the coordinator
// (PR_SET_PDEATHSIG). A task line and a result line are single lines without '\n'.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace landkit::analyses {

// Runs `tasks` on min(jobs, tasks) worker processes started as /proc/self/exe with
// `worker_argv` (argv[0] included) and OMP_NUM_THREADS=1; calls sink(line) for every result
// line, in completion order, on the calling thread. A result line "!error <message>" (a task
// that threw in the worker) is reported on stderr as "landkit <command>: worker ... failed on
// task ..." and counted as lost, as is the task of a worker that died. Returns the number of
// lost tasks. Throws common::ConfigError if pipes or processes cannot be created.
int RunWorkerProcesses(const std::string& command, const std::vector<std::string>& tasks, int jobs,
                       const std::vector<std::string>& worker_argv,
                       const std::function<void(const std::string&)>& sink);

// The body of a worker process: reads task lines on stdin until EOF, writes run(task) (one
// line, newlines replaced by spaces) to fd 3 and flushes it; an exception becomes the line
// "!error <what>". Returns common::kExitOk. Throws common::ConfigError if fd 3 is not open
// (the worker was started by hand without it).
int ServeWorkerTasks(const std::function<std::string(const std::string&)>& run);

// Writes `text` to "<path>.tmp" and renames it over `path`. Throws common::ConfigError
// naming the file on an I/O error.
void WriteTextAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace landkit::analyses
