// The traversability step (ground fit, grid, classes, obstacles, obstacle pixels) per frame at
// 1280x1024 on the simulator's exact disparity of the posts-1-4m scene, against the classified
// point cloud of the same frame as the baseline (one reprojection pass over the same pixels).
// Target: <= 20 ms per frame on the cpu (README "Traversability").
#include <benchmark/benchmark.h>

#include "msstereo/cloud.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/traversability.hpp"
#include "process_cpu.hpp"

namespace {

struct Frame {
  cv::Mat disparity, classes, sky;
  msstereo::StereoGeometry geometry;
};

const Frame& frame() {
  static const Frame f = [] {
    const msstereo::RenderedScene r = msstereo::renderScene(msstereo::namedScene("posts-1-4m"));
    Frame out;
    out.disparity = r.gt_disparity;
    out.classes = r.classes;
    cv::compare(r.classes, msstereo::kClassSky, out.sky, cv::CMP_EQ);
    out.geometry = r.geometry;
    return out;
  }();
  return f;
}

void BM_Traversability(benchmark::State& state) {
  const Frame& f = frame();
  const msstereo::TraversabilityConfig config;
  const double cpu0 = msstereo_bench::processCpuSeconds();
  for (auto _ : state)
    benchmark::DoNotOptimize(msstereo::computeTraversability(f.disparity, f.classes, f.sky,
                                                             cv::Mat(), f.geometry, config));
  // All threads' CPU per frame: an upper bound of the step's wall time on an idle machine (its
  // passes run in cv::parallel_for_), whatever else loads the VM.
  state.counters["cpu_ms_all_threads"] =
      1e3 * (msstereo_bench::processCpuSeconds() - cpu0) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Traversability)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_TraversabilityBaselineClassifiedCloud(benchmark::State& state) {
  const Frame& f = frame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::makeClassifiedCloud(f.disparity, f.classes, f.sky, f.geometry));
}
BENCHMARK(BM_TraversabilityBaselineClassifiedCloud)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
