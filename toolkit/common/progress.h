// Progress of long work on stderr (count, rate, ETA; stdout carries only results).
// On a terminal one line is redrawn in place ('\r') at most every `tty_interval_s`; otherwise
// (CI logs, files) a full line is printed at most every `log_interval_s`, so logs stay short.
// Not thread-safe: one Progress per loop, updated from one thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace landkit::common {

// "12 s", "3 min 05 s", "2 h 07 min"; "?" for negative or non-finite input.
std::string FormatDuration(double seconds);

// The text of one progress line, e.g. "drops: 120/1000 (12.0%) 35.2/s ETA 25 s".
// total == 0 means unknown: no percentage and no ETA. No rate/ETA before any time has passed.
std::string FormatProgressLine(const std::string& label, std::size_t done, std::size_t total,
                               double elapsed_s);

class Progress {
 public:
  struct Options {
    double tty_interval_s = 0.2;
    double log_interval_s = 5.0;
  };
  // interactive: redraw in place (true for a terminal). The two-argument form writes to
  // std::cerr and detects whether stderr is a terminal.
  Progress(std::string label, std::size_t total);
  Progress(std::string label, std::size_t total, std::ostream& out, bool interactive,
           Options options);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // Calls Finish() if it was not called.
  ~Progress();

  // Sets the number of finished items; prints if the interval since the last print elapsed.
  void Update(std::size_t done);
  void Increment(std::size_t n = 1) { Update(done_ + n); }
  // Prints the final line (count, mean rate, total time) and ends it. Idempotent.
  void Finish();

  std::size_t done() const { return done_; }

 private:
  double Elapsed() const;
  void Print(bool final_line);

  std::string label_;
  std::size_t total_;
  std::ostream& out_;
  bool interactive_;
  Options options_;
  std::chrono::steady_clock::time_point start_;
  double last_print_s_ = -1.0;
  std::size_t done_ = 0;
  std::size_t last_width_ = 0;
  bool finished_ = false;
};

}  // namespace landkit::common
