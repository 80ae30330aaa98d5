// The one-pass forms of the host stages give the same numbers as the obvious formulation they
// replace (kept here as the reference), bit for bit, so the disparity and NDVI do not change.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "msstereo/matching.hpp"
#include "msstereo/vegetation.hpp"
#include "ndvi_reference.hpp"
#include "stats_reference.hpp"

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Bitwise equality of two float images (NaN equals NaN).
void expectSameFloats(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.type(), CV_32FC1) << what;
  ASSERT_EQ(b.type(), CV_32FC1) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  int differing = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (std::memcmp(&u, &v, sizeof u) != 0 && ++differing <= 3)
        ADD_FAILURE() << what << " at (" << x << ", " << y << "): " << u << " vs " << v;
    }
  EXPECT_EQ(differing, 0) << what;
}

using msstereo::test::unitScaled;

TEST(SpeedNdvi, FromImagesEqualsFloatPathFor8And16Bit) {
  const cv::Size size(131, 37);
  cv::RNG rng(5);
  cv::Mat d(size, CV_32FC1);
  rng.fill(d, cv::RNG::UNIFORM, -2.f, 40.f);  // some matches fall outside the NIR image
  for (int i = 0; i < 300; ++i)
    d.at<float>(rng.uniform(0, size.height), rng.uniform(0, size.width)) = kNaN;
  cv::Mat rgb8(size, CV_8UC3), nir8(size, CV_8UC1);
  rng.fill(rgb8, cv::RNG::UNIFORM, 0, 256);
  rng.fill(nir8, cv::RNG::UNIFORM, 0, 256);
  rgb8(cv::Rect(0, 0, 20, 10)).setTo(cv::Scalar::all(0));  // NIR + RED below min_signal
  nir8(cv::Rect(0, 0, 60, 10)).setTo(cv::Scalar::all(0));
  cv::Mat rgb16, nir16;
  rgb8.convertTo(rgb16, CV_16U, 257);
  nir8.convertTo(nir16, CV_16U, 257);
  for (bool left : {true, false}) {
    for (const auto& [rgb, nir] : std::vector<std::pair<cv::Mat, cv::Mat>>{
             {rgb8, nir8}, {rgb16, nir16}, {rgb8, nir16}, {rgb16, nir8}}) {
      std::vector<cv::Mat> bgr;
      cv::split(rgb, bgr);
      const cv::Mat expected =
          msstereo::computeNdvi(d, unitScaled(bgr[2]), unitScaled(nir), left, 0.02);
      const cv::Mat got = msstereo::computeNdviFromImages(d, rgb, nir, left, 0.02);
      expectSameFloats(got, expected,
                       "rgb depth " + std::to_string(rgb.depth()) + ", nir depth " +
                           std::to_string(nir.depth()) + (left ? ", left" : ", right"));
    }
  }
  EXPECT_ANY_THROW(msstereo::computeNdviFromImages(d, nir8, nir8, true, 0.02));
  EXPECT_ANY_THROW(msstereo::computeNdviFromImages(d, rgb8, rgb8, true, 0.02));
}

TEST(SpeedSuperpixelStats, EqualsPerPixelReferenceOnRandomLabels) {
  const cv::Size size(97, 53);
  cv::RNG rng(11);
  cv::Mat rgb(size, CV_8UC3);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  // Blocky labels (long boundaries) with some single-pixel islands, one label unused.
  msstereo::Superpixels sp;
  sp.count = 40;
  sp.labels.create(size, CV_32SC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) sp.labels.at<int>(y, x) = (y / 9) * 6 + x / 17;
  for (int i = 0; i < 50; ++i)
    sp.labels.at<int>(rng.uniform(0, size.height), rng.uniform(0, size.width)) = rng.uniform(0, 39);
  const auto got = msstereo::computeSuperpixelStats(sp, rgb);
  const auto want = msstereo::test::referenceStats(sp, rgb);
  EXPECT_EQ(got.pixel_count, want.pixel_count);
  EXPECT_EQ(got.neighbours, want.neighbours);
  for (int k = 0; k < sp.count; ++k) {
    EXPECT_EQ(got.mean_bgr[k], want.mean_bgr[k]) << k;
    EXPECT_EQ(got.color_variance[k], want.color_variance[k]) << k;
    EXPECT_EQ(got.mean_hue[k], want.mean_hue[k]) << k;
    EXPECT_EQ(got.hue_concentration[k], want.hue_concentration[k]) << k;
  }
}

// The row bands (one per thread): labels that continue from one band into the next, and one that
// leaves a band out (its hue sum goes on in raster order over three bands), over thread counts.
TEST(SpeedSuperpixelStats, BandsEqualReferenceOverThreadCounts) {
  const cv::Size size(83, 61);
  cv::RNG rng(12);
  cv::Mat rgb(size, CV_8UC3);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  msstereo::Superpixels sp;
  sp.count = 60;
  sp.labels.create(size, CV_32SC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      sp.labels.at<int>(y, x) = x < 3                            ? 57
                                : (x > 79 && (y < 12 || y > 50)) ? 58
                                                                 : (y / 13) * 8 + x / 11;
  for (int i = 0; i < 60; ++i)
    sp.labels.at<int>(rng.uniform(0, size.height), rng.uniform(0, size.width)) = rng.uniform(0, 57);
  const auto want = msstereo::test::referenceStats(sp, rgb);
  const int threads = cv::getNumThreads();
  for (const int t : {1, 2, 3, 4, 9}) {
    cv::setNumThreads(t);
    const auto got = msstereo::computeSuperpixelStats(sp, rgb);
    cv::setNumThreads(threads);
    ASSERT_EQ(got.pixel_count, want.pixel_count) << t;
    ASSERT_EQ(got.neighbours, want.neighbours) << t;
    for (int k = 0; k < sp.count; ++k) {
      ASSERT_EQ(got.mean_bgr[k], want.mean_bgr[k]) << t << " " << k;
      ASSERT_EQ(got.color_variance[k], want.color_variance[k]) << t << " " << k;
      ASSERT_EQ(got.mean_hue[k], want.mean_hue[k]) << t << " " << k;
      ASSERT_EQ(got.hue_concentration[k], want.hue_concentration[k]) << t << " " << k;
    }
  }
}

TEST(SpeedSubpixel, ParallelRowsEqualSingleThread) {
  cv::Mat in(61, 83, CV_16SC4);
  cv::RNG rng(2);
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x)
      in.at<cv::Vec4s>(y, x) = cv::Vec4s(rng.uniform(-1, 50), rng.uniform(0, 200),
                                         rng.uniform(0, 100), rng.uniform(0, 200));
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat one = msstereo::subpixelFromParabola(in, 50);
  cv::setNumThreads(3);
  const cv::Mat many = msstereo::subpixelFromParabola(in, 50);
  cv::setNumThreads(threads);
  expectSameFloats(many, one, "subpixel");
  // And each value is the parabola of its own inputs.
  const cv::Vec4s p = in.at<cv::Vec4s>(30, 40);
  const float v = many.at<float>(30, 40);
  if (p[0] < 0 || p[2] >= msstereo::CostVolume::kMaxCost) {
    EXPECT_TRUE(std::isnan(v));
  } else if (p[0] > 0 && p[0] < 49) {
    EXPECT_EQ(v, p[0] + msstereo::parabolaOffset(p[1], p[2], p[3]));
  }
}

}  // namespace
