// Matcher v2's second cost on real data: with its default settings the fused cost (descriptors +
// self-similarity descriptors) beats the descriptor cost alone by bad-2 on a pseudo-NIR
// Middlebury set and on a real RGB/NIR pair. Needs image files, so it is not among the core tests
// of tools/cross_test.sh (test_matching_second_cost.cpp has those).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "msstereo/evaluate.hpp"
#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kData = MSSTEREO_DATA_DIR;

using msstereo::test::maxDisparityOf;

double bad2(const fs::path& dir, const msstereo::Config& config) {
  const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
  const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = msstereo::readDisparityMap((dir / "gt.pfm").string(), {}, "gt");
  cv::Mat mask;
  if (fs::exists(dir / "nonocc.png"))
    mask = cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
  const msstereo::PipelineResult r = msstereo::runPipeline(rgb, nir, config, true);
  return msstereo::scoreDisparity(r.disparity, gt, mask).bad2;
}

}  // namespace

TEST(SecondCostRealData, FusedDefaultBeatsDescriptorCostAlone) {
  for (const char* name : {"xspectral-middlebury/teddy", "xspectral-warped/epfl-0044"}) {
    const fs::path dir = kData / name;
    if (!fs::exists(dir / "gt.pfm")) GTEST_SKIP() << "data missing: " << dir;
    msstereo::Config fused;
    fused.max_disparity = maxDisparityOf(dir);
    ASSERT_GT(fused.max_disparity, 0) << dir / "meta.txt";
    ASSERT_TRUE(fused.second_cost.enabled) << "the second cost is part of the default matcher";
    msstereo::Config alone = fused;
    alone.second_cost.enabled = false;
    const double with = bad2(dir, fused), without = bad2(dir, alone);
    // Measured: teddy 44.0 -> 41.5 %, epfl-0044 49.0 -> 36.1 %; at least 1 point, not noise.
    EXPECT_LT(with, without - 1.0)
        << name << ": fused " << with << " % vs descriptors " << without << " %";
  }
}
