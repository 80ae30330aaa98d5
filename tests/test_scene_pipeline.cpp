// The whole pipeline scored on the simulated scenes of the paper's four experiments at the rig's
// full resolution: bad-2 and density over the pixels both cameras see, vegetation IoU of the NDVI
// classes, and the thin-object score (share of thin-object pixels within 2 px). The floors were
// recorded on 2026-12-14 (measured values in the comments and the README) with a margin; a
// regression of the matcher, the refinements or the NDVI stage breaks them.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "msstereo/pipeline.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/scene_scores.hpp"

namespace {

msstereo::SceneScores scorePaperScene(const std::string& name) {
  const msstereo::SceneSpec spec = msstereo::namedScene(name);
  const msstereo::RenderedScene scene = msstereo::renderScene(spec);
  msstereo::Config config;  // the paper's 100 disparities
  config.exclusion.gray_card_rows = spec.rig.gray_card_rows;
  const msstereo::PipelineResult r = msstereo::runPipeline(scene.rgb, scene.nir, config, true);
  const msstereo::SceneScores s = msstereo::scoreScene(
      r.disparity, r.classes, scene.gt_disparity, scene.classes, scene.thin_mask, scene.occlusion);
  std::printf(
      "%s: bad-2 %.1f %%, density %.1f %%, IoU vegetation %.1f %% / non-vegetation %.1f %% "
      "/ sky %.1f %%, thin %.1f %% of %ld px\n",
      name.c_str(), s.disparity.bad2, s.disparity.density, s.iou_vegetation, s.iou_non_vegetation,
      s.iou_sky, s.thin_recall, s.thin_pixels);
  return s;
}

}  // namespace

// Measured: bad-2 24.4 %, density 92.6 %, vegetation IoU 83.8 %.
TEST(ScenePipeline, TrunkGrass) {
  const auto s = scorePaperScene("trunk-grass");
  EXPECT_LE(s.disparity.bad2, 28.0);
  EXPECT_GE(s.disparity.density, 89.0);
  EXPECT_GE(s.iou_vegetation, 79.0);
  EXPECT_GE(s.iou_sky, 85.0);  // the sky is flooded from below the gray card
}

// Measured: bad-2 38.1 %, density 86.6 %, vegetation IoU 76.8 % (dry grass and blossoms have the
// NDVI of non-vegetation).
TEST(ScenePipeline, TallVegetation) {
  const auto s = scorePaperScene("tall-vegetation");
  EXPECT_LE(s.disparity.bad2, 42.0);
  EXPECT_GE(s.disparity.density, 83.0);
  EXPECT_GE(s.iou_vegetation, 72.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// Measured: bad-2 19.0 %, density 92.5 %, vegetation IoU 89.7 %.
TEST(ScenePipeline, PostHedge) {
  const auto s = scorePaperScene("post-hedge");
  EXPECT_LE(s.disparity.bad2, 23.0);
  EXPECT_GE(s.disparity.density, 89.0);
  EXPECT_GE(s.iou_vegetation, 85.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// Measured: bad-2 20.4 %, density 92.2 %, vegetation IoU 89.5 %, thin-object score 58.5 % of
// 7808 rod pixels (the score moves by tens of points with small changes around the rod, hence the
// wider margin).
TEST(ScenePipeline, RodHedge) {
  const auto s = scorePaperScene("rod-hedge");
  EXPECT_LE(s.disparity.bad2, 24.0);
  EXPECT_GE(s.disparity.density, 89.0);
  EXPECT_GE(s.iou_vegetation, 85.0);
  EXPECT_GT(s.thin_pixels, 7000);
  EXPECT_GE(s.thin_recall, 45.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// The harder scenes. Measured on 2026-12-14: rod-3m bad-2 16.5 %, density 92.6 %, sky IoU 94.1 %,
// thin-object score 3.8 % of 1575 px (the rod at 3 m is lost, as in the paper: no floor on it);
// tall-grass-occlusion bad-2 31.4 %, density 91.3 %, thin 23.2 % of 2007 px (3.7 % before the sky
// mask's edge test, when the post's and rod's tops against the sky were called sky);
// solar-panel bad-2 27.2 %, density 92.5 %, thin 96.9 % of 34870 px. Sky IoU 87.6-94.1 % in all
// seven scenes: the 2 px band along every edge next to the sky is never sky.
TEST(ScenePipeline, Rod3m) {
  const auto s = scorePaperScene("rod-3m");
  EXPECT_LE(s.disparity.bad2, 20.0);
  EXPECT_GE(s.disparity.density, 89.0);
  EXPECT_GE(s.iou_sky, 85.0);
  EXPECT_GT(s.thin_pixels, 1000);
}

TEST(ScenePipeline, TallGrassOcclusion) {
  const auto s = scorePaperScene("tall-grass-occlusion");
  EXPECT_LE(s.disparity.bad2, 35.0);
  EXPECT_GE(s.disparity.density, 88.0);
  EXPECT_GE(s.iou_vegetation, 82.0);
  EXPECT_GE(s.thin_recall, 15.0);  // 3.7 % when the sky mask covered the tops of post and rod
}

TEST(ScenePipeline, SolarPanel) {
  const auto s = scorePaperScene("solar-panel");
  EXPECT_LE(s.disparity.bad2, 31.0);
  EXPECT_GE(s.disparity.density, 89.0);
  EXPECT_GE(s.thin_recall, 90.0);
  EXPECT_GE(s.iou_sky, 85.0);
}
