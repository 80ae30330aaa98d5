// The sky test of issue 12 item 2: real sky passes, bright solid objects do not. Unit cases of
// each piece of evidence (texture in both bands, the NIR appearance of a clear sky, the gray-card
// band found in the image, the matcher's reliable near matches), then the whole pipeline with
// default settings on the simulated scenes (sky found below the rig's gray card, a white wall and
// van under an overcast sky keep their depth) and on a real indoor scene (no sky).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/io.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/scene_scores.hpp"

namespace fs = std::filesystem;
using msstereo::computeSkyMask;
using msstereo::SkyConfig;

namespace {

// Bright blue-grey (BGR): hue 108, saturation 55, value 230, a bluish sky colour.
const cv::Vec3b kSky(230, 200, 180);
const cv::Vec3b kGreen(40, 140, 60);

// Rows [0, band) sky colour with a clear sky's NIR (half the blue), green vegetation below.
void skyPair(int rows, int cols, int band, cv::Mat& rgb, cv::Mat& nir) {
  rgb.create(rows, cols, CV_8UC3);
  nir.create(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      rgb.at<cv::Vec3b>(y, x) = y < band ? kSky : kGreen;
      nir.at<std::uint8_t>(y, x) = y < band ? kSky[0] / 2 : 180;
    }
}

// 2x2 blocks of random gray levels in [lo, hi): print, plaster or foliage at the mask's scale.
cv::Mat blockNoise(cv::Size size, int lo, int hi, std::uint64_t seed) {
  cv::Mat m(size, CV_8UC1);
  cv::RNG rng(seed);
  for (int y = 0; y < size.height; y += 2)
    for (int x = 0; x < size.width; x += 2)
      m(cv::Rect(x, y, 2, 2) & cv::Rect(0, 0, size.width, size.height)).setTo(rng.uniform(lo, hi));
  return m;
}

int skyIn(const cv::Mat& mask, const cv::Rect& r) {
  return cv::countNonZero(mask(r));
}

}  // namespace

// A bright grey patch with texture, touching the top: the colour rule alone calls it sky, the
// texture test does not; the plain sky beside it stays sky.
TEST(SkyMask, TexturedBrightSurfaceIsNotSky) {
  cv::Mat rgb, nir;
  skyPair(160, 200, 60, rgb, nir);
  const cv::Rect patch(120, 0, 80, 60);
  const cv::Mat tex = blockNoise(patch.size(), 170, 230, 7);
  cv::Mat tex3;
  cv::cvtColor(tex, tex3, cv::COLOR_GRAY2BGR);
  tex3.copyTo(rgb(patch));
  tex.copyTo(nir(patch));
  SkyConfig config;
  config.edge_max = 0;  // the full-resolution edge test alone would catch strong texture too
  config.texture_max = 0;
  EXPECT_GT(skyIn(computeSkyMask(rgb, nir, config), patch), patch.area() / 2)
      << "without the texture test the patch is sky";
  config.texture_max = SkyConfig{}.texture_max;
  const cv::Mat sky = computeSkyMask(rgb, nir, config);
  EXPECT_LT(skyIn(sky, cv::Rect(128, 0, 72, 56)), 72 * 56 / 50) << "the textured patch is sky";
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 0, 100, 52)), 100 * 52) << "the plain sky beside it is not";
}

// The sky beside a textured object and in the corner between two is sky: its texture is that of
// its own side of the boundary (a window with the pixel as a corner), not of a window centred on
// it, which holds the object (measured on the scenes: half the sky 3-6 px from an edge was lost).
// The object's own boundary stays textured.
TEST(SkyMask, SkyBesideAndBetweenTexturedObjectsIsSky) {
  cv::Mat rgb, nir;
  skyPair(160, 200, 60, rgb, nir);
  const cv::Rect block(100, 0, 100, 60), band(0, 44, 100, 16);  // a concave corner at (99, 43)
  for (const cv::Rect& r : {block, band}) {
    const cv::Mat tex = blockNoise(r.size(), 170, 230, static_cast<std::uint64_t>(r.x + 11));
    cv::cvtColor(tex, rgb(r), cv::COLOR_GRAY2BGR);
    tex.copyTo(nir(r));
  }
  SkyConfig config;
  config.edge_max = 0;  // the texture test alone
  const cv::Mat sky = computeSkyMask(rgb, nir, config);
  EXPECT_EQ(skyIn(sky, cv::Rect(92, 0, 8, 32)), 8 * 32) << "the 8 px beside the block";
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 36, 88, 8)), 88 * 8) << "the 8 px above the band";
  EXPECT_EQ(skyIn(sky, cv::Rect(88, 32, 8, 8)), 8 * 8) << "beside the corner";
  EXPECT_EQ(skyIn(sky, cv::Rect(100, 0, 100, 60)), 0) << "the block";
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 44, 100, 16)), 0) << "the band";
}

