#include "toolkit/common/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace landkit::common {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  char buf[48];
  if (seconds < 60.0) {
    std::snprintf(buf, sizeof(buf), "%.0f s", seconds);
  } else if (seconds < 3600.0) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof(buf), "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60.0);
    std::snprintf(buf, sizeof(buf), "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

std::string FormatProgressLine(const std::string& label, std::size_t done, std::size_t total,
                               double elapsed_s) {
  std::string line = label + ": " + std::to_string(done);
  char buf[64];
  if (total > 0) {
    std::snprintf(buf, sizeof(buf), "/%zu (%.1f%%)", total,
                  100.0 * static_cast<double>(done) / static_cast<double>(total));
    line += buf;
  }
  if (elapsed_s > 0.0) {
    const double rate = static_cast<double>(done) / elapsed_s;
    std::snprintf(buf, sizeof(buf), " %.3g/s", rate);
    line += buf;
    if (total > 0 && done < total && rate > 0.0)
      line += " ETA " + FormatDuration(static_cast<double>(total - done) / rate);
  }
  return line;
}

Progress::Progress(std::string label, std::size_t total)
    : Progress(std::move(label), total, std::cerr, isatty(STDERR_FILENO) == 1, Options{}) {}

Progress::Progress(std::string label, std::size_t total, std::ostream& out, bool interactive,
                   Options options)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      interactive_(interactive),
      options_(options),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { Finish(); }

double Progress::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::Update(std::size_t done) {
  done_ = done;
  if (finished_) return;
  const double now = Elapsed();
  const double interval = interactive_ ? options_.tty_interval_s : options_.log_interval_s;
  if (last_print_s_ >= 0.0 && now - last_print_s_ < interval) return;
  // The first line in log mode waits one interval: short loops print only their final line.
  if (!interactive_ && last_print_s_ < 0.0 && now < interval) return;
  last_print_s_ = now;
  Print(false);
}

void Progress::Print(bool final_line) {
  const double elapsed = Elapsed();
  std::string line = FormatProgressLine(label_, done_, total_, elapsed);
  if (final_line) line += " in " + FormatDuration(elapsed);
  if (interactive_) {
    // Pad with spaces to erase the tail of a longer previous line.
    const std::size_t width = line.size();
    if (width < last_width_) line.append(last_width_ - width, ' ');
    last_width_ = width;
    out_ << '\r' << line;
    if (final_line) out_ << '\n';
  } else {
    out_ << line << '\n';
  }
  out_.flush();
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  Print(true);
}

}  // namespace landkit::common
