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

cv::Mat unitScaled(const cv::Mat& channel) {
  cv::Mat out;
  channel.convertTo(out, CV_32F);
  const float full = channel.depth() == CV_16U ? 65535.f : 255.f;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) out.at<float>(y, x) /= full;
  return out;
}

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

// The statistics as first written: doubles per pixel, cos/sin per pixel, neighbours collected
// per boundary pixel.
msstereo::SuperpixelStats referenceStats(const msstereo::Superpixels& sp, const cv::Mat& rgb8) {
  const int n = sp.count;
  msstereo::SuperpixelStats s;
  s.pixel_count.assign(n, 0);
  s.mean_bgr.assign(n, cv::Vec3f(0, 0, 0));
  s.color_variance.assign(n, 0.f);
  s.mean_hue.assign(n, 0.f);
  s.hue_concentration.assign(n, 0.f);
  s.neighbours.assign(n, {});
  cv::Mat hsv;
  cv::cvtColor(rgb8, hsv, cv::COLOR_BGR2HSV_FULL);
  std::vector<cv::Vec3d> sum(n, cv::Vec3d(0, 0, 0)), sq(n, cv::Vec3d(0, 0, 0));
  std::vector<double> hc(n, 0.0), hs(n, 0.0);
  for (int y = 0; y < rgb8.rows; ++y)
    for (int x = 0; x < rgb8.cols; ++x) {
      const int k = sp.labels.at<int>(y, x);
      const cv::Vec3b c = rgb8.at<cv::Vec3b>(y, x), h = hsv.at<cv::Vec3b>(y, x);
      ++s.pixel_count[k];
      for (int ch = 0; ch < 3; ++ch) sum[k][ch] += c[ch], sq[k][ch] += double(c[ch]) * c[ch];
      const double angle = h[0] * (2.0 * M_PI / 256.0), sat = h[1] / 255.0;
      hc[k] += sat * std::cos(angle);
      hs[k] += sat * std::sin(angle);
      for (const cv::Point o : {cv::Point(1, 0), cv::Point(0, 1)}) {
        if (x + o.x >= rgb8.cols || y + o.y >= rgb8.rows) continue;
        const int m = sp.labels.at<int>(y + o.y, x + o.x);
        if (m != k) s.neighbours[k].push_back(m), s.neighbours[m].push_back(k);
      }
    }
  for (int k = 0; k < n; ++k) {
    auto& nb = s.neighbours[k];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    const double cnt = std::max(1, s.pixel_count[k]);
    double var = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double m = sum[k][ch] / cnt;
      s.mean_bgr[k][ch] = static_cast<float>(m);
      var += std::max(0.0, sq[k][ch] / cnt - m * m);
    }
    s.color_variance[k] = static_cast<float>(var / 3.0);
    double deg = std::atan2(hs[k], hc[k]) * 180.0 / M_PI;
    if (deg < 0) deg += 360.0;
    s.mean_hue[k] = static_cast<float>(deg);
    s.hue_concentration[k] = static_cast<float>(std::hypot(hc[k], hs[k]) / cnt);
  }
  return s;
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
  const auto want = referenceStats(sp, rgb);
  EXPECT_EQ(got.pixel_count, want.pixel_count);
  EXPECT_EQ(got.neighbours, want.neighbours);
  for (int k = 0; k < sp.count; ++k) {
    EXPECT_EQ(got.mean_bgr[k], want.mean_bgr[k]) << k;
    EXPECT_EQ(got.color_variance[k], want.color_variance[k]) << k;
    EXPECT_EQ(got.mean_hue[k], want.mean_hue[k]) << k;
    EXPECT_EQ(got.hue_concentration[k], want.hue_concentration[k]) << k;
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
