// Whole-pipeline tests on the built-in scene (known geometry and classes) and on crafted pairs.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "msstereo/evaluate.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/scene.hpp"

namespace {

using msstereo::Config;
using msstereo::runPipeline;

// The scene `msstereo demo` renders: post-hedge at 640x512 (f = 550 px), without the gray card.
const msstereo::RenderedScene& demoScene() {
  static const msstereo::RenderedScene scene = [] {
    msstereo::SceneSpec spec = msstereo::namedScene("post-hedge");
    msstereo::resizeSceneRig(spec, 640, 512);
    spec.rig.gray_card_rows = 0;
    return msstereo::renderScene(spec);
  }();
  return scene;
}

Config demoConfig() {
  Config c;
  c.max_disparity = 64;
  return c;
}

double vegetationIoU(const cv::Mat& classes, const cv::Mat& truth) {
  long inter = 0, uni = 0;
  for (int y = 0; y < classes.rows; ++y)
    for (int x = 0; x < classes.cols; ++x) {
      const bool p = classes.at<std::uint8_t>(y, x) == msstereo::kClassVegetation;
      const bool g = truth.at<std::uint8_t>(y, x) == msstereo::kClassVegetation;
      inter += p && g;
      uni += p || g;
    }
  return uni ? 100.0 * inter / uni : 0.0;
}

bool sameFloats(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (!(u == v || (std::isnan(u) && std::isnan(v)))) return false;
    }
  return true;
}

// Floors recorded on 2026-12-14 on the demo's post-hedge scene (measured: bad-2 14.5 %, density
// 87.7 %, vegetation IoU 86.8 %); a regression of the matcher or of the NDVI stage breaks them.
TEST(PipelineDemoScene, DisparityAndClassesMeetRecordedFloors) {
  const auto& s = demoScene();
  const auto r = runPipeline(s.rgb, s.nir, demoConfig(), true);
  const auto scores = msstereo::scoreDisparity(r.disparity, s.gt_disparity);
  std::printf("demo scene: bad-2 %.1f %%, density %.1f %%, vegetation IoU %.1f %%\n", scores.bad2,
              scores.density, vegetationIoU(r.classes, s.classes));
  EXPECT_LE(scores.bad2, 18.0);
  EXPECT_GE(scores.density, 84.0);
  EXPECT_GE(vegetationIoU(r.classes, s.classes), 82.0);
  // Sky pixels of the scene are found by the sky mask and get no disparity.
  long sky_truth = 0, sky_found = 0;
  for (int y = 0; y < r.sky.rows; ++y)
    for (int x = 0; x < r.sky.cols; ++x)
      if (s.classes.at<std::uint8_t>(y, x) == msstereo::kClassSky) {
        ++sky_truth;
        sky_found += r.sky.at<std::uint8_t>(y, x) != 0;
        if (r.sky.at<std::uint8_t>(y, x)) EXPECT_TRUE(std::isnan(r.disparity.at<float>(y, x)));
      }
  // 0.85: the sky mask that keeps bright solid objects (2026-12-15) loses a band of about 2 px
  // along every edge at this size (measured 88.3 % of the sky's pixels; 0.9 before it).
  EXPECT_GE(sky_found, 0.85 * sky_truth);
}

// The RGB camera on the right: mirroring both views turns the left/right pair into a right/left
// one, so the result must be the mirrored ground truth.
TEST(PipelineDemoScene, RgbOnTheRightGivesMirroredResult) {
  const auto& s = demoScene();
  cv::Mat rgb, nir, gt;
  cv::flip(s.rgb, rgb, 1);
  cv::flip(s.nir, nir, 1);
  cv::flip(s.gt_disparity, gt, 1);
  const auto r = runPipeline(rgb, nir, demoConfig(), false);
  const auto scores = msstereo::scoreDisparity(r.disparity, gt);
  std::printf("mirrored demo scene: bad-2 %.1f %%, density %.1f %%\n", scores.bad2, scores.density);
  EXPECT_LE(scores.bad2, 18.0);     // measured 14.4 %
  EXPECT_GE(scores.density, 84.0);  // measured 87.7 %
}

