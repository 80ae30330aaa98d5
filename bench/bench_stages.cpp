// Stage-by-stage throughput of the CPU reference at 1280x1024 with 100 disparities, on random
// edge images (the cost of these stages does not depend on content). Single-threaded and
// all-core variants run in the same process so each is its own baseline.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"

namespace {

constexpr int kW = 1280, kH = 1024, kMaxD = 100;

const cv::Mat& randomGray() {
  static cv::Mat m = [] {
    cv::Mat g(kH, kW, CV_8UC1);
    cv::RNG rng(7);
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    return g;
  }();
  return m;
}

struct Descriptors {
  msstereo::DescriptorImage ref_local, ref_area, other_local, other_area;
};

const Descriptors& randomDescriptors() {
  static Descriptors d = [] {
    const cv::Mat e = msstereo::laplaceEdges(randomGray());
    const auto lp = msstereo::localPattern(4, 1.8), ap = msstereo::areaPattern(7, 3.5);
    Descriptors out;
    out.ref_local = msstereo::computeDescriptors(e, lp);
    out.ref_area = msstereo::computeDescriptors(e, ap);
    cv::Mat shifted;
    cv::flip(e, shifted, 1);
    out.other_local = msstereo::computeDescriptors(shifted, lp);
    out.other_area = msstereo::computeDescriptors(shifted, ap);
    return out;
  }();
  return d;
}

const msstereo::CostVolume& randomCosts() {
  static msstereo::CostVolume v = [] {
    const Descriptors& d = randomDescriptors();
    return msstereo::prematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, kMaxD, 0.4, true);
  }();
  return v;
}

// Arg 1 = one thread; arg 0 = all cores (OpenCV's own 0 would mean "no threading").
void setThreads(benchmark::State& state) { cv::setNumThreads(state.range(0) == 0 ? -1 : 1); }

void BM_Edges(benchmark::State& state) {
  setThreads(state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(msstereo::laplaceEdges(randomGray()).data);
    benchmark::DoNotOptimize(msstereo::robinsonEdges(randomGray()).data);
  }
  state.counters["Mpix/s"] = benchmark::Counter(2.0 * kW * kH / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Descriptors(benchmark::State& state) {
  setThreads(state);
  const cv::Mat e = msstereo::laplaceEdges(randomGray());
  const auto p = msstereo::areaPattern(7, 3.5);
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::computeDescriptors(e, p).bits.data());
  state.counters["Mpix/s"] = benchmark::Counter(kW * kH / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Prematch(benchmark::State& state) {
  setThreads(state);
  const Descriptors& d = randomDescriptors();
  msstereo::CostVolume out;  // reused across iterations, as in the pipeline
  for (auto _ : state) {
    msstereo::prematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, kMaxD, 0.4, true, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["Gpixdisp/s"] = benchmark::Counter(double(kW) * kH * (kMaxD + 1) / 1e9,
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void BM_BoxAggregation(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  msstereo::CostVolume out;
  for (auto _ : state) {
    msstereo::aggregateCosts(v, 2, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["Gpixdisp/s"] = benchmark::Counter(double(kW) * kH * (kMaxD + 1) / 1e9,
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SemiGlobal(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  msstereo::CostVolume out;
  msstereo::LargeBuffer<std::uint16_t> scratch;
  for (auto _ : state) {
    msstereo::aggregateSemiGlobal(v, 40, 300, out, scratch);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["Gpixdisp/s"] = benchmark::Counter(double(kW) * kH * (kMaxD + 1) / 1e9,
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

#define STAGE(fn) BENCHMARK(fn)->Arg(1)->Arg(0)->ArgName("threads")->Unit(benchmark::kMillisecond)->MinTime(1.0)
STAGE(BM_Edges);
STAGE(BM_Descriptors);
STAGE(BM_Prematch);
STAGE(BM_BoxAggregation);
STAGE(BM_SemiGlobal);

// Rendering time of the demo scene (the speed target of the scene generator is a benchmark, not a
// timed test).
#include "msstereo/synth.hpp"
namespace {
void BM_RenderDemoScene(benchmark::State& state) {
  msstereo::SynthOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::renderDemoScene(o).rgb.data);
}
}  // namespace
BENCHMARK(BM_RenderDemoScene)->Unit(benchmark::kMillisecond);
