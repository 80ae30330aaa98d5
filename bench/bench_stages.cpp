// Stage-by-stage throughput of the CPU reference at 1280x1024 with 100 disparities: the front
// stages on random edge images (their cost does not depend on content), the host stages after
// pre-matching on a real frame (see realFrame). Single-threaded and
// all-core variants run in the same process so each is its own baseline.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "msstereo/cloud.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/synth.hpp"
#include "msstereo/vegetation.hpp"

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
    return msstereo::prematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, kMaxD, 0.4,
                                   true);
  }();
  return v;
}

// Arg 1 = one thread; arg 0 = all cores (OpenCV's own 0 would mean "no threading").
void setThreads(benchmark::State& state) {
  cv::setNumThreads(state.range(0) == 0 ? -1 : 1);
}

void BM_Edges(benchmark::State& state) {
  setThreads(state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(msstereo::laplaceEdges(randomGray()).data);
    benchmark::DoNotOptimize(msstereo::robinsonEdges(randomGray()).data);
  }
  state.counters["Mpix/s"] =
      benchmark::Counter(2.0 * kW * kH / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Descriptors(benchmark::State& state) {
  setThreads(state);
  const cv::Mat e = msstereo::laplaceEdges(randomGray());
  const auto p = msstereo::areaPattern(7, 3.5);
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::computeDescriptors(e, p).bits.data());
  state.counters["Mpix/s"] =
      benchmark::Counter(kW * kH / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Prematch(benchmark::State& state) {
  setThreads(state);
  const Descriptors& d = randomDescriptors();
  msstereo::CostVolume out;  // reused across iterations, as in the pipeline
  for (auto _ : state) {
    msstereo::prematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, kMaxD, 0.4, true,
                            out);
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

#define STAGE(fn) \
  BENCHMARK(fn)->Arg(1)->Arg(0)->ArgName("threads")->Unit(benchmark::kMillisecond)->MinTime(1.0)
STAGE(BM_Edges);
STAGE(BM_Descriptors);
STAGE(BM_Prematch);
STAGE(BM_BoxAggregation);
STAGE(BM_SemiGlobal);

// Rendering time of the demo scene (the speed target of the scene generator is a benchmark, not a
// timed test).
namespace {
void BM_RenderDemoScene(benchmark::State& state) {
  msstereo::SynthOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(msstereo::renderDemoScene(o).rgb.data);
}
}  // namespace
BENCHMARK(BM_RenderDemoScene)->Unit(benchmark::kMillisecond);

// The host stages after pre-matching, on one real frame: xspectral-middlebury teddy scaled to
// 1280x1024 with 100 disparities (random images would give meaningless superpixels), or the demo
// scene at that size without the shared data. Each stage gets the inputs the pipeline gives it.
namespace {

struct RealFrame {
  cv::Mat rgb8, nir8, red01, nir01, invalid;
  msstereo::CostVolume costs;
  msstereo::Superpixels superpixels;
  msstereo::SuperpixelStats stats;
  msstereo::SuperpixelDisparity initial, voted, clustered;
  cv::Mat coarse, disparity, ndvi, classes, sky;
  msstereo::Config config;
};

const RealFrame& realFrame() {
  static RealFrame f = [] {
    RealFrame r;
    const std::string dir = std::string(MSSTEREO_BENCH_DATA_DIR) + "/xspectral-middlebury/teddy/";
    r.rgb8 = cv::imread(dir + "rgb.png", cv::IMREAD_COLOR);
    r.nir8 = cv::imread(dir + "nir.png", cv::IMREAD_GRAYSCALE);
    if (r.rgb8.empty() || r.nir8.empty()) {
      msstereo::SynthOptions o;
      o.width = kW, o.height = kH;
      const auto s = msstereo::renderDemoScene(o);
      r.rgb8 = s.rgb, r.nir8 = s.nir;
    }
    cv::resize(r.rgb8, r.rgb8, cv::Size(kW, kH), 0, 0, cv::INTER_CUBIC);
    cv::resize(r.nir8, r.nir8, cv::Size(kW, kH), 0, 0, cv::INTER_CUBIC);
    if (r.rgb8.depth() != CV_8U) r.rgb8.convertTo(r.rgb8, CV_8U, 1.0 / 257);
    if (r.nir8.depth() != CV_8U) r.nir8.convertTo(r.nir8, CV_8U, 1.0 / 257);
    const auto& c = r.config;
    cv::Mat gray;
    cv::cvtColor(r.rgb8, gray, cv::COLOR_BGR2GRAY);
    const auto lp = msstereo::localPattern(c.descriptor.local_radius, c.descriptor.local_sigma);
    const auto ap = msstereo::areaPattern(c.descriptor.area_radius, c.descriptor.area_sigma);
    const cv::Mat rl = msstereo::laplaceEdges(gray), ra = msstereo::robinsonEdges(gray);
    const cv::Mat nl = msstereo::laplaceEdges(r.nir8), na = msstereo::robinsonEdges(r.nir8);
    r.costs = msstereo::prematchCosts(
        msstereo::computeDescriptors(rl, lp), msstereo::computeDescriptors(ra, ap),
        msstereo::computeDescriptors(nl, lp), msstereo::computeDescriptors(na, ap), kMaxD,
        c.descriptor.local_weight, true);
    r.superpixels = msstereo::meanShiftSuperpixels(r.rgb8, c.segmentation);
    r.stats = msstereo::computeSuperpixelStats(r.superpixels, r.rgb8);
    r.sky = cv::Mat::zeros(r.rgb8.size(), CV_8UC1);
    r.invalid = msstereo::exclusionMask(r.rgb8.size(), 0, 0, kMaxD, true);
    r.initial = msstereo::superpixelDisparity(r.costs, r.superpixels, r.invalid, c.superpixel);
    r.voted = msstereo::refineByVoting(r.initial, r.stats, c.refine_vote);
    r.clustered = msstereo::refineClusters(r.voted, r.stats, c.refine_cluster);
    r.coarse = msstereo::paintSuperpixelDisparity(r.clustered, r.superpixels, r.invalid);
    r.disparity = msstereo::subpixelDisparity(r.coarse, r.costs, c.subpixel.search_radius);
    std::vector<cv::Mat> bgr;
    cv::split(r.rgb8, bgr);
    bgr[2].convertTo(r.red01, CV_32F, 1.0 / 255);
    r.nir8.convertTo(r.nir01, CV_32F, 1.0 / 255);
    r.ndvi = msstereo::computeNdvi(r.disparity, r.red01, r.nir01, true, c.ndvi.min_signal);
    r.classes = msstereo::classifyVegetation(r.ndvi, r.sky, c.ndvi.threshold);
    return r;
  }();
  return f;
}

void BM_MeanShift(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(msstereo::meanShiftSuperpixels(f.rgb8, f.config.segmentation).count);
  state.counters["superpixels"] = f.superpixels.count;
}

void BM_SuperpixelStats(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::computeSuperpixelStats(f.superpixels, f.rgb8).pixel_count.data());
}

void BM_SuperpixelDisparity(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::superpixelDisparity(f.costs, f.superpixels, f.invalid, f.config.superpixel)
            .disparity.data());
}

void BM_RefineVote(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::refineByVoting(f.initial, f.stats, f.config.refine_vote).disparity.data());
}

void BM_RefineClusters(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::refineClusters(f.voted, f.stats, f.config.refine_cluster).disparity.data());
}

void BM_Subpixel(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        msstereo::subpixelDisparity(f.coarse, f.costs, f.config.subpixel.search_radius).data);
}

void BM_Ndvi(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  for (auto _ : state) {
    const cv::Mat ndvi =
        msstereo::computeNdvi(f.disparity, f.red01, f.nir01, true, f.config.ndvi.min_signal);
    benchmark::DoNotOptimize(
        msstereo::classifyVegetation(ndvi, f.sky, f.config.ndvi.threshold).data);
  }
}

void BM_PointClouds(benchmark::State& state) {
  setThreads(state);
  const RealFrame& f = realFrame();
  const msstereo::StereoGeometry g;
  std::size_t points = 0;
  for (auto _ : state) {
    const auto classified = msstereo::makeClassifiedCloud(f.disparity, f.classes, f.sky, g);
    const auto coloured = msstereo::makeRgbCloud(f.disparity, f.rgb8, f.sky, g);
    points = classified.size() + coloured.size();
    benchmark::DoNotOptimize(points);
  }
  state.counters["points"] = double(points);
}

}  // namespace

STAGE(BM_MeanShift);
STAGE(BM_SuperpixelStats);
STAGE(BM_SuperpixelDisparity);
STAGE(BM_RefineVote);
STAGE(BM_RefineClusters);
STAGE(BM_Subpixel);
STAGE(BM_Ndvi);
STAGE(BM_PointClouds);
