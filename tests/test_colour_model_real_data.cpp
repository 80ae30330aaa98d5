// The colour model of the NIR band on real pairs: fitted on the reliable pre-matches, it explains
// most of the NIR band (r2) from colour, and the second cost that uses it scores better than the
// gray image alone, on a Middlebury set turned cross-spectral and on a real RGB + NIR pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "msstereo/evaluate.hpp"
#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kData = MSSTEREO_DATA_DIR;

struct CaseRun {
  double bad2 = 0;
  msstereo::ColourToNirModel model;
};

CaseRun runCase(const msstereo::test::RealCase& c, int max_disparity, bool colour_model) {
  msstereo::Config config;
  config.max_disparity = max_disparity;
  config.second_cost.colour_model = colour_model;
  const msstereo::PipelineResult r = msstereo::runPipeline(c.rgb, c.nir, config, true);
  return {msstereo::scoreDisparity(r.disparity, c.gt, c.nonocc).bad2, r.colour_model};
}

void expectModelHelps(const fs::path& dir) {
  msstereo::test::RealCase c;
  if (!msstereo::test::readRealCase(dir, c)) GTEST_SKIP() << "data missing: " << dir;
  const int max_disparity = msstereo::test::maxDisparityOf(dir);
  ASSERT_GT(max_disparity, 0) << dir / "meta.txt";
  const CaseRun with = runCase(c, max_disparity, true);
  const CaseRun without = runCase(c, max_disparity, false);
  std::printf("%s: r2 %.2f, %d of %d pairs; bad-2 %.1f %% with the model, %.1f %% without\n",
              dir.filename().c_str(), with.model.r2, with.model.inliers, with.model.samples,
              with.bad2, without.bad2);
  EXPECT_TRUE(with.model.usable);
  EXPECT_GE(with.model.r2, 0.5);
  EXPECT_GE(with.model.samples, 2 * msstereo::ColourToNirModel::kMinSamples);
  EXPECT_EQ(without.model.samples, 0);  // the step did not run
  // Measured 2026-12-24: teddy 22.0 vs 26.4 %, epfl-0019 2.8 vs 3.9 %.
  EXPECT_LT(with.bad2, without.bad2 - 0.5);
}

}  // namespace

TEST(ColourModelRealData, TeddyScoresBetterWithTheModel) {
  expectModelHelps(kData / "xspectral-middlebury" / "teddy");
}

TEST(ColourModelRealData, RealNirPairScoresBetterWithTheModel) {
  expectModelHelps(kData / "xspectral-warped" / "epfl-0019");
}

TEST(ColourModelRealData, GrayRgbViewStillMatches) {
  // A monochrome camera in the RGB slot: r = g = b, so the model is a curve of the gray level;
  // the fit must stay finite and the matcher must still give a dense map.
  const fs::path dir = kData / "xspectral-middlebury" / "teddy";
  msstereo::test::RealCase c;
  if (!msstereo::test::readRealCase(dir, c)) GTEST_SKIP() << "data missing: " << dir;
  cv::Mat gray;
  cv::cvtColor(c.rgb, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(gray, c.rgb, cv::COLOR_GRAY2BGR);
  const CaseRun with = runCase(c, msstereo::test::maxDisparityOf(dir), true);
  std::printf("teddy in gray: r2 %.2f (%s), bad-2 %.1f %%\n", with.model.r2,
              with.model.usable ? "used" : "not used", with.bad2);
  for (double w : with.model.weights) EXPECT_TRUE(std::isfinite(w));
  EXPECT_LT(with.bad2, 40.0);
}
