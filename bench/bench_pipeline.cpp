// Per-frame time of the CPU pipeline at the paper's size (1280x1024, 100 disparities), stage by
// stage, plus the single-threaded run as the baseline measured in the same process.
// Input: the xspectral-middlebury teddy pair scaled to 1280x1024 when the shared data is present,
// otherwise the built-in demo scene rendered at that size.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/resource.h>

#include <map>

#include "msstereo/pipeline.hpp"
#include "msstereo/synth.hpp"

namespace {

struct Frame {
  cv::Mat rgb, nir;
};

const Frame& paperSizeFrame() {
  static Frame f = [] {
    Frame fr;
    const std::string dir = std::string(MSSTEREO_BENCH_DATA_DIR) + "/xspectral-middlebury/teddy/";
    fr.rgb = cv::imread(dir + "rgb.png", cv::IMREAD_COLOR);
    fr.nir = cv::imread(dir + "nir.png", cv::IMREAD_GRAYSCALE);
    if (fr.rgb.empty() || fr.nir.empty()) {
      msstereo::SynthOptions o;
      o.width = 1280, o.height = 1024, o.focal_px = 1100;
      const auto s = msstereo::renderDemoScene(o);
      fr.rgb = s.rgb, fr.nir = s.nir;
    } else {
      cv::resize(fr.rgb, fr.rgb, cv::Size(1280, 1024), 0, 0, cv::INTER_CUBIC);
      cv::resize(fr.nir, fr.nir, cv::Size(1280, 1024), 0, 0, cv::INTER_CUBIC);
    }
    return fr;
  }();
  return f;
}

void runFrames(benchmark::State& state, int threads) {
  const Frame& f = paperSizeFrame();
  msstereo::Config cfg;
  cfg.max_disparity = static_cast<int>(state.range(0));
  cfg.threads = threads;
  std::map<std::string, double> stage_ms;
  int frames = 0;
  msstereo::Pipeline pipeline(cfg);
  benchmark::DoNotOptimize(pipeline.run(f.rgb, f.nir, true).disparity.data);  // warm-up frame
  for (auto _ : state) {
    const auto r = pipeline.run(f.rgb, f.nir, true);
    for (const auto& s : r.timings) stage_ms[s.stage] += s.milliseconds;
    ++frames;
    benchmark::DoNotOptimize(r.disparity.data);
  }
  for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = ms / frames;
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
