// Soak: many frames through one Pipeline at 640x512 (issue 12), with resident memory sampled
// after the first frame and at the end, so a leak or a growing cache shows as rss_growth_mb.
// Registered only when MSSTEREO_SOAK_FRAMES is set (it runs for minutes to an hour):
//   MSSTEREO_SOAK_FRAMES=10000 build/msstereo_bench --benchmark_filter=Soak
// Input: the real teddy pair (xspectral-middlebury) scaled to 640x512; the post-hedge scene when
// the shared data is absent.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/pipeline.hpp"
#include "msstereo/scene.hpp"

namespace {

/// Resident set size now (not the peak), from /proc/self/statm, in MiB.
double residentMb() {
  long pages = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1;
  const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  if (n != 2) return -1;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1 << 20);
}

void soak(benchmark::State& state, long frames) {
  const std::string dir = std::string(MSSTEREO_BENCH_DATA_DIR) + "/xspectral-middlebury/teddy/";
  cv::Mat rgb = cv::imread(dir + "rgb.png", cv::IMREAD_COLOR);
  cv::Mat nir = cv::imread(dir + "nir.png", cv::IMREAD_GRAYSCALE);
  if (rgb.empty() || nir.empty()) {
    msstereo::SceneSpec spec = msstereo::namedScene("post-hedge");
    msstereo::resizeSceneRig(spec, 640, 512);
    const msstereo::RenderedScene scene = msstereo::renderScene(spec);
    rgb = scene.rgb, nir = scene.nir;
  } else {
    cv::resize(rgb, rgb, cv::Size(640, 512), 0, 0, cv::INTER_AREA);
    cv::resize(nir, nir, cv::Size(640, 512), 0, 0, cv::INTER_AREA);
  }
  msstereo::Config config;
  config.max_disparity = 64;
  msstereo::Pipeline pipeline(config);
  for (auto _ : state) {
    benchmark::DoNotOptimize(pipeline.run(rgb, nir, true).disparity.data);
    const double start = residentMb();
    // Two samples could miss a leak that a cache later frees; a sample every tenth of the run
    // (printed as it goes, so an hour-long run shows progress) shows the whole curve.
    const long step = std::max(1L, frames / 10);
    double highest = start;
    for (long i = 1; i < frames; ++i) {
      benchmark::DoNotOptimize(pipeline.run(rgb, nir, true).disparity.data);
      if ((i + 1) % step == 0 || i + 1 == frames) {
        const double now = residentMb();
        highest = std::max(highest, now);
        std::fprintf(stderr, "soak: frame %ld of %ld, resident %.1f MB\n", i + 1, frames, now);
      }
    }
    const double end = residentMb();
    state.counters["rss_highest_mb"] = highest;
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["rss_start_mb"] = start;
    state.counters["rss_end_mb"] = end;
    state.counters["rss_growth_mb"] = end - start;
  }
}

// A static initialiser runs before BENCHMARK_MAIN parses the command line, as BENCHMARK() does.
const bool kRegistered = [] {
  const char* env = std::getenv("MSSTEREO_SOAK_FRAMES");
  const long frames = env != nullptr ? std::strtol(env, nullptr, 10) : 0;
  if (frames < 2) return false;
  benchmark::RegisterBenchmark("Soak/640x512", soak, frames)
      ->Iterations(1)
      ->Unit(benchmark::kSecond);
  return true;
}();

}  // namespace
