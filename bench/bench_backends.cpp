// Throughput of the backend kernels (median, edges, descriptors, pre-matching, matcher v2's fused
// pre-matching against its two-pass form, parabola inputs)
// at 1280x1024 with 100 disparities, with the CPU reference single-threaded and on all cores in
// the same run as baselines. Arg: 0 = cpu, 1 thread; 1 = cpu, all cores; 2 = opencl; 3 = vulkan
// (whatever device createBackend picks first; a backend that is missing reports an error row).
// Counters: pixels/s (edges: both edge images of one view; descriptors: one descriptor image) and
// pixel-disparities/s for pre-matching; median (3x3 of a BGR image), parabola inputs: pixels/s.
// Back-end set-up (kernel builds) is outside the timing; the first call of each benchmark warms the
// buffers. The CPU column is the process CPU time of all threads (driver threads included), which
// stays meaningful when the machine is busy.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <map>
#include <memory>
#include <utility>

#include "msstereo/backend.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"

namespace {

constexpr int kW = 1280, kH = 1024, kMaxD = 100;
const char* const kNames[] = {"cpu", "cpu", "opencl", "vulkan"};

const cv::Mat& gray() {
  static const cv::Mat m = [] {
    cv::Mat g(kH, kW, CV_8UC1);
    cv::RNG rng(11);
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    return g;
  }();
  return m;
}

const cv::Mat& edges() {
  static const cv::Mat e = msstereo::laplaceEdges(gray());
  return e;
}

struct Views {
  msstereo::DescriptorImage rl, ra, ol, oa;
};

const Views& views() {
  static const Views v = [] {
    const auto lp = msstereo::localPattern(4, 1.8), ap = msstereo::areaPattern(7, 3.5);
    cv::Mat other;
    cv::flip(edges(), other, 1);
    return Views{msstereo::computeDescriptors(edges(), lp),
                 msstereo::computeDescriptors(edges(), ap), msstereo::computeDescriptors(other, lp),
                 msstereo::computeDescriptors(other, ap)};
  }();
  return v;
}

// One backend per kind for the whole run: kernels build once, as in the pipeline.
msstereo::ComputeBackend* backend(benchmark::State& state) {
  static std::map<int, std::unique_ptr<msstereo::ComputeBackend>> cache;
  const int kind = static_cast<int>(state.range(0));
  cv::setNumThreads(kind == 0 ? 1 : -1);  // OpenCV: 1 = one thread, -1 = default (0 = none)
  auto& b = cache[kind];
  if (!b) {
    try {
      b = msstereo::createBackend(kNames[kind]);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return nullptr;
    }
  }
  state.SetLabel(kind == 0   ? "cpu, 1 thread"
                 : kind == 1 ? "cpu, all cores"
                             : b->deviceDescription());
  return b.get();
}

void BM_BackendEdges(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  cv::Mat lap, rob;
  for (auto _ : state) {
    b->laplaceEdges(gray(), lap);
    b->robinsonEdges(gray(), rob);
    benchmark::DoNotOptimize(lap.data);
  }
  state.counters["pixels/s"] =
      benchmark::Counter(double(kW) * kH, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_BackendDescriptors(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  const auto ap = msstereo::areaPattern(7, 3.5);
  for (auto _ : state) benchmark::DoNotOptimize(b->computeDescriptors(edges(), ap).bits.data());
  state.counters["pixels/s"] =
      benchmark::Counter(double(kW) * kH, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_BackendPrematch(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  const Views& v = views();
  msstereo::CostVolume out;
  b->prematchCosts(v.rl, v.ra, v.ol, v.oa, kMaxD, 0.4, true, out);  // first call allocates
  for (auto _ : state) {
    b->prematchCosts(v.rl, v.ra, v.ol, v.oa, kMaxD, 0.4, true, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["pixel_disparities/s"] = benchmark::Counter(
      double(kW) * kH * (kMaxD + 1), benchmark::Counter::kIsIterationInvariantRate);
}

// Matcher v2's second cost: self-similarity descriptors (64 bits) of both views.
const std::pair<msstereo::DescriptorImage, msstereo::DescriptorImage>& secondViews() {
  static const auto v = [] {
    cv::Mat other;
    cv::flip(gray(), other, 1);
    std::pair<msstereo::DescriptorImage, msstereo::DescriptorImage> out;
    msstereo::selfSimilarityDescriptors(gray(), 3, 2, out.first);
    msstereo::selfSimilarityDescriptors(other, 3, 2, out.second);
    return out;
  }();
  return v;
}

// fusedPrematchCosts as the backend runs it: one pass (the cpu's reference function, the device
// backends' fused kernel).
void BM_BackendFusedPrematch(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  const Views& v = views();
  const auto& s = secondViews();
  msstereo::CostVolume out;
  b->fusedPrematchCosts(v.rl, v.ra, v.ol, v.oa, s.first, s.second, 64, 0.5, kMaxD, 0.4, true, out);
  for (auto _ : state) {
    b->fusedPrematchCosts(v.rl, v.ra, v.ol, v.oa, s.first, s.second, 64, 0.5, kMaxD, 0.4, true,
                          out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["pixel_disparities/s"] = benchmark::Counter(
      double(kW) * kH * (kMaxD + 1), benchmark::Counter::kIsIterationInvariantRate);
}

// The baseline: ComputeBackend's default fusedPrematchCosts, what the device backends ran before
// their fused kernel: the backend's prematchCosts, then fuseBinaryCosts on the host.
void BM_BackendFusedPrematchTwoPass(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  const Views& v = views();
  const auto& s = secondViews();
  msstereo::CostVolume out;
  b->prematchCosts(v.rl, v.ra, v.ol, v.oa, kMaxD, 0.4, true, out);
  for (auto _ : state) {
    b->prematchCosts(v.rl, v.ra, v.ol, v.oa, kMaxD, 0.4, true, out);
    msstereo::fuseBinaryCosts(s.first, s.second, 64, 0.5, true, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  state.counters["pixel_disparities/s"] = benchmark::Counter(
      double(kW) * kH * (kMaxD + 1), benchmark::Counter::kIsIterationInvariantRate);
}

// The enhancement's median filter (3x3) of a 1280x1024 BGR image.
void BM_BackendMedian(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  static const cv::Mat bgr = [] {
    cv::Mat m(kH, kW, CV_8UC3);
    cv::RNG(5).fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
  }();
  cv::Mat out;
  b->medianFilter(bgr, 3, out);  // first call allocates
  for (auto _ : state) {
    b->medianFilter(bgr, 3, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["pixels/s"] =
      benchmark::Counter(double(kW) * kH, benchmark::Counter::kIsIterationInvariantRate);
}

// The subpixel stage's integer search (parabola inputs) over the pre-match volume, radius 2.
void BM_BackendParabolaInputs(benchmark::State& state) {
  msstereo::ComputeBackend* b = backend(state);
  if (!b) return;
  const Views& v = views();
  static msstereo::CostVolume costs;
  if (costs.cost.empty()) msstereo::prematchCosts(v.rl, v.ra, v.ol, v.oa, kMaxD, 0.4, true, costs);
  cv::Mat coarse(kH, kW, CV_32FC1);
  cv::RNG(3).fill(coarse, cv::RNG::UNIFORM, 0.f, float(kMaxD));
  cv::Mat out;
  b->parabolaInputs(coarse, costs, 2, out);  // first call allocates
  for (auto _ : state) {
    b->parabolaInputs(coarse, costs, 2, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["pixels/s"] =
      benchmark::Counter(double(kW) * kH, benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_BackendEdges)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendDescriptors)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendPrematch)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendFusedPrematch)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendFusedPrematchTwoPass)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendMedian)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BackendParabolaInputs)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
