// The sequence of Algorithm 2; see pipeline.hpp. Kept as a flat list of stage calls so the data
// flow reads like the paper's pseudocode.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>

#include "common/process_cpu_time.hpp"
#include "msstereo/backend.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/vegetation.hpp"
#include "pipeline/prefault_heap.hpp"

namespace msstereo {
namespace {

class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>& out)
      : out_(out), t_(now()), cpu_(processCpuMilliseconds()) {}
  void lap(const char* stage) {
    const auto t = now();
    const double cpu = processCpuMilliseconds();
    const double ms = std::chrono::duration<double, std::milli>(t - t_).count();
    // A stage timed in two parts (the aggregation, around the sky test) is one entry.
    auto same = std::find_if(out_.begin(), out_.end(),
                             [&](const StageTiming& s) { return s.stage == stage; });
    if (same != out_.end()) {
      same->milliseconds += ms;
      same->cpu_milliseconds += cpu - cpu_;
    } else {
      out_.push_back({stage, ms, cpu - cpu_});
    }
    t_ = t;
    cpu_ = cpu;
  }

 private:
  static std::chrono::steady_clock::time_point now() { return std::chrono::steady_clock::now(); }
  std::vector<StageTiming>& out_;
  std::chrono::steady_clock::time_point t_;
  double cpu_;
};

// No more threads than the cores OpenCV sees: TBB would not start the extra ones anyway, and it
// prints a warning for them that --quiet cannot silence.
void applyThreads(const Config& config) {
  if (config.threads > 0) cv::setNumThreads(std::min(config.threads, cv::getNumberOfCPUs()));
}

// What one frame allocates in the calling thread's malloc arena, bytes per pixel (measured at
// 1280x1024, 50-200 disparities: the arena held 104 MB after the first frame; prefaulting 80 B
// left 1 600-3 300 of 27 000 first-frame page faults, 64 B 6 700): images, masks, labels,
// per-superpixel tables.
constexpr std::size_t kCallerHeapBytesPerPixel = 80;

// Highest confidence of a guessed (filled) pixel: below the superpixel value's 0.1 * support.
constexpr float kFilledConfidence = 0.05f;
// Confidence of a pixel moved to the far side of a depth edge: a guess, refined like the others.
constexpr float kSnapConfidence = 0.5f * kFilledConfidence;
// Lowest confidence of a pixel's own accepted winner (0.5 + 0.5 * its scaled margin); a
// superpixel plane reaches it only when every pixel of the superpixel is a reliable inlier.
constexpr float kReliableConfidence = 0.5f;
// Neighbours this close (px) belong to one surface for the speckle test; the left-right check's
// default tolerance.
constexpr float kSpeckleStep = 1.f;

}  // namespace

struct Pipeline::Workspace {
  // Edges, descriptors and pre-matching run here; created once, so kernels are built and device
  // buffers allocated for the first frame only.
  std::unique_ptr<ComputeBackend> backend;
  // The one cost volume: pre-matching writes it, the box filter and then the semi-global
  // aggregation overwrite it in place (3 volumes of 132 MB fewer at 1280x1024 x 101).
  CostVolume costs;
  LargeBuffer<std::uint16_t> path_sums;  // the semi-global scratch (semiGlobalScratchSize)
  bool separate_volumes = false;
  CostVolume boxed, aggregated;  // only with separate_volumes
  // Reused too: on host-unified OpenCL devices the kernels write and read them in place.
  DescriptorImage loc_rgb, loc_nir, area_rgb, area_nir, second_rgb, second_nir;
  DescriptorImage second_model;  // the colour model's NIR image's, with second_cost.colour_model
  cv::Mat parabola;              // CV_16SC4 parabola inputs
};