// Texture the NIR view alone shows (a surface nearer than the sky sees other detail there) makes
// a superpixel a surface when most of its pixels have it; a narrow band of it (sky beside a near
// object, which the NIR camera sees in front of that sky) leaves the sky alone.
TEST(SkyMask, TextureInTheNirAloneIsNotSky) {
  cv::Mat rgb, nir;
  skyPair(160, 200, 60, rgb, nir);
  blockNoise(cv::Size(100, 60), 40, 140, 3).copyTo(nir(cv::Rect(0, 0, 100, 60)));
  blockNoise(cv::Size(20, 60), 40, 140, 4).copyTo(nir(cv::Rect(120, 0, 20, 60)));
  cv::Mat nir_textured;
  const cv::Mat sky = computeSkyMask(rgb, nir, SkyConfig{}, 0, &nir_textured);
  ASSERT_EQ(nir_textured.size(), rgb.size());
  const cv::Rect top(0, 0, 200, 52);
  EXPECT_EQ(skyIn(sky, top), top.area()) << "the RGB view alone passes";
  EXPECT_GT(skyIn(nir_textured, cv::Rect(4, 4, 92, 44)), 92 * 44 * 9 / 10);
  EXPECT_EQ(skyIn(nir_textured, cv::Rect(150, 0, 50, 52)), 0);
  // Two superpixels, the halves; costs without any reliable match.
  msstereo::Superpixels sp;
  sp.labels.create(rgb.size(), CV_32SC1);
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) sp.labels.at<int>(y, x) = x < 100 ? 0 : 1;
  sp.count = 2;
  msstereo::CostVolume flat;
  flat.width = rgb.cols, flat.height = rgb.rows, flat.disparities = 8;
  flat.cost.assign(static_cast<std::size_t>(rgb.cols) * rgb.rows * 8, 60);
  const cv::Mat out =
      msstereo::removeMatchedSky(sky, nir_textured, sp, flat, true, SkyConfig{}, 0.05, 1);
  EXPECT_EQ(skyIn(out, cv::Rect(0, 0, 100, 60)), 0) << "textured in the NIR";
  EXPECT_EQ(skyIn(out, cv::Rect(100, 0, 100, 52)), 100 * 52) << "a band beside a near object";
}

// A pale blue surface (paint reflects the NIR about as well as the blue) is not a clear sky,
// which is dark in the NIR; the ratio is a config key.
TEST(SkyMask, BluishSkyMustBeDarkInTheNir) {
  cv::Mat rgb, nir;
  skyPair(160, 200, 60, rgb, nir);
  const cv::Rect top(0, 0, 200, 52);
  SkyConfig config;
  EXPECT_EQ(skyIn(computeSkyMask(rgb, nir, config), top), top.area()) << "NIR = blue / 2";
  nir.rowRange(0, 60).setTo(kSky[0]);  // NIR as bright as the blue
  EXPECT_EQ(skyIn(computeSkyMask(rgb, nir, config), top), 0);
  config.blue_nir_ratio_max = 1.0;
  // Rows well above the green below, whose low blue the blur mixes in near the boundary.
  EXPECT_EQ(skyIn(computeSkyMask(rgb, nir, config), cv::Rect(0, 0, 200, 40)), 200 * 40);
  // A grey (overcast) sky is bright in the NIR too: the NIR test is for bluish pixels only.
  rgb.rowRange(0, 60).setTo(cv::Scalar(210, 210, 210));
  nir.rowRange(0, 60).setTo(210);
  EXPECT_EQ(skyIn(computeSkyMask(rgb, nir, SkyConfig{}), top), top.area());
}

