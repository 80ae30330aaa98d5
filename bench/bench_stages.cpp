// Stage-by-stage time of the CPU reference at 1280x1024 with 100 disparities: every stage the
// Pipeline runs, timed by the Pipeline itself on a real frame (BM_PipelineStages: its own stage
// list, so a stage added to the pipeline appears here without an edit), and the throughput of the
// front kernels on random images (their cost does not depend on content). Single-threaded and
// all-core variants run in the same process so each is its own baseline.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "matching/pixel_stages_reference.hpp"
#include "msstereo/cloud.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/preprocess.hpp"
#include "paper_frame.hpp"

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

// Throughput counter of the stages that fill or read one whole 1280x1024 x 101 volume.
void countVolumeRate(benchmark::State& state) {
  state.counters["Gpixdisp/s"] = benchmark::Counter(double(kW) * kH * (kMaxD + 1) / 1e9,
                                                    benchmark::Counter::kIsIterationInvariantRate);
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
  countVolumeRate(state);
}

void BM_BoxAggregation(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  msstereo::CostVolume out;
  for (auto _ : state) {
    msstereo::aggregateCosts(v, 2, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  countVolumeRate(state);
}

// In place, as the pipeline runs it (the volume is restored outside the timing).
void BM_BoxAggregationInPlace(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  msstereo::CostVolume work = v;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(v.cost.begin(), v.cost.end(), work.cost.begin());
    state.ResumeTiming();
    msstereo::aggregateCosts(work, 2, work);
    benchmark::DoNotOptimize(work.cost.data());
  }
  countVolumeRate(state);
}

// The cross-shaped window of the default (radius 4, edge 24), in place as the pipeline runs it,
// arms included, on a random colour guide (arms of every length occur).
void BM_CrossSupportInPlace(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  const msstereo::AggregationConfig defaults;
  cv::Mat guide(kH, kW, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(guide, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(guide, guide, cv::Size(0, 0), 3.0);  // plain patches and borders, not noise
  msstereo::CostVolume work = v;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(v.cost.begin(), v.cost.end(), work.cost.begin());
    state.ResumeTiming();
    const msstereo::CrossArms arms =
        msstereo::crossArms(guide, defaults.box_radius, defaults.box_edge);
    msstereo::aggregateCrossSupport(work, arms, work);
    benchmark::DoNotOptimize(work.cost.data());
  }
  countVolumeRate(state);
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
  countVolumeRate(state);
}

// The pipeline's default: 8 paths, P2 across borders of a guide image (here the random image).
void BM_SemiGlobalDefault(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  const msstereo::AggregationConfig defaults;
  msstereo::SemiGlobalParams params;
  params.p1 = defaults.sgm_p1;
  params.p2 = defaults.sgm_p2;
  params.paths = defaults.sgm_paths;
  params.p2_edge = defaults.sgm_p2_edge;
  msstereo::CostVolume out;
  msstereo::LargeBuffer<std::uint16_t> scratch;
  for (auto _ : state) {
    msstereo::aggregateSemiGlobal(v, params, randomGray(), out, scratch);
    benchmark::DoNotOptimize(out.cost.data());
  }
  countVolumeRate(state);
}

// Matcher v2's second cost (self-similarity, the default) of both views of the random image.
struct SecondDescriptors {
  msstereo::DescriptorImage ref, other;
};
const SecondDescriptors& randomSecondDescriptors() {
  static SecondDescriptors d = [] {
    SecondDescriptors out;
    cv::Mat flipped;
    cv::flip(randomGray(), flipped, 1);
    msstereo::selfSimilarityDescriptors(randomGray(), 3, 2, out.ref);
    msstereo::selfSimilarityDescriptors(flipped, 3, 2, out.other);
    return out;
  }();
  return d;
}

void BM_SelfSimilarityDescriptors(benchmark::State& state) {
  setThreads(state);
  msstereo::DescriptorImage out;
  for (auto _ : state) {
    msstereo::selfSimilarityDescriptors(randomGray(), 3, 2, out);
    benchmark::DoNotOptimize(out.bits.data());
  }
  state.counters["Mpix/s"] =
      benchmark::Counter(kW * kH / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

// The volume of matcher v2 before the aggregation, as main computed it until the one-pass
// function: prematchCosts, then fuseBinaryCosts over the whole volume (the baseline of the next).
void BM_PrematchThenFuseTwoPasses(benchmark::State& state) {
  setThreads(state);
  const Descriptors& d = randomDescriptors();
  const SecondDescriptors& s = randomSecondDescriptors();
  msstereo::CostVolume out;
  for (auto _ : state) {
    msstereo::prematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, kMaxD, 0.4, true,
                            out);
    msstereo::fuseBinaryCosts(s.ref, s.other, 64, 0.5, true, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  countVolumeRate(state);
}

// The same bits in one pass (what the CPU backend runs).
void BM_FusedPrematchOnePass(benchmark::State& state) {
  setThreads(state);
  const Descriptors& d = randomDescriptors();
  const SecondDescriptors& s = randomSecondDescriptors();
  msstereo::CostVolume out;
  for (auto _ : state) {
    msstereo::fusedPrematchCosts(d.ref_local, d.ref_area, d.other_local, d.other_area, s.ref,
                                 s.other, 64, 0.5, kMaxD, 0.4, true, out);
    benchmark::DoNotOptimize(out.cost.data());
  }
  countVolumeRate(state);
}

}  // namespace

#define STAGE(fn) \
  BENCHMARK(fn)->Arg(1)->Arg(0)->ArgName("threads")->Unit(benchmark::kMillisecond)->MinTime(1.0)
STAGE(BM_Edges);
STAGE(BM_Descriptors);
STAGE(BM_Prematch);
STAGE(BM_SelfSimilarityDescriptors);
STAGE(BM_PrematchThenFuseTwoPasses);
STAGE(BM_FusedPrematchOnePass);
STAGE(BM_BoxAggregation);
STAGE(BM_BoxAggregationInPlace);
STAGE(BM_CrossSupportInPlace);
STAGE(BM_SemiGlobal);
STAGE(BM_SemiGlobalDefault);

// Every stage of the Pipeline with the default configuration (the default aggregation
// included), on the paper-size frame: the Pipeline's own StageTiming, as one counter per stage
// (median over the iterations, ms). The first frame (allocations, page faults) is not counted.
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void BM_PipelineStages(benchmark::State& state) {
  setThreads(state);
  const msstereo::bench::Frame& f = msstereo::bench::paperSizeFrame();
  msstereo::Config config;
  config.max_disparity = kMaxD;
  config.threads = state.range(0) == 0 ? 0 : 1;
  msstereo::Pipeline pipeline(config);
  benchmark::DoNotOptimize(pipeline.run(f.rgb, f.nir, true).disparity.data);  // warm-up frame
  std::map<std::string, std::vector<double>> stage_ms;
  for (auto _ : state) {
    const msstereo::PipelineResult r = pipeline.run(f.rgb, f.nir, true);
    for (const msstereo::StageTiming& t : r.timings) stage_ms[t.stage].push_back(t.milliseconds);
    benchmark::DoNotOptimize(r.disparity.data);
  }
  for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = median(ms);
  // Of the whole benchmark process so far (the earlier benchmarks' buffers are freed, the
  // pipeline's own are the largest): the pipeline's working set at this size.
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  state.SetLabel(f.source);
}

// The clouds written for every frame (not a pipeline stage: the output writer's), from the
// pipeline's own result on the same frame.
void BM_PointClouds(benchmark::State& state) {
  setThreads(state);
  static const msstereo::PipelineResult result = [] {
    const msstereo::bench::Frame& f = msstereo::bench::paperSizeFrame();
    msstereo::Config config;
    config.max_disparity = kMaxD;
    return msstereo::Pipeline(config).run(f.rgb, f.nir, true);
  }();
  const msstereo::StereoGeometry g;
  std::size_t points = 0;
  for (auto _ : state) {
    const auto classified =
        msstereo::makeClassifiedCloud(result.disparity, result.classes, result.sky, g);
    const auto coloured = msstereo::makeRgbCloud(result.disparity, result.rgb8, result.sky, g);
    points = classified.size() + coloured.size();
    benchmark::DoNotOptimize(points);
  }
  state.counters["points"] = double(points);
}

}  // namespace

BENCHMARK(BM_PipelineStages)
    ->Arg(1)
    ->Arg(0)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
STAGE(BM_PointClouds);

// Matcher v2's per-pixel stages on the random volume (issue 13), each beside the scalar loops it
// replaced (host/matching/pixel_stages_reference.cpp) as its baseline in the same run. The
// stages after the winners take the pipeline's inputs built from that volume: superpixels of
// 16x16 blocks, a fallback value per block, the 7 border columns invalid.
namespace {

struct FuseInputs {
  msstereo::PixelWinners winners;
  cv::Mat consistent, invalid;
  msstereo::Superpixels sp;
  msstereo::SuperpixelDisparity fallback;
};

const FuseInputs& randomFuseInputs() {
  static const FuseInputs in = [] {
    FuseInputs f;
    f.winners = msstereo::pixelWinnersReference(randomCosts(), true);
    f.consistent = msstereo::leftRightConsistentReference(f.winners, true, 1);
    constexpr int kBlock = 16;
    const int cols = (kW + kBlock - 1) / kBlock;
    f.sp.labels.create(kH, kW, CV_32SC1);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) f.sp.labels.at<int>(y, x) = y / kBlock * cols + x / kBlock;
    f.sp.count = cols * ((kH + kBlock - 1) / kBlock);
    cv::RNG rng(11);
    for (int k = 0; k < f.sp.count; ++k) {
      f.fallback.disparity.push_back(static_cast<float>(rng.uniform(0.0, double(kMaxD))));
      f.fallback.confidence.push_back(static_cast<float>(rng.uniform(0.0, 1.0)));
    }
    f.invalid = cv::Mat::zeros(kH, kW, CV_8UC1);
    f.invalid.colRange(0, 7).setTo(255);
    return f;
  }();
  return in;
}

using WinnersFn = msstereo::PixelWinners (*)(const msstereo::CostVolume&, bool);
using ConsistentFn = cv::Mat (*)(const msstereo::PixelWinners&, bool, int);

template <WinnersFn winners, ConsistentFn consistent>
void pixelWinnersStage(benchmark::State& state) {
  setThreads(state);
  const auto& v = randomCosts();
  for (auto _ : state) {
    const msstereo::PixelWinners w = winners(v, true);
    benchmark::DoNotOptimize(consistent(w, true, 1).data);
  }
  countVolumeRate(state);
}
void BM_PixelWinners(benchmark::State& state) {
  pixelWinnersStage<msstereo::pixelWinners, msstereo::leftRightConsistent>(state);
}
void BM_PixelWinnersReference(benchmark::State& state) {
  pixelWinnersStage<msstereo::pixelWinnersReference, msstereo::leftRightConsistentReference>(state);
}

using FuseFn = msstereo::FusedDisparity (*)(const msstereo::PixelWinners&, const cv::Mat&,
                                            const msstereo::Superpixels&,
                                            const msstereo::SuperpixelDisparity&, const cv::Mat&,
                                            const msstereo::PixelMatchConfig&);

// fuse_planes as run_pipeline.cpp runs it: the fusion, then the occluded pixels emptied.
template <FuseFn fuse, ConsistentFn occluded_in_other_view>
msstereo::FusedDisparity fusePlanes(const FuseInputs& in, cv::Mat& occluded) {
  msstereo::FusedDisparity f =
      fuse(in.winners, in.consistent, in.sp, in.fallback, in.invalid, msstereo::PixelMatchConfig{});
  occluded = occluded_in_other_view(in.winners, true, 1);
  occluded.setTo(0, f.own);
  f.disparity.setTo(std::numeric_limits<float>::quiet_NaN(), occluded);
  f.confidence.setTo(std::numeric_limits<float>::quiet_NaN(), occluded);
  return f;
}

template <FuseFn fuse, ConsistentFn occluded_in_other_view>
void fusePlanesStage(benchmark::State& state) {
  setThreads(state);
  const FuseInputs& in = randomFuseInputs();
  cv::Mat occluded;
  for (auto _ : state)
    benchmark::DoNotOptimize(fusePlanes<fuse, occluded_in_other_view>(in, occluded).disparity.data);
}
void BM_FusePlanes(benchmark::State& state) {
  fusePlanesStage<msstereo::fuseDisparity, msstereo::occludedInOtherView>(state);
}
void BM_FusePlanesReference(benchmark::State& state) {
  fusePlanesStage<msstereo::fuseDisparityReference, msstereo::occludedInOtherViewReference>(state);
}

using SpeckleFn = int (*)(cv::Mat&, cv::Mat&, int, float);
using FillFn = void (*)(cv::Mat&, cv::Mat&, const cv::Mat&, const cv::Mat&, float);
using DropFn = void (*)(cv::Mat&, cv::Mat&, float);

// fill_holes as run_pipeline.cpp runs it (the default speckle size and step, the fill, the
// confidence floor) on the fused map of the random volume; the copy of its input is not timed.
template <SpeckleFn speckles, FillFn fill, DropFn drop>
void fillHolesStage(benchmark::State& state) {
  setThreads(state);
  cv::Mat occluded;
  const msstereo::FusedDisparity f =
      fusePlanes<msstereo::fuseDisparityReference, msstereo::occludedInOtherViewReference>(
          randomFuseInputs(), occluded);
  cv::Mat fillable;
  cv::bitwise_not(randomFuseInputs().invalid, fillable);
  cv::Mat d, c;
  for (auto _ : state) {
    state.PauseTiming();
    f.disparity.copyTo(d);
    f.confidence.copyTo(c);
    state.ResumeTiming();
    speckles(d, c, msstereo::PixelMatchConfig{}.speckle_size, 1.f);
    fill(d, c, fillable, occluded, 0.05f);
    drop(d, c, 0.f);
    benchmark::DoNotOptimize(d.data);
  }
}
void BM_FillHoles(benchmark::State& state) {
  fillHolesStage<msstereo::removeSpeckles, msstereo::fillMissingDisparity,
                 msstereo::dropUnconfident>(state);
}
void BM_FillHolesReference(benchmark::State& state) {
  fillHolesStage<msstereo::removeSpecklesReference, msstereo::fillMissingDisparityReference,
                 msstereo::dropUnconfidentReference>(state);
}

}  // namespace

STAGE(BM_PixelWinners);
STAGE(BM_PixelWinnersReference);
STAGE(BM_FusePlanes);
STAGE(BM_FusePlanesReference);
STAGE(BM_FillHoles);
STAGE(BM_FillHolesReference);