Pipeline::Pipeline(Config config) : config_(std::move(config)), workspace_(new Workspace) {
  // Every caller's check (the CLI's, Python's, the ROS node's): see pipeline.hpp.
  validateConfig(config_);
  workspace_->backend = createBackend(toString(config_.backend), config_.device);
}
Pipeline::~Pipeline() = default;
void Pipeline::prepare(cv::Size size) {
  if (size.width <= 0 || size.height <= 0)
    throw InputError("Pipeline::prepare: empty frame size " + std::to_string(size.width) + "x" +
                     std::to_string(size.height));
  Workspace& ws = *workspace_;
  const Config& c = config_;
  const std::size_t pixels = static_cast<std::size_t>(size.area());
  applyThreads(c);
  retainFreedMemory();
  // One-time work inside OpenCV that the first frame would pay otherwise: the colour conversion
  // tables cvtColor builds on first use (Lab for the contrast enhancement: ~140 ms of the first
  // frame on the development VM; HSV for the sky mask and the superpixels). Single-threaded, so
  // it runs beside the page faults below (prepare 184 -> 110 ms at 1280x1024 x 100).
  std::future<void> tables = std::async(std::launch::async, [&c] {
    const cv::Mat patch(64, 64, CV_8UC3, cv::Scalar(90, 140, 200));
    cv::Mat hsv;
    enhanceContrast(patch, c.enhance);
    cv::cvtColor(patch, hsv, cv::COLOR_BGR2HSV);
    cv::cvtColor(patch, hsv, cv::COLOR_BGR2HSV_FULL);
  });
  // resize() value-initialises, which touches every page now rather than in the first frame.
  ws.costs.cost.resize(pixels * static_cast<std::size_t>(c.max_disparity + 1));
  if (c.aggregation.method == AggregationMethod::kSgm)
    ws.path_sums.resize(semiGlobalScratchSize(size.width, size.height, c.max_disparity + 1,
                                              c.aggregation.sgm_paths));
  std::vector<DescriptorImage*> descriptors = {&ws.loc_rgb, &ws.loc_nir, &ws.area_rgb,
                                               &ws.area_nir};
  if (c.second_cost.enabled && c.aggregation.method != AggregationMethod::kNone) {
    descriptors.push_back(&ws.second_rgb);
    descriptors.push_back(&ws.second_nir);
    if (c.second_cost.colour_model) descriptors.push_back(&ws.second_model);
  }
  for (DescriptorImage* d : descriptors) d->bits.resize(pixels);
  // The first frame's temporaries (prefault_heap.cpp): what one frame at 1280x1024 left in the
  // calling thread's arena, per pixel (the same for 50, 100 and 200 disparities).
  prefaultHeap(pixels * kCallerHeapBytesPerPixel);
  tables.get();
}
void Pipeline::keepSeparateVolumes(bool keep) {
  workspace_->separate_volumes = keep;
  if (!keep) workspace_->boxed = workspace_->aggregated = CostVolume();
}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;

PipelineResult runPipeline(const cv::Mat& rgb, const cv::Mat& nir, const Config& config,
                           bool rgb_is_left) {
  return Pipeline(config).run(rgb, nir, rgb_is_left);
}

