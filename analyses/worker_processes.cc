// The worker processes of the sweeps (worker_processes.h); moved here from envelope_command.cc.
#include "analyses/worker_processes.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>

#include "toolkit/common/error.h"

namespace landkit::analyses {
namespace {

common::ConfigError Err(const std::string& where, const std::string& what) {
  return common::ConfigError(where + ": " + what);
}

struct Worker {
  pid_t pid = -1;
  int to = -1, from = -1;
  std::string buffer, task;  // partial input; task in flight ("" = idle)
  bool alive = true;
};

}  // namespace

int RunWorkerProcesses(const std::string& command, const std::vector<std::string>& tasks, int jobs,
                       const std::vector<std::string>& worker_argv,
                       const std::function<void(const std::string&)>& sink) {
  ::signal(SIGPIPE, SIG_IGN);
  std::deque<std::string> pending(tasks.begin(), tasks.end());
  std::vector<Worker> workers(static_cast<std::size_t>(std::min<int>(jobs, static_cast<int>(tasks.size()))));
  std::vector<char*> argv;
  for (const std::string& a : worker_argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (Worker& w : workers) {
    int in_pipe[2], out_pipe[2];
    if (pipe2(in_pipe, O_CLOEXEC) != 0 || pipe2(out_pipe, O_CLOEXEC) != 0)
      throw Err("--jobs", "cannot create a pipe");
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw Err("--jobs", "fork failed");
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      dup2(in_pipe[0], 0);
      dup2(out_pipe[1], 3);
      const int devnull = open("/dev/null", O_WRONLY);
      if (devnull >= 0) dup2(devnull, 1);
      setenv("OMP_NUM_THREADS", "1", 1);
      execv("/proc/self/exe", argv.data());
      _exit(127);
    }
    close(in_pipe[0]);
    close(out_pipe[1]);
    w.pid = pid;
    w.to = in_pipe[1];
    w.from = out_pipe[0];
  }
  auto assign = [&](Worker& w) {
    if (pending.empty()) {
      if (w.to >= 0) close(w.to);
      w.to = -1;
      w.task.clear();
      return;
    }
    w.task = pending.front();
    pending.pop_front();
    const std::string msg = w.task + "\n";
    if (write(w.to, msg.data(), msg.size()) != static_cast<ssize_t>(msg.size())) {
      pending.push_front(w.task);  // the worker is gone; its EOF is handled below
      w.task.clear();
    }
  };
  for (Worker& w : workers) assign(w);
  int lost = 0;
  std::size_t alive = workers.size();
  while (alive > 0) {
    std::vector<pollfd> fds;
    std::vector<Worker*> owners;
    for (Worker& w : workers)
      if (w.alive) {
        fds.push_back({w.from, POLLIN, 0});
        owners.push_back(&w);
      }
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw Err("--jobs", "poll failed");
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *owners[i];
      char buf[65536];
      const ssize_t n = read(w.from, buf, sizeof(buf));
      if (n > 0) {
        w.buffer.append(buf, static_cast<std::size_t>(n));
        std::size_t nl;
        while ((nl = w.buffer.find('\n')) != std::string::npos) {
          const std::string line = w.buffer.substr(0, nl);
          w.buffer.erase(0, nl + 1);
          if (line.rfind("!error ", 0) == 0) {
            std::cerr << "landkit " << command << ": worker " << w.pid << " failed on task " << w.task << ": "
                      << line.substr(7) << "\n";
            ++lost;
          } else {
            sink(line);
          }
          assign(w);
        }
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      // EOF: the worker exited.
      close(w.from);
      if (w.to >= 0) close(w.to);
      w.to = -1;
      w.alive = false;
      --alive;
      int status = 0;
      waitpid(w.pid, &status, 0);
      if (!w.task.empty()) {
        std::cerr << "landkit " << command << ": worker " << w.pid << " died (status " << status
                  << ") while running task " << w.task << "\n";
        ++lost;
        w.task.clear();
      }
    }
    // Tasks left with no live worker to take them (all died).
    if (alive == 0 && !pending.empty()) {
      lost += static_cast<int>(pending.size());
      pending.clear();
    }
  }
  return lost;
}

int ServeWorkerTasks(const std::function<std::string(const std::string&)>& run) {
  FILE* out = fdopen(3, "w");
  if (out == nullptr) throw Err("--worker", "fd 3 is not open (internal option)");
  std::string task;
  while (std::getline(std::cin, task)) {
    std::string line;
    try {
      line = run(task);
    } catch (const std::exception& e) {
      line = std::string("!error ") + e.what();
    }
    for (char& c : line)
      if (c == '\n') c = ' ';
    std::fprintf(out, "%s\n", line.c_str());
    std::fflush(out);
  }
  std::fclose(out);
  return common::kExitOk;
}

void WriteTextAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw common::ConfigError(path.string(), "write", "I/O error");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace landkit::analyses
