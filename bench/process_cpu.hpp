// CPU seconds of the whole process (every thread, user + system), for benchmark counters: the
// Google Benchmark CPU column counts the calling thread only, which misses the work of
// cv::parallel_for_ and of other threads, and wall time on the shared VM is mostly load.
#pragma once

#include <sys/resource.h>

namespace msstereo_bench {

inline double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace msstereo_bench