// 16-bit files carry the same picture: 8-bit values times 257 must give identical disparity and
// NDVI.
TEST(PipelineDemoScene, SixteenBitInputGivesSameResultAsEightBit) {
  const auto& s = demoScene();
  cv::Mat rgb16, nir16;
  s.rgb.convertTo(rgb16, CV_16U, 257.0);
  s.nir.convertTo(nir16, CV_16U, 257.0);
  const auto a = runPipeline(s.rgb, s.nir, demoConfig(), true);
  const auto b = runPipeline(rgb16, nir16, demoConfig(), true);
  EXPECT_TRUE(sameFloats(a.disparity, b.disparity));
  EXPECT_TRUE(sameFloats(a.ndvi, b.ndvi));
}

// Buffers are reused between frames: a second frame through the same Pipeline must not depend on
// what the first one left behind.
TEST(PipelineReuse, SecondFrameEqualsFreshRun) {
  const auto& s = demoScene();
  msstereo::Pipeline p(demoConfig());
  cv::Mat other_rgb, other_nir;
  cv::flip(s.rgb, other_rgb, -1);
  cv::flip(s.nir, other_nir, -1);
  (void)p.run(other_rgb, other_nir, true);
  const auto reused = p.run(s.rgb, s.nir, true);
  const auto fresh = runPipeline(s.rgb, s.nir, demoConfig(), true);
  EXPECT_TRUE(sameFloats(reused.disparity, fresh.disparity));
  EXPECT_EQ(reused.superpixels, fresh.superpixels);
}

// Property: a textured image against a copy of itself shifted by s pixels (as a gray "NIR" view)
// yields disparity s.
TEST(PipelineProperty, ShiftedCopyYieldsTheShift) {
  cv::Mat noise(200, 260, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat rgb;
  cv::GaussianBlur(noise, rgb, cv::Size(0, 0), 1.2);
  // Coloured blobs so that the superpixels have structure.
  for (int i = 0; i < 12; ++i)
    cv::circle(rgb, cv::Point(rng.uniform(0, 260), rng.uniform(0, 200)), rng.uniform(10, 30),
               cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)), -1);
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_BGR2GRAY);
  for (int shift : {4, 11}) {
    // NIR (right view) pixel x - shift shows what RGB pixel x shows.
    cv::Mat nir(gray.size(), CV_8UC1, cv::Scalar(0));
    gray.colRange(shift, gray.cols).copyTo(nir.colRange(0, gray.cols - shift));
    Config c;
    c.max_disparity = 24;
    c.sky.enabled = false;
    const auto r = runPipeline(rgb, nir, c, true);
    long valid = 0, matched = 0, right = 0;
    for (int y = 0; y < r.disparity.rows; ++y)
      for (int x = 0; x < r.disparity.cols; ++x) {
        const float d = r.disparity.at<float>(y, x);
        if (std::isnan(d)) continue;
        ++valid;
        // Guesses of the filling step (confidence <= 0.05) are left out: most of them lie in the
        // band x < shift that the NIR image does not show, where nothing can be matched.
        if (r.confidence.at<float>(y, x) <= 0.05f) continue;
        ++matched;
        right += std::fabs(d - shift) <= 0.5f;
      }
    EXPECT_GT(valid, 0.6 * r.disparity.total()) << "shift " << shift;
    EXPECT_GT(matched, 0.6 * r.disparity.total()) << "shift " << shift;
    // 0.94: measured 94.7 % for shift 4 since the self-similarity second cost joined the default
    // (its 5x5 boxes blur the cost near the blobs' borders); 0.95 held before.
    EXPECT_GE(right, 0.94 * matched) << "shift " << shift;
  }
}

TEST(PipelineInputs, RejectsMismatchedSizesAndTooLargeDisparity) {
  const cv::Mat rgb(40, 50, CV_8UC3, cv::Scalar(1, 2, 3)), nir(41, 50, CV_8UC1, cv::Scalar(4));
  EXPECT_THROW(runPipeline(rgb, nir, Config{}, true), msstereo::InputError);
  Config c;
  c.max_disparity = 50;
  const cv::Mat nir_ok(40, 50, CV_8UC1, cv::Scalar(4));
  EXPECT_THROW(runPipeline(rgb, nir_ok, c, true), msstereo::InputError);
  c.max_disparity = 49;
  EXPECT_NO_THROW(runPipeline(rgb, nir_ok, c, true));
}

}  // namespace
