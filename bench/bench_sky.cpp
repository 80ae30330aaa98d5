// The sky stages at the rig's 1280x1024 with 100 disparities, on the white-wall-overcast scene
// (sky, a white wall and van reaching into it, the gray card): computeSkyMask with the RGB image
// only (colour, RGB texture, card) and with the NIR view (texture in both bands, the NIR test),
// and removeMatchedSky on the box-aggregated pre-match costs. Each is its own baseline: the sky
// stage must stay a few milliseconds.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/scene.hpp"

namespace {

struct SkyFrame {
  cv::Mat rgb8, nir8, sky, nir_textured;
  msstereo::Superpixels superpixels;
  msstereo::CostVolume boxed;
  msstereo::Config config;
};

const SkyFrame& skyFrame() {
  static SkyFrame f = [] {
    SkyFrame r;
    const msstereo::RenderedScene scene =
        msstereo::renderScene(msstereo::namedScene("white-wall-overcast"));
    r.rgb8 = scene.rgb;
    r.nir8 = msstereo::to8Bit(scene.nir);
    const auto& c = r.config;
    const cv::Mat gray = msstereo::toGray(r.rgb8);
    const auto lp = msstereo::localPattern(c.descriptor.local_radius, c.descriptor.local_sigma);
    const auto ap = msstereo::areaPattern(c.descriptor.area_radius, c.descriptor.area_sigma);
    const cv::Mat rl = msstereo::laplaceEdges(gray), ra = msstereo::robinsonEdges(gray);
    const cv::Mat nl = msstereo::laplaceEdges(r.nir8), na = msstereo::robinsonEdges(r.nir8);
    const msstereo::CostVolume raw = msstereo::prematchCosts(
        msstereo::computeDescriptors(rl, lp), msstereo::computeDescriptors(ra, ap),
        msstereo::computeDescriptors(nl, lp), msstereo::computeDescriptors(na, ap), c.max_disparity,
        c.descriptor.local_weight, true);
    msstereo::aggregateCosts(raw, c.aggregation.box_radius, r.boxed);
    r.superpixels = msstereo::meanShiftSuperpixels(r.rgb8, c.segmentation);
    r.sky = msstereo::computeSkyMask(r.rgb8, r.nir8, c.sky, 0, &r.nir_textured);
    return r;
  }();
  return f;
}

void BM_SkyMaskRgbOnly(benchmark::State& state) {
  const SkyFrame& f = skyFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(msstereo::computeSkyMask(f.rgb8, f.config.sky).data);
}

void BM_SkyMaskRgbNir(benchmark::State& state) {
  const SkyFrame& f = skyFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(msstereo::computeSkyMask(f.rgb8, f.nir8, f.config.sky).data);
  state.counters["sky_share"] = double(cv::countNonZero(f.sky)) / f.sky.total();
}

void BM_RemoveMatchedSky(benchmark::State& state) {
  const SkyFrame& f = skyFrame();
  for (auto _ : state)
    benchmark::DoNotOptimize(msstereo::removeMatchedSky(
                                 f.sky, f.nir_textured, f.superpixels, f.boxed, true, f.config.sky,
                                 f.config.pixel.uniqueness, f.config.pixel.lr_tolerance)
                                 .data);
}

}  // namespace

BENCHMARK(BM_SkyMaskRgbOnly)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_SkyMaskRgbNir)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_RemoveMatchedSky)->Unit(benchmark::kMillisecond)->MinTime(1.0);
