// snapDepthEdges on real pairs: with it the default pipeline turns more pixels from wrong to right
// than from right to wrong, on a cross-spectral Middlebury set (many depth edges) and on a real
// RGB + NIR pair over posts, and it keeps the thin post.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

TEST(SnapDepthEdges, TurnsFattenedPixelsRightOnRealPairs) {
  // Measured 2026-12-25 (made right / made wrong, of the scored pixels: all known ones, the
  // non-occluded ones where the case has a mask): teddy 1702 / 271, art 2712 / 210, epfl-0044
  // 2314 / 570, epfl-0033 2417 / 69; the thin posts lost no pixel within 2 px.
  for (const char* name : {"xspectral-middlebury/teddy", "xspectral-middlebury/art",
                           "xspectral-warped/epfl-0044", "xspectral-warped/epfl-0033"}) {
    const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / name;
    msstereo::test::RealCase real;
    if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
    msstereo::Config config;
    config.max_disparity = msstereo::test::maxDisparityOf(dir);
    ASSERT_GT(config.max_disparity, 0) << dir / "meta.txt";
    const msstereo::PipelineResult with = msstereo::runPipeline(real.rgb, real.nir, config, true);
    config.pixel.snap_radius = 0;
    const msstereo::PipelineResult without =
        msstereo::runPipeline(real.rgb, real.nir, config, true);
    const cv::Mat thin = fs::exists(dir / "thin_mask.png")
                             ? cv::imread((dir / "thin_mask.png").string(), cv::IMREAD_GRAYSCALE)
                             : cv::Mat();
    const auto [made_right, made_wrong, thin_before, thin_after] =
        msstereo::test::countChanges(real, without.disparity, with.disparity, thin);
    RecordProperty(std::string(name) + " made right", std::to_string(made_right));
    RecordProperty(std::string(name) + " made wrong", std::to_string(made_wrong));
    std::printf("%s: made right %ld, made wrong %ld, thin post within 2 px %ld -> %ld\n", name,
                made_right, made_wrong, thin_before, thin_after);
    EXPECT_GT(made_right, 1000) << name;
    EXPECT_GE(made_right, 3 * made_wrong) << name;
    EXPECT_GE(thin_after, thin_before) << name;
  }
}
