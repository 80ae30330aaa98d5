// Per-frame time of the CPU pipeline at the paper's size (1280x1024, 100 disparities), plus the
// single-threaded run as the baseline measured in the same process. Input: paper_frame.hpp. The
// time of each stage is bench_stages' BM_PipelineStages.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <sys/resource.h>

#include "msstereo/pipeline.hpp"
#include "paper_frame.hpp"

namespace {

void runFrames(benchmark::State& state, int threads) {
  const msstereo::bench::Frame& f = msstereo::bench::paperSizeFrame();
  msstereo::Config cfg;
  cfg.max_disparity = static_cast<int>(state.range(0));
  cfg.threads = threads;
  int frames = 0;
  msstereo::Pipeline pipeline(cfg);
  benchmark::DoNotOptimize(pipeline.run(f.rgb, f.nir, true).disparity.data);  // warm-up frame
  for (auto _ : state) {
    const auto r = pipeline.run(f.rgb, f.nir, true);
    ++frames;
    benchmark::DoNotOptimize(r.disparity.data);
  }
  // Of the whole benchmark process so far: the largest frame's working set.
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  state.counters["Mpix_per_s"] =
      benchmark::Counter(1280.0 * 1024.0 * frames / 1e6, benchmark::Counter::kIsRate);
}

void BM_PipelineAllCores(benchmark::State& state) {
  cv::setNumThreads(-1);
  runFrames(state, 0);
}
void BM_PipelineSingleThread(benchmark::State& state) {
  runFrames(state, 1);
}

}  // namespace

BENCHMARK(BM_PipelineAllCores)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_PipelineSingleThread)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->Repetitions(1);
