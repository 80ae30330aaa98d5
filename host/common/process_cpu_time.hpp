// CPU time the process has used so far, for the stage timings (StageTiming::cpu_milliseconds).
#pragma once

#include <sys/resource.h>

namespace msstereo {

/// User + system time of the whole process (all threads), milliseconds.
inline double processCpuMilliseconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec * 1e-3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

}  // namespace msstereo
