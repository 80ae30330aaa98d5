// The sped-up host stages against the code they replaced (kept as references in
// superpixel_reference.hpp and stats_reference.hpp, or the stage's own float path) on real pairs of
// the data folder: superpixelDisparity, computeSuperpixelStats and computeNdviFromImages give the
// same numbers bit for bit, over thread counts (their row bands depend on it) and on odd-sized
// crops. The volume is a census pre-matching with semi-global aggregation of the real pair, the
// superpixels mean shift's of the real RGB image. Needs image files, so it is not a core test.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/vegetation.hpp"
#include "ndvi_reference.hpp"
#include "stats_reference.hpp"
#include "superpixel_reference.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace msstereo {
namespace {

struct RealCrop {
  std::string name;
  cv::Mat rgb, nir;
  int max_disparity;
};

// Odd-sized crops of teddy (Middlebury, cross-spectral) and epfl-0044 (warped RGB-NIR); false
// where the data is missing.
bool readCrops(std::vector<RealCrop>& crops) {
  const fs::path data = MSSTEREO_DATA_DIR;
  struct Source {
    fs::path dir;
    cv::Rect crop;
    int max_disparity;
  };
  for (const Source& s :
       {Source{data / "xspectral-middlebury" / "teddy", cv::Rect(13, 7, 297, 211), 64},
        Source{data / "xspectral-warped" / "epfl-0044", cv::Rect(31, 19, 353, 189), 64}}) {
    test::RealCase real;
    if (!test::readRealCase(s.dir, real)) return false;
    const cv::Rect crop = s.crop & cv::Rect(0, 0, real.rgb.cols, real.rgb.rows);
    crops.push_back({s.dir.filename().string(), real.rgb(crop).clone(), real.nir(crop).clone(),
                     s.max_disparity});
  }
  return true;
}

void requireCrops(std::vector<RealCrop>& crops) {
  if (!readCrops(crops)) {
    if (std::getenv("CI") != nullptr) FAIL() << "real pairs missing in " << MSSTEREO_DATA_DIR;
    GTEST_SKIP() << "data missing: " << MSSTEREO_DATA_DIR;
  }
}

// A real aggregated volume: census of the two gray views, pre-matched, semi-global aggregation.
CostVolume realVolume(const RealCrop& c) {
  cv::Mat gray;
  cv::cvtColor(c.rgb, gray, cv::COLOR_BGR2GRAY);
  DescriptorImage rl, ra, nl, na;
  censusTransform(gray, 2, 2, rl);
  censusTransform(gray, 4, 3, ra);
  censusTransform(c.nir, 2, 2, nl);
  censusTransform(c.nir, 4, 3, na);
  const CostVolume pre = prematchCosts(rl, ra, nl, na, c.max_disparity, 0.5, true);
  return aggregateSemiGlobal(pre, 10, 60);
}

// Restores OpenCV's thread count when the test ends.
struct ThreadCount {
  int saved = cv::getNumThreads();
  ~ThreadCount() { cv::setNumThreads(saved); }
};

void expectSameDisparity(const SuperpixelDisparity& a, const SuperpixelDisparity& b,
                         const std::string& what, int& with_value) {
  ASSERT_EQ(a.disparity.size(), b.disparity.size()) << what;
  for (std::size_t k = 0; k < a.disparity.size(); ++k) {
    ASSERT_EQ(std::memcmp(&a.disparity[k], &b.disparity[k], sizeof(float)), 0)
        << what << " superpixel " << k << ": " << a.disparity[k] << " vs " << b.disparity[k];
    ASSERT_EQ(a.confidence[k], b.confidence[k]) << what << " superpixel " << k;
    ASSERT_EQ(a.best_cost[k], b.best_cost[k]) << what << " superpixel " << k;
    with_value += std::isfinite(a.disparity[k]) ? 1 : 0;
  }
}

TEST(SpeedRealData, SuperpixelDisparityEqualsReference) {
  std::vector<RealCrop> crops;
  requireCrops(crops);
  if (HasFatalFailure() || IsSkipped()) return;
  ThreadCount restore;
  for (const RealCrop& c : crops) {
    const CostVolume v = realVolume(c);
    const Superpixels sp = meanShiftSuperpixels(c.rgb, SegmentationConfig{});
    ASSERT_GT(sp.count, 50) << c.name;
    const cv::Mat invalid = exclusionMask(c.rgb.size(), 9, 5, c.max_disparity, true);
    SuperpixelMatchConfig tight, loose;
    loose.minima_tolerance = 0.4;
    loose.max_minima_per_pixel = 64;
    int with_value = 0;
    for (const int threads : {1, 2, 3}) {
      cv::setNumThreads(threads);
      for (const SuperpixelMatchConfig& config : {tight, loose})
        for (const cv::Mat& mask : {cv::Mat(), invalid}) {
          const std::string what = c.name + " threads " + std::to_string(threads) + " tolerance " +
                                   std::to_string(config.minima_tolerance) +
                                   (mask.empty() ? "" : " masked");
          cv::setNumThreads(threads);
          const SuperpixelDisparity got = superpixelDisparity(v, sp, mask, config);
          cv::setNumThreads(1);
          const SuperpixelDisparity want = test::referenceSuperpixelDisparity(v, sp, mask, config);
          expectSameDisparity(got, want, what, with_value);
        }
    }
    // Most superpixels of a real pair get a value: the comparison is not of empty results.
    EXPECT_GT(with_value, 12 * sp.count / 4) << c.name;
  }
}

TEST(SpeedRealData, SuperpixelStatsEqualReference) {
  std::vector<RealCrop> crops;
  requireCrops(crops);
  if (HasFatalFailure() || IsSkipped()) return;
  ThreadCount restore;
  for (const RealCrop& c : crops) {
    const Superpixels sp = meanShiftSuperpixels(c.rgb, SegmentationConfig{});
    const SuperpixelStats want = test::referenceStats(sp, c.rgb);
    for (const int threads : {1, 2, 3, 7}) {
      cv::setNumThreads(threads);
      const SuperpixelStats got = computeSuperpixelStats(sp, c.rgb);
      const std::string what = c.name + " threads " + std::to_string(threads);
      ASSERT_EQ(got.pixel_count, want.pixel_count) << what;
      ASSERT_EQ(got.neighbours, want.neighbours) << what;
      for (int k = 0; k < sp.count; ++k) {
        ASSERT_EQ(got.mean_bgr[k], want.mean_bgr[k]) << what << " superpixel " << k;
        ASSERT_EQ(got.color_variance[k], want.color_variance[k]) << what << " superpixel " << k;
        ASSERT_EQ(got.mean_hue[k], want.mean_hue[k]) << what << " superpixel " << k;
        ASSERT_EQ(got.hue_concentration[k], want.hue_concentration[k])
            << what << " superpixel " << k;
      }
    }
  }
}

using test::unitScaled;

TEST(SpeedRealData, NdviFromImagesEqualsFloatPath) {
  std::vector<RealCrop> crops;
  requireCrops(crops);
  if (HasFatalFailure() || IsSkipped()) return;
  for (const RealCrop& c : crops) {
    // The disparity of the real volume: winners with their parabola.
    const CostVolume v = realVolume(c);
    const PixelWinners winners = pixelWinners(v, true);
    cv::Mat coarse;
    winners.disparity.convertTo(coarse, CV_32F);
    coarse.setTo(std::numeric_limits<float>::quiet_NaN(), winners.disparity < 0);
    const cv::Mat disparity = subpixelDisparity(coarse, v, 2);
    cv::Mat rgb16, nir16;
    c.rgb.convertTo(rgb16, CV_16U, 257);
    c.nir.convertTo(nir16, CV_16U, 257);
    for (const auto& [rgb, nir] :
         std::vector<std::pair<cv::Mat, cv::Mat>>{{c.rgb, c.nir}, {rgb16, nir16}, {c.rgb, nir16}}) {
      std::vector<cv::Mat> bgr;
      cv::split(rgb, bgr);
      const cv::Mat want = computeNdvi(disparity, unitScaled(bgr[2]), unitScaled(nir), true, 0.02);
      const cv::Mat got = computeNdviFromImages(disparity, rgb, nir, true, 0.02);
      int differing = 0, finite = 0;
      for (int y = 0; y < got.rows; ++y)
        for (int x = 0; x < got.cols; ++x) {
          const float a = got.at<float>(y, x), b = want.at<float>(y, x);
          differing += std::memcmp(&a, &b, sizeof a) != 0 ? 1 : 0;
          finite += std::isfinite(a) ? 1 : 0;
        }
      EXPECT_EQ(differing, 0) << c.name << " rgb depth " << rgb.depth();
      EXPECT_GT(finite, got.rows * got.cols / 2) << c.name;
    }
  }
}

}  // namespace
}  // namespace msstereo