// The rig's gray card covers the top rows across the whole width; with default settings (no card
// rows given) it is found in the image and the sky flooded from below it.
TEST(SkyMask, GrayCardBandFoundInTheImage) {
  cv::Mat rgb, nir;
  skyPair(160, 200, 60, rgb, nir);
  rgb.rowRange(0, 12).setTo(cv::Scalar(45, 45, 45));
  nir.rowRange(0, 12).setTo(45);
  SkyConfig config;
  config.find_gray_card = false;
  EXPECT_EQ(cv::countNonZero(computeSkyMask(rgb, nir, config)), 0) << "flooded from row 0";
  config.find_gray_card = true;
  const cv::Mat sky = computeSkyMask(rgb, nir, config);
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 0, 200, 12)), 0) << "the card is not sky";
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 20, 200, 32)), 200 * 32) << "the sky below the card is";
  EXPECT_EQ(skyIn(sky, cv::Rect(0, 70, 200, 90)), 0);
  // A textured (scene) band at the top is no card: nothing is flooded from below it.
  cv::cvtColor(blockNoise(cv::Size(200, 12), 20, 90, 5), rgb.rowRange(0, 12), cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::countNonZero(computeSkyMask(rgb, nir, config)), 0);
}

// The matcher's test: a superpixel of the sky mask in which most pixels match reliably at a
// disparity is a surface; one that matches at 0 (infinity), or has no reliable match, is sky.
TEST(SkyMask, ReliableNearMatchesRemoveASuperpixelFromTheSky) {
  const int rows = 40, cols = 150, nd = 30;
  msstereo::Superpixels sp;
  sp.labels.create(rows, cols, CV_32SC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) sp.labels.at<int>(y, x) = x / 50;  // three superpixels
  sp.count = 3;
  const cv::Mat sky(rows, cols, CV_8UC1, cv::Scalar(255));
  // 0: a surface whose costs have a clear minimum at d = 20; 1: the sky matching at 0;
  // 2: plain, every disparity costs the same (no reliable winner).
  msstereo::CostVolume v;
  v.width = cols, v.height = rows, v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(cols) * rows * nd);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      for (int d = 0; d < nd; ++d) {
        const int label = x / 50;
        const int best = label == 0 ? 20 : 0;
        v.at(x, y)[d] = label == 2 ? 60 : (d == best ? 10 : 80);
      }
  SkyConfig config;
  const cv::Mat out = msstereo::removeMatchedSky(sky, cv::Mat(), sp, v, true, config, 0.05, 1);
  EXPECT_EQ(skyIn(out, cv::Rect(0, 0, 50, rows)), 0) << "the surface is still sky";
  EXPECT_EQ(skyIn(out, cv::Rect(50, 0, 50, rows)), 50 * rows) << "matched at infinity";
  EXPECT_EQ(skyIn(out, cv::Rect(100, 0, 50, rows)), 50 * rows) << "no reliable match";
  config.matched_min_disparity = 21;  // the surface is now "as far as the sky"
  EXPECT_EQ(
      cv::countNonZero(msstereo::removeMatchedSky(sky, cv::Mat(), sp, v, true, config, 0.05, 1)),
      rows * cols);
  config = SkyConfig{};
  config.matched_share_max = 1.0;  // off
  EXPECT_EQ(
      cv::countNonZero(msstereo::removeMatchedSky(sky, cv::Mat(), sp, v, true, config, 0.05, 1)),
      rows * cols);
}

// ---- the whole pipeline, default settings -----------------------------------------------------

namespace {

// A built-in scene at half the rig's size (the gray card scaled with it).
msstereo::RenderedScene renderHalfSize(const std::string& name) {
  msstereo::SceneSpec spec = msstereo::namedScene(name);
  msstereo::resizeSceneRig(spec, 640, 512);
  return msstereo::renderScene(spec);
}

// The default Config (no gray-card rows given, as for images straight from the rig) but for the
// disparity range, the rig's 100 at half size.
msstereo::Config halfSizeConfig() {
  msstereo::Config config;
  config.max_disparity = 50;
  return config;
}

struct SkyRun {
  msstereo::PipelineResult result;
  msstereo::SceneScores scores;
};

SkyRun processScene(const std::string& name, const msstereo::RenderedScene& scene,
                    const msstereo::Config& config) {
  SkyRun out;
  out.result = msstereo::runPipeline(scene.rgb, scene.nir, config, true);
  out.scores = msstereo::scoreScene(out.result.disparity, out.result.classes, scene.gt_disparity,
                                    scene.classes, scene.thin_mask, scene.occlusion);
  std::printf("%s: sky IoU %.1f %%, bad-2 %.1f %%, density %.1f %%\n", name.c_str(),
              out.scores.iou_sky, out.scores.disparity.bad2, out.scores.disparity.density);
  return out;
}

// Share (percent) of an object's pixels that are sky, and that have a disparity.
void expectObjectKeepsDepth(const msstereo::RenderedScene& scene, const SkyRun& run, int id,
                            const std::string& what) {
  const cv::Mat object = scene.object_ids == id;
  const int pixels = cv::countNonZero(object);
  ASSERT_GT(pixels, 1000) << what << ": object " << id << " is in view";
  cv::Mat sky_on_object;
  cv::bitwise_and(run.result.sky, object, sky_on_object);
  const cv::Mat with_depth = (run.result.disparity == run.result.disparity) & object;
  const double sky_share = 100.0 * cv::countNonZero(sky_on_object) / pixels;
  const double depth_share = 100.0 * cv::countNonZero(with_depth) / pixels;
  std::printf("%s, object %d: %d px, %.1f %% sky, %.1f %% with disparity\n", what.c_str(), id,
              pixels, sky_share, depth_share);
  EXPECT_LT(sky_share, 2.0) << what << ": object " << id;
  EXPECT_GT(depth_share, 80.0) << what << ": object " << id;
}

}  // namespace

