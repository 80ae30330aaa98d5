// The whole pipeline scored on the simulated scenes of the paper's four experiments at the rig's
// full resolution: bad-2 and density over the pixels both cameras see, vegetation IoU of the NDVI
// classes, and the thin-object score (share of thin-object pixels within 2 px). The floors are
// the values measured on 2026-12-22 and 24 (in the comments) with a margin; a regression of the
// matcher, the refinements or the NDVI stage breaks them.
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

// Floors since 2026-12-22 (the 4 scan lines): the measured values in the comments, with a margin
// of 1.5-3 points on bad-2 and IoU and about 10 points on the thin-object score, which moves by
// several points with small changes around a rod. The rods' floors are at least the matcher
// issue's targets (rod-hedge 85 %, rod-3m 50 %); rod-3m and tall-grass-occlusion were raised on
// 2026-12-24 with the cross-shaped support window (README, "Cross-shaped support windows").

// Measured: bad-2 1.6 %, density 100 %, vegetation IoU 93.1 %.
TEST(ScenePipeline, TrunkGrass) {
  const auto s = scorePaperScene("trunk-grass");
  EXPECT_LE(s.disparity.bad2, 3.5);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_vegetation, 90.0);
  EXPECT_GE(s.iou_sky, 85.0);  // the sky is flooded from below the gray card
}

// Measured: bad-2 23.3 %, density 100 %, vegetation IoU 87.5 % (dry grass and blossoms have the
// NDVI of non-vegetation).
TEST(ScenePipeline, TallVegetation) {
  const auto s = scorePaperScene("tall-vegetation");
  EXPECT_LE(s.disparity.bad2, 26.0);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_vegetation, 84.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// Measured: bad-2 1.4 %, density 100 %, vegetation IoU 97.5 %.
TEST(ScenePipeline, PostHedge) {
  const auto s = scorePaperScene("post-hedge");
  EXPECT_LE(s.disparity.bad2, 3.5);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_vegetation, 94.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// Measured: bad-2 1.6 %, density 100 %, vegetation IoU 96.9 %, thin-object score 96.0 % of 7808
// rod pixels (94.6 % with the square box, 84.3 % with 8 scan lines, 58.5 % on 2026-12-14).
TEST(ScenePipeline, RodHedge) {
  const auto s = scorePaperScene("rod-hedge");
  EXPECT_LE(s.disparity.bad2, 3.5);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_vegetation, 94.0);
  EXPECT_GT(s.thin_pixels, 7000);
  EXPECT_GE(s.thin_recall, 85.0);
  EXPECT_GE(s.iou_sky, 85.0);
}

// The harder scenes. Measured on 2026-12-24 (cross-shaped support window): rod-3m bad-2 1.6 %,
// density 100 %, sky IoU 94.0 %, thin-object score 65.7 % of 1575 px (60.5 % with the square box,
// 55.0 % with 8 scan lines, 3.8 % on 2026-12-14); tall-grass-occlusion bad-2 16.9 %, density
// 100 %, vegetation IoU 94.9 %, thin 60.1 % of 2007 px (54.5 % with the square box, 47.9 % with 8
// lines); solar-panel bad-2 4.1 %, density 100 %, thin 100 % of 34870 px. Sky IoU 87.5-94.0 % in
// all seven scenes: the 2 px band along every edge next to the sky is never sky. With the colour
// model's flat-prediction fallback (README, "Where the prediction is flat"): rod-3m 75.7 % (72.1
// without it), tall-grass-occlusion 60.7 % (53.5 without it, which the floor of 55 rejects).
TEST(ScenePipeline, Rod3m) {
  const auto s = scorePaperScene("rod-3m");
  EXPECT_LE(s.disparity.bad2, 3.5);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_sky, 85.0);
  EXPECT_GT(s.thin_pixels, 1000);
  EXPECT_GE(s.thin_recall, 65.0);
}

TEST(ScenePipeline, TallGrassOcclusion) {
  const auto s = scorePaperScene("tall-grass-occlusion");
  EXPECT_LE(s.disparity.bad2, 20.0);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.iou_vegetation, 92.0);
  EXPECT_GE(s.thin_recall, 55.0);
}

TEST(ScenePipeline, SolarPanel) {
  const auto s = scorePaperScene("solar-panel");
  EXPECT_LE(s.disparity.bad2, 7.0);
  EXPECT_GE(s.disparity.density, 97.0);
  EXPECT_GE(s.thin_recall, 90.0);
  EXPECT_GE(s.iou_sky, 85.0);
}
