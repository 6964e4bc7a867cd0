// CPU time of the calling thread, the one clock every solve time, budget and benchmark of the
// project reads (on a shared, loaded machine wall time measures the neighbours as much as the
// work). Header-only, so that libraries that do not link landkit_common (the structured KKT
// solver Ipopt loads) use it too. No allocation; safe on any thread.
#pragma once

#include <time.h>

namespace landkit::common {

// Seconds of CPU time this thread has used (CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace landkit::common
