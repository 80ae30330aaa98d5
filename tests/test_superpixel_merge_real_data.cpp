// meanShiftSuperpixels against the code it replaced (tests/mean_shift_reference.hpp: a serial
// join, per-pixel cv::Vec3f tables over the whole image in every pass of the merge, cv::resize
// for the upsampling): the same labels and count on real images of the data folder, on random
// images of odd sizes, on a region too large for exact float sums, over downsampling factors,
// minimum region sizes and thread counts.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>

#include "mean_shift_reference.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

using test::referenceMeanShiftSuperpixels;

void expectSameLabels(const Superpixels& a, const Superpixels& b, const std::string& what) {
  ASSERT_EQ(a.count, b.count) << what;
  ASSERT_EQ(a.labels.size(), b.labels.size()) << what;
  const int differing = cv::countNonZero(a.labels != b.labels);
  EXPECT_EQ(differing, 0) << what;
}

// Patches of a few colours with noise, so that regions of every size appear.
cv::Mat blockyImage(int w, int h, cv::RNG& rng) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int patch = (x / 7 + 3 * (y / 5)) % 4;
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<std::uint8_t>(60 * patch + 20 * c + rng.uniform(-12, 13));
    }
  return img;
}

}  // namespace

TEST(MatchingMeanShiftMerge, SameLabelsAsThePerPixelTables) {
  cv::RNG rng(99);
  int compared = 0;
  std::vector<std::pair<std::string, cv::Mat>> images;
  for (const char* f :
       {"xspectral-warped/epfl-0009/rgb.png", "xspectral-middlebury/teddy/rgb.png"}) {
    const std::string path = std::string(MSSTEREO_DATA_DIR) + "/" + f;
    const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << path;
    images.emplace_back(f, img);
  }
  images.emplace_back("blocky 33x21", blockyImage(33, 21, rng));
  images.emplace_back("blocky 1x1", blockyImage(1, 1, rng));
  images.emplace_back("blocky 97x7", blockyImage(97, 7, rng));
  for (const auto& [name, img] : images)
    for (const int downsample : {1, 2, 3})
      for (const int min_pixels : {1, 6, 40}) {
        SegmentationConfig config;
        config.downsample = downsample;
        config.min_region_pixels = min_pixels;
        expectSameLabels(meanShiftSuperpixels(img, config),
                         referenceMeanShiftSuperpixels(img, config),
                         name + " downsample " + std::to_string(downsample) + " min " +
                             std::to_string(min_pixels));
        ++compared;
      }
  EXPECT_EQ(compared, 45);
  // The regions are joined in bands of rows, one per thread: any split gives the same labels.
  const int threads = cv::getNumThreads();
  for (const int t : {1, 3, 8})
    for (const auto& [name, img] : images) {
      cv::setNumThreads(t);
      const Superpixels banded = meanShiftSuperpixels(img, SegmentationConfig{});
      cv::setNumThreads(threads);
      expectSameLabels(banded, referenceMeanShiftSuperpixels(img, SegmentationConfig{}),
                       name + " with " + std::to_string(t) + " threads");
    }
}

}  // namespace msstereo

namespace msstereo {
namespace {

// Noise, blocky patches or smooth ramps: from one region per pixel to a few large ones.
cv::Mat randomImage(int w, int h, int kind, cv::RNG& rng) {
  cv::Mat img(h, w, CV_8UC3);
  const int step = rng.uniform(2, 9);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        int v = 0;
        if (kind == 0) v = rng.uniform(0, 256);
        if (kind == 1) v = 50 * ((x / step + y / 3) % 5) + 15 * c + rng.uniform(-10, 11);
        if (kind == 2) v = 40 + 3 * ((x * x + 2 * y) % 11) + 10 * c;
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(v);
      }
  return img;
}

}  // namespace

TEST(MatchingMeanShiftMerge, SameLabelsOnRandomOddSizes) {
  // Odd sizes: the downsampled sizes do not divide the full ones, so the nearest upsampling's
  // rounding is tested too.
  cv::RNG rng(2024);
  for (int t = 0; t < 30; ++t) {
    const int w = 2 * rng.uniform(0, 60) + 1, h = 2 * rng.uniform(0, 45) + 1;
    const cv::Mat img = randomImage(w, h, t % 3, rng);
    for (const int downsample : {1, 2, 3})
      for (const int min_pixels : {1, 2, 6, 40}) {
        SegmentationConfig config;
        config.downsample = downsample;
        config.min_region_pixels = min_pixels;
        expectSameLabels(
            meanShiftSuperpixels(img, config), referenceMeanShiftSuperpixels(img, config),
            std::to_string(w) + "x" + std::to_string(h) + " kind " + std::to_string(t % 3) +
                " downsample " + std::to_string(downsample) + " min " + std::to_string(min_pixels));
      }
  }
}

TEST(MatchingMeanShiftMerge, SameLabelsWithARegionBeyondExactFloatSums) {
  // Region B (grey 201, 120000 pixels) has channel sums beyond 2^24, where the reference's float
  // sums in raster order round: its mean comes out below 201. The small region S (grey 230,
  // 2x2) touches B above and C (grey 201, exact) below, through a gap in the black band D. With
  // exact means B and C would tie and B's border, the first in raster order, would win; with
  // the reference's float means C is nearer.
  const int w = 400, h = 320;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar::all(201));
  img(cv::Rect(0, 300, w, 20)).setTo(cv::Scalar::all(0));
  img(cv::Rect(150, 302, 230, 18)).setTo(cv::Scalar::all(201));
  img(cv::Rect(200, 300, 2, 2)).setTo(cv::Scalar::all(230));
  SegmentationConfig config;
  config.downsample = 1;
  const Superpixels ours = meanShiftSuperpixels(img, config);
  expectSameLabels(ours, referenceMeanShiftSuperpixels(img, config), "large region");
  EXPECT_EQ(ours.labels.at<int>(300, 200), ours.labels.at<int>(310, 250)) << "S joins C";
  EXPECT_NE(ours.labels.at<int>(300, 200), ours.labels.at<int>(0, 0)) << "S does not join B";
}

}  // namespace msstereo
