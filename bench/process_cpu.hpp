// CPU seconds of the whole process (every thread, user + system), for benchmark counters: the
// Google Benchmark CPU column counts the calling thread only, which misses the work of
// cv::parallel_for_ and of other threads, and wall time on the shared VM is mostly load. The same
// clock as the Pipeline's stage CPU times (host/common/process_cpu_time.hpp).
#pragma once

#include "common/process_cpu_time.hpp"

namespace msstereo_bench {

inline double processCpuSeconds() {
  return 1e-3 * msstereo::processCpuMilliseconds();
}

}  // namespace msstereo_bench
