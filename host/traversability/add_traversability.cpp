// The traversability step as a timed stage after the Pipeline (pipeline.hpp).
#include <chrono>

#include "common/process_cpu_time.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/traversability.hpp"

namespace msstereo {

void addTraversability(PipelineResult& r, const StereoGeometry& geometry,
                       const TraversabilityConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = processCpuMilliseconds();
  r.traversability =
      computeTraversability(r.disparity, r.classes, r.sky, r.confidence, geometry, config);
  r.timings.push_back(
      {"traversability",
       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
       processCpuMilliseconds() - cpu0});
}

}  // namespace msstereo