// Before this test existed the flood started at row 0, on the card, and found no sky at all in
// any scene (sky IoU 0 %) unless exclusion.gray_card_rows was set. At the rig's full size, as the
// ScenePipeline floors (85 %, measured there with the card rows given: 88.7-92.2 % on these
// scenes); here no card rows are given and the card is found in the image. Measured on
// 2026-12-15: 92.2 / 88.6 / 89.6 % (main with the card rows: 92.2 / 88.7 / 89.6 %). At half size
// the 2 px band that sky.edge_max keeps along every edge is alone 13-19 % of the sky, and even
// main with the card rows measured 84.4 / 77.5 / 79.6 %, so half size cannot judge an 80 % bound.
TEST(SkyScenes, RealSkyFoundBelowTheGrayCardWithDefaultSettings) {
  for (const char* name : {"trunk-grass", "post-hedge", "solar-panel"}) {
    const msstereo::RenderedScene scene = msstereo::renderScene(msstereo::namedScene(name));
    const SkyRun r = processScene(name, scene, msstereo::Config{});  // the rig's 100 disparities
    EXPECT_GE(r.scores.iou_sky, 85.0) << name;
  }
}

// A white wall at 9 m and a white van at 6 m reach into the sky rows under an overcast sky of
// about their brightness: the sky is still found, and the wall and van (object ids 3 and 4, the
// scene's objects in order) are not sky and keep their depth. Also with the texture tests off:
// the matcher's evidence alone (they match nearer than infinity) keeps them.
TEST(SkyScenes, WhiteWallAndVanUnderOvercastSkyKeepTheirDepth) {
  const msstereo::RenderedScene scene = renderHalfSize("white-wall-overcast");
  const SkyRun r = processScene("white-wall-overcast", scene, halfSizeConfig());
  EXPECT_GE(r.scores.iou_sky, 80.0);
  for (const int id : {3, 4}) expectObjectKeepsDepth(scene, r, id, "defaults");

  msstereo::Config no_texture = halfSizeConfig();
  no_texture.sky.texture_max = 0;
  // The card search needs the texture bound; the card rows are given instead.
  msstereo::SceneSpec spec = msstereo::namedScene("white-wall-overcast");
  msstereo::resizeSceneRig(spec, 640, 512);
  no_texture.exclusion.gray_card_rows = spec.rig.gray_card_rows;
  const SkyRun m = processScene("white-wall-overcast, texture test off", scene, no_texture);
  EXPECT_GE(m.scores.iou_sky, 80.0);
  for (const int id : {3, 4}) expectObjectKeepsDepth(scene, m, id, "texture test off");
}

// Indoor, real data: the white wall and paper of Middlebury teddy are not sky with default
// settings (12.6 % of the image was, before; with the sky off density is 91.7 %).
TEST(SkyRealData, TeddyShowsAlmostNoSky) {
  const fs::path folder = fs::path(MSSTEREO_DATA_DIR) / "xspectral-middlebury" / "teddy";
  if (!fs::exists(folder / "rgb.png")) GTEST_SKIP() << "no data at " << folder;
  const cv::Mat rgb = msstereo::readImageChecked((folder / "rgb.png").string(), "RGB image");
  cv::Mat nir = msstereo::readImageChecked((folder / "nir.png").string(), "NIR image");
  if (nir.channels() == 3) cv::cvtColor(nir, nir, cv::COLOR_BGR2GRAY);
  msstereo::Config config;
  config.max_disparity = 64;
  const msstereo::PipelineResult r = msstereo::runPipeline(rgb, nir, config, true);
  const double share = 100.0 * cv::countNonZero(r.sky) / r.sky.total();
  std::printf("teddy: %.2f %% sky\n", share);
  EXPECT_LT(share, 2.0);
}
