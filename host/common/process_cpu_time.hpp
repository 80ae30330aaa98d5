// CPU time and page faults of the process so far, for the stage timings (StageTiming) and the
// per-frame counts in report.json.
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

/// Minor page faults of the process so far (pages the kernel handed out fresh or mapped again):
/// unlike a time, a count that a busy machine does not change.
inline long processMinorPageFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

}  // namespace msstereo
