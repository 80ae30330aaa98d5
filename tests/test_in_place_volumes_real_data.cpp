// The pipeline keeps one 8-bit cost volume that the box filter and the semi-global aggregation
// overwrite in place; this holds it to the computation with a separate volume per step
// (Pipeline::keepSeparateVolumes) on a real crop, for each aggregation method: the disparity and
// the confidence must be the same bit for bit (NaN where the other is NaN), on a first and on a
// reused second frame, and with Pipeline::prepare before the first. Needs image files, so it is not
// among the core tests.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {

// "" when a and b are the same float image bit for bit, else where they first differ.
std::string firstDifference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != CV_32FC1 || b.type() != CV_32FC1)
    return "size or type differs";
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      if (std::memcmp(&a.at<float>(y, x), &b.at<float>(y, x), sizeof(float)) != 0)
        return "at x=" + std::to_string(x) + " y=" + std::to_string(y) + ": " +
               std::to_string(a.at<float>(y, x)) + " vs " + std::to_string(b.at<float>(y, x));
  return "";
}

}  // namespace

TEST(InPlaceVolumesRealData, SameDisparityAndConfidenceAsSeparateVolumes) {
  const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / "xspectral-middlebury" / "teddy";
  msstereo::test::RealCase real;
  if (!msstereo::test::readRealCase(dir, real)) {
    if (std::getenv("CI") != nullptr) FAIL() << "teddy pair missing in " << dir;
    GTEST_SKIP() << "data missing: " << dir;
  }
  // An odd-sized crop keeps the test short; the sky test and the superpixels still run on it.
  const cv::Rect crop(17, 11, 301, 203);
  const cv::Mat rgb = real.rgb(crop).clone(), nir = real.nir(crop).clone();
  int compared = 0;
  for (const char* method : {"sgm", "box", "none"}) {
    msstereo::Config config;
    config.max_disparity = 48;
    msstereo::parseChoice(method, config.aggregation.method);
    msstereo::Pipeline separate(config), in_place(config);
    separate.keepSeparateVolumes(true);
    in_place.prepare(rgb.size());  // the CLI's order; prepare changes no result either
    for (int frame = 0; frame < 2; ++frame) {
      const msstereo::PipelineResult e = separate.run(rgb, nir, true);
      const msstereo::PipelineResult a = in_place.run(rgb, nir, true);
      ASSERT_GT(cv::countNonZero(e.disparity == e.disparity), 0)
          << method << ": no disparity at all, the comparison would be void";
      EXPECT_EQ(firstDifference(a.disparity, e.disparity), "")
          << method << " frame " << frame << " disparity";
      EXPECT_EQ(firstDifference(a.confidence, e.confidence), "")
          << method << " frame " << frame << " confidence";
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6);
}

TEST(InPlaceVolumesRealData, PrepareRejectsAnEmptySize) {
  msstereo::Pipeline pipeline{msstereo::Config()};
  EXPECT_THROW(pipeline.prepare(cv::Size(0, 10)), msstereo::InputError);
  EXPECT_THROW(pipeline.prepare(cv::Size(10, -1)), msstereo::InputError);
}
