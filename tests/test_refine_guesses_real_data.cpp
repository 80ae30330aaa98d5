// refineGuesses on real cross-spectral pairs: with it the default pipeline turns more pixels from
// wrong to right than from right to wrong, and moves only guesses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {
constexpr float kGuess = 0.05f;  // the pipeline's highest confidence of a guess
}  // namespace

TEST(RefineGuesses, BeatsTheEightLineFillOnRealPairs) {
  // The default pipeline with and without the second opinion: of the scored pixels (all known
  // ones; non-occluded ones where the case has a mask) it turns from wrong to right (within 2 px)
  // more than from right to wrong. Measured 2026-12-22 (right / wrong): teddy 3494 / 2919,
  // epfl-0031 1344 / 476. Since the colour model of the NIR band (2026-12-24) the guesses start
  // from better costs and the second opinion no longer pays on teddy (1787 / 2184; dev-suite
  // bad-2 22.0 % with it, 21.8 % without) while it still does on the real NIR pairs and on the
  // simulator's rods in grass (README, "Colour model of the NIR band"), so two real NIR pairs test
  // it: epfl-0044 5537 / 2169, epfl-0031 666 / 415; since the depth-edge step (2026-12-25), which
  // hands it the pixels it moves, 6508 / 3298 and 2229 / 621.
  for (const char* name : {"xspectral-warped/epfl-0044", "xspectral-warped/epfl-0031"}) {
    const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / name;
    msstereo::test::RealCase real;
    if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
    msstereo::Config config;
    config.max_disparity = 64;
    const msstereo::PipelineResult with = msstereo::runPipeline(real.rgb, real.nir, config, true);
    config.pixel.refine_guesses = false;
    const msstereo::PipelineResult without =
        msstereo::runPipeline(real.rgb, real.nir, config, true);
    for (int y = 0; y < real.gt.rows; ++y)
      for (int x = 0; x < real.gt.cols; ++x) {
        const float a = without.disparity.at<float>(y, x), b = with.disparity.at<float>(y, x);
        if (!(a == b) && std::isfinite(a))
          ASSERT_LE(with.confidence.at<float>(y, x), kGuess) << "only guesses move";
      }
    const msstereo::test::ChangeCounts n =
        msstereo::test::countChanges(real, without.disparity, with.disparity);
    const long made_right = n.made_right, made_wrong = n.made_wrong;
    RecordProperty(std::string(name) + " made right", std::to_string(made_right));
    RecordProperty(std::string(name) + " made wrong", std::to_string(made_wrong));
    std::printf("%s: made right %ld, made wrong %ld\n", name, made_right, made_wrong);
    EXPECT_GT(made_right, 100) << name;
    EXPECT_GE(made_right, 11 * made_wrong / 10) << name;
  }
}
