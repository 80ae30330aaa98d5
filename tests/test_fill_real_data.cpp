// Matcher v2's filling (speckle removal, occluded pixels from the far side, holes and the border
// from their neighbours) on real cross-spectral pairs: it must beat leaving the pixels empty, and
// what it guesses must stay marked as a guess by its confidence.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "msstereo/evaluate.hpp"
#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {

struct Case {
  const char* name;
  double floor;  // bad-2 the default must stay under (measured, plus a margin)
};

}  // namespace

TEST(MatchingV2FillRealData, FillingBeatsHolesAndFilledPixelsRankLowest) {
  // Dev suite, default settings (08:30 UTC 2026-12-15): teddy bad-2 41.5 -> 38.9 (all known
  // pixels), epfl-0031 4.7 -> 1.5 (non-occluded). Floors below the numbers before the fill.
  for (const Case& c :
       {Case{"xspectral-middlebury/teddy", 40.5}, Case{"xspectral-warped/epfl-0031", 3.0}}) {
    const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / c.name;
    msstereo::test::RealCase real;
    if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
    const cv::Mat &rgb = real.rgb, &nir = real.nir, &gt = real.gt, &mask = real.nonocc;
    msstereo::Config config;
    config.max_disparity = 64;
    const msstereo::PipelineResult filled = msstereo::runPipeline(rgb, nir, config, true);
    config.pixel.fill_holes = false;
    const msstereo::PipelineResult holes = msstereo::runPipeline(rgb, nir, config, true);
    const msstereo::DisparityScores f = msstereo::scoreDisparity(filled.disparity, gt, mask);
    const msstereo::DisparityScores h = msstereo::scoreDisparity(holes.disparity, gt, mask);
    EXPECT_LE(f.bad2, c.floor) << c.name;
    EXPECT_LE(f.bad2, h.bad2 - 2.0) << c.name << ": filling must beat leaving holes";
    EXPECT_GT(f.density, h.density + 2.0) << c.name;
    // Every pixel the fill added ranks below every matched one, and the guesses are worse than
    // the own winners (confidence >= 0.5): the confidence stays honest.
    long guessed = 0, guessed_bad = 0, own = 0, own_bad = 0;
    for (int y = 0; y < gt.rows; ++y)
      for (int x = 0; x < gt.cols; ++x) {
        const float d = filled.disparity.at<float>(y, x), k = filled.confidence.at<float>(y, x);
        ASSERT_EQ(std::isnan(d), std::isnan(k)) << "confidence NaN exactly where no disparity";
        if (std::isfinite(d) && std::isnan(holes.disparity.at<float>(y, x)))
          ASSERT_LE(k, 0.05f) << c.name << " filled pixel " << x << "," << y;
        const float g = gt.at<float>(y, x);
        if (std::isnan(d) || !std::isfinite(g) || (!mask.empty() && !mask.at<std::uint8_t>(y, x)))
          continue;
        const bool bad = std::fabs(d - g) > 2.f;
        if (k <= 0.05f) guessed++, guessed_bad += bad;
        if (k >= 0.5f) own++, own_bad += bad;
      }
    ASSERT_GT(guessed, 0) << c.name;
    ASSERT_GT(own, 0) << c.name;
    EXPECT_GT(static_cast<double>(guessed_bad) / guessed, static_cast<double>(own_bad) / own)
        << c.name;
  }
}