PipelineResult Pipeline::run(const cv::Mat& rgb, const cv::Mat& nir, bool rgb_is_left) {
  const Config& config = config_;
  Workspace& ws = *workspace_;
  if (rgb.empty() || nir.empty()) throw InputError("empty input image");
  if (rgb.size() != nir.size())
    throw InputError("RGB image is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                     " but NIR image is " + std::to_string(nir.cols) + "x" +
                     std::to_string(nir.rows) + ": both views must have the same size");
  if (rgb.channels() != 3) throw InputError("RGB image must have 3 channels");
  if (nir.channels() != 1) throw InputError("NIR image must have 1 channel");
  if (config.max_disparity >= rgb.cols)
    throw InputError("max_disparity " + std::to_string(config.max_disparity) +
                     " must be smaller than the image width " + std::to_string(rgb.cols));
  applyThreads(config);

  PipelineResult r;
  StageClock clock(r.timings);
  r.rgb8 = to8Bit(rgb);
  const cv::Mat nir8 = to8Bit(nir);

  cv::Mat nir_textured;
  r.sky = computeSkyMask(r.rgb8, nir8, config.sky, config.exclusion.gray_card_rows, &nir_textured);
  clock.lap("sky_mask");

  // enhanceImage in its two halves: CLAHE on the host, the median filter on the backend.
  ComputeBackend& backend = *ws.backend;
  cv::Mat en_rgb = enhanceContrast(r.rgb8, config.enhance);
  cv::Mat en_nir = enhanceContrast(nir8, config.enhance);
  if (config.enhance.median_kernel > 1) {
    cv::Mat filtered;
    backend.medianFilter(en_rgb, config.enhance.median_kernel | 1, filtered);
    en_rgb = filtered;
    filtered = cv::Mat();
    backend.medianFilter(en_nir, config.enhance.median_kernel | 1, filtered);
    en_nir = filtered;
  }
  clock.lap("enhance");

  const cv::Mat gray_rgb = toGray(en_rgb);
  cv::Mat lap_rgb, rob_rgb, lap_nir, rob_nir;
  backend.laplaceEdges(gray_rgb, lap_rgb);
  backend.robinsonEdges(gray_rgb, rob_rgb);
  backend.laplaceEdges(en_nir, lap_nir);
  backend.robinsonEdges(en_nir, rob_nir);
  clock.lap("edges");

  const DescriptorConfig& dc = config.descriptor;
  const SamplingPattern lp = localPattern(dc.local_radius, dc.local_sigma);
  const SamplingPattern ap = areaPattern(dc.area_radius, dc.area_sigma);
  backend.computeDescriptors(lap_rgb, lp, ws.loc_rgb);
  backend.computeDescriptors(lap_nir, lp, ws.loc_nir);
  backend.computeDescriptors(rob_rgb, ap, ws.area_rgb);
  backend.computeDescriptors(rob_nir, ap, ws.area_nir);
  clock.lap("descriptors");

  const AggregationConfig& ag = config.aggregation;
  const SecondCostConfig& sc = config.second_cost;
  if (sc.enabled && ag.method != AggregationMethod::kNone) {
    // Matcher v2 (README, "Matcher v2"): the second cost's descriptors on the host, then one
    // pass of the backend computes the descriptor cost and blends the second cost into it.
    const bool self_similarity = sc.method == "self_similarity";
    const int bits = self_similarity ? 64 : censusBits(sc.census_radius_x, sc.census_radius_y);
    // The second cost's descriptor of one image: self-similarity or census.
    const auto describe = [&](const cv::Mat& image, DescriptorImage& out) {
      if (self_similarity) {
        selfSimilarityDescriptors(image, sc.ss_radius, sc.ss_box_radius, out);
      } else {
        const bool grad = sc.method == "gradient_census";
        censusTransform(grad ? gradientMagnitude(image) : image, sc.census_radius_x,
                        sc.census_radius_y, out);
      }
    };
    describe(gray_rgb, ws.second_rgb);
    describe(en_nir, ws.second_nir);
    clock.lap("second_cost");
    if (sc.colour_model) {
      // The colour model learns from the reliable winners of the costs of the gray image; then
      // half of the RGB view's second-cost bits describe the NIR image it predicts, half the gray
      // image (README, "Colour model of the NIR band"). Those costs are needed on the sampled
      // rows only: a quarter of the volume, on the host whatever the backend (the device
      // backends would compute and download all of it); the real pre-match overwrites it.
      msstereo::fusedPrematchCosts(ws.loc_rgb, ws.area_rgb, ws.loc_nir, ws.area_nir, ws.second_rgb,
                                   ws.second_nir, bits, sc.weight, config.max_disparity,
                                   dc.local_weight, rgb_is_left, ws.costs, kColourSampleStride);
      r.colour_model =
          fitColourModel(sampleMatchedColours(r.rgb8, nir8, ws.costs, r.sky, rgb_is_left,
                                              config.pixel.uniqueness, config.pixel.lr_tolerance));
      if (r.colour_model.usable) {
        const cv::Mat predicted = predictNirFromColour(r.rgb8, r.colour_model);
        describe(enhanceContrast(predicted, config.enhance), ws.second_model);
        // Where the prediction lost the RGB view's texture, the gray image's bits alone.
        cv::Mat flat;
        if (sc.colour_model_flat_ratio > 0)
          flat = flatPredictionMask(predicted, toGray(r.rgb8), sc.ss_radius + sc.ss_box_radius,
                                    sc.colour_model_flat_ratio);
        mergeDescriptorBits(ws.second_rgb, ws.second_model, kGrayHalfBits, ws.second_rgb, flat);
      }
      clock.lap("colour_model");
    }
    backend.fusedPrematchCosts(ws.loc_rgb, ws.area_rgb, ws.loc_nir, ws.area_nir, ws.second_rgb,
                               ws.second_nir, bits, sc.weight, config.max_disparity,
                               dc.local_weight, rgb_is_left, ws.costs);
  } else {
    backend.prematchCosts(ws.loc_rgb, ws.area_rgb, ws.loc_nir, ws.area_nir, config.max_disparity,
                          dc.local_weight, rgb_is_left, ws.costs);
  }
  clock.lap("prematch");
  const CostVolume* current = &ws.costs;
  if (ag.method != AggregationMethod::kNone && ag.box_radius > 0) {
    CostVolume& boxed = ws.separate_volumes ? ws.boxed : ws.costs;
    if (ag.box_edge > 0)
      aggregateCrossSupport(ws.costs, crossArms(en_rgb, ag.box_radius, ag.box_edge), boxed);
    else
      aggregateCosts(ws.costs, ag.box_radius, boxed);
    current = &boxed;
  }
  clock.lap("support_window");

  // Mean shift needs no costs; it runs before the semi-global aggregation so that the sky test
  // below can read the local costs before they are overwritten.
  const Superpixels sp = meanShiftSuperpixels(en_rgb, config.segmentation);
  r.superpixels = sp.count;
  clock.lap("mean_shift");
  const SuperpixelStats stats = computeSuperpixelStats(sp, r.rgb8);
  clock.lap("superpixel_stats");

  // The sky is at infinity: a sky-coloured, smooth region that still matches reliably nearer, or
  // shows NIR texture, is a surface (a white wall, a van, a sheet of paper) and gets its depth
  // back. Tested on the costs
  // before the semi-global smoothing, which spreads a confident value into any plain region.
  r.sky = removeMatchedSky(r.sky, nir_textured, sp, *current, rgb_is_left, config.sky,
                           config.pixel.uniqueness, config.pixel.lr_tolerance);
  clock.lap("sky_matched");

  if (ag.method == AggregationMethod::kSgm) {
    SemiGlobalParams sg;
    sg.p1 = ag.sgm_p1;
    sg.p2 = ag.sgm_p2;
    sg.paths = ag.sgm_paths;
    sg.p2_edge = ag.sgm_p2_edge;
    // Guide: the reference view only; the NIR pixel at the same coordinates is another scene point
    // (it is d pixels away), so its edges would not mark this pixel's object border.
    CostVolume& aggregated = ws.separate_volumes ? ws.aggregated : ws.costs;
    aggregateSemiGlobal(*current, sg, ag.sgm_p2_edge > 0 ? en_rgb : cv::Mat(), aggregated,
                        ws.path_sums);
    current = &aggregated;
  }
  const CostVolume& costs = *current;
  clock.lap("semi_global");

  const int border = std::max(dc.local_radius, dc.area_radius);
  // -1: the paper's band of max-disparity columns for the superpixel path; matcher v2 needs no
  // band (a match outside the NIR image costs kMaxCost and the left-right check rejects the
  // rest), which keeps the band's near pixels (measured: about +12 % density on Middlebury).
  const int no_overlap = config.exclusion.no_overlap_columns >= 0
                             ? config.exclusion.no_overlap_columns
                             : (config.pixel.enabled ? 0 : config.max_disparity);
  r.excluded =
      exclusionMask(rgb.size(), config.exclusion.gray_card_rows, border, no_overlap, rgb_is_left);
  cv::Mat invalid;
  cv::bitwise_or(r.excluded, r.sky, invalid);
  clock.lap("exclusion");

  // Matcher v2: each pixel's winner in both views, before the superpixel histograms, which read
  // the pixels' least costs from it.
  PixelWinners winners;
  cv::Mat consistent;
  if (config.pixel.enabled) {
    winners = pixelWinners(costs, rgb_is_left);
    consistent = leftRightConsistent(winners, rgb_is_left, config.pixel.lr_tolerance);
    clock.lap("pixel_winners");
  }
  const SuperpixelDisparity initial =
      superpixelDisparity(costs, sp, invalid, config.superpixel, winners.disparity);
  clock.lap("superpixel_matching");
  const SuperpixelDisparity voted = refineByVoting(initial, stats, config.refine_vote);
  r.disparity_stage1 = paintSuperpixelDisparity(voted, sp, invalid);
  clock.lap("refine_vote");
  const SuperpixelDisparity clustered = refineClusters(voted, stats, config.refine_cluster);
  cv::Mat coarse, occluded;
  if (config.pixel.enabled) {
    clock.lap("refine_clusters");
    // Matcher v2: each pixel's own winner where reliable, superpixel planes elsewhere.
    FusedDisparity fused = fuseDisparity(winners, consistent, sp, clustered, invalid, config.pixel);
    if (config.pixel.fill_holes && config.pixel.fill_occluded) {
      // Rejected pixels occluded in the NIR view: their plane belongs to whichever surface the
      // superpixel's reliable pixels lie on; emptied, they are filled from the far side below,
      // and the speckle test sees the islands they bound.
      occluded = occludedInOtherView(winners, rgb_is_left, config.pixel.lr_tolerance);
      occluded.setTo(0, fused.own);
      fused.disparity.setTo(std::numeric_limits<float>::quiet_NaN(), occluded);
      fused.confidence.setTo(std::numeric_limits<float>::quiet_NaN(), occluded);
    }
    coarse = fused.disparity;
    r.confidence = fused.confidence;
    clock.lap("fuse_planes");
  } else {
    // The paper's path: one value per superpixel; its histogram support is the confidence.
    coarse = paintSuperpixelDisparity(clustered, sp, invalid);
    SuperpixelDisparity support = clustered;
    support.disparity = clustered.confidence;
    r.confidence = paintSuperpixelDisparity(support, sp, invalid);
    clock.lap("refine_clusters");
  }

  // The integer search runs on the backend, the parabola on the host (subpixelDisparity's halves).
  backend.parabolaInputs(coarse, costs, config.subpixel.search_radius, ws.parabola);
  r.disparity = subpixelFromParabola(ws.parabola, costs.disparities);
  clock.lap("subpixel");
  if (config.pixel.enabled && config.pixel.fill_holes) {
    // Sky and the gray card stay empty; the descriptor border and every other hole is guessed
    // from its neighbours, with a confidence below every matched pixel's.
    cv::Mat fillable =
        exclusionMask(rgb.size(), config.exclusion.gray_card_rows, 0, 0, rgb_is_left);
    cv::bitwise_or(fillable, r.sky, fillable);
    cv::bitwise_not(fillable, fillable);
    if (config.pixel.speckle_size > 0)
      removeSpeckles(r.disparity, r.confidence, config.pixel.speckle_size, kSpeckleStep);
    fillMissingDisparity(r.disparity, r.confidence, fillable, occluded, kFilledConfidence);
    // The band first: the guesses it replaces get kFilledConfidence, which refineGuesses keeps,
    // so it does not refine what the band would overwrite (each reads only reliable pixels, which
    // neither writes, so the order changes no value).
    extendEdgeBand(r.disparity, r.confidence, fillable, rgb_is_left, config.max_disparity,
                   kReliableConfidence, kFilledConfidence);
    // Before the second opinion, which then decides the pixels moved across a depth edge from
    // their reliable neighbours of a like colour (measured: better than keeping the far side's
    // value, README "Depth edges onto colour edges").
    snapDepthEdges(r.disparity, r.confidence, r.rgb8, config.pixel.snap_radius, kSnapConfidence);
    if (config.pixel.refine_guesses)
      refineGuesses(r.disparity, r.confidence, r.rgb8, config.max_disparity, kReliableConfidence,
                    kFilledConfidence);
  }
  dropUnconfident(r.disparity, r.confidence, static_cast<float>(config.pixel.min_confidence));
  clock.lap("fill_holes");

  r.ndvi = computeNdviFromImages(r.disparity, rgb, nir, rgb_is_left, config.ndvi.min_signal);
  r.classes = classifyVegetation(r.ndvi, r.sky, config.ndvi.threshold);
  clock.lap("ndvi");
  return r;
}

}  // namespace msstereo
