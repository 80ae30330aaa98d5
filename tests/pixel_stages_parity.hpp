// Parity helpers of the fast per-pixel stages against their scalar references
// (host/matching/pixel_stages_reference.cpp): random inputs with ties, and comparisons of every
// output element as bytes. Core only, so that the aarch64 cross test runs them too.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "matching/pixel_stages_reference.hpp"
#include "msstereo/matching.hpp"

namespace msstereo::test {

using msstereo::CostVolume;
inline const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Every element of a and b equal as bytes (a float NaN equals only the same NaN).
inline void expectSameMat(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  const std::size_t es = a.elemSize();
  int differing = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      if (std::memcmp(a.ptr(y) + x * es, b.ptr(y) + x * es, es) != 0 && ++differing <= 3)
        ADD_FAILURE() << what << ": first differences at (" << x << ", " << y << ")";
  EXPECT_EQ(differing, 0) << what;
}

inline void expectSameWinners(const msstereo::PixelWinners& a, const msstereo::PixelWinners& b,
                              const std::string& what) {
  expectSameMat(a.disparity, b.disparity, what + " disparity");
  expectSameMat(a.margin, b.margin, what + " margin");
  expectSameMat(a.other_disparity, b.other_disparity, what + " other_disparity");
}

// Costs from a few values (ties in both views), kMaxCost at share_max of the entries and along
// the invalid triangle a real volume has (d > x with RGB left, d > w - 1 - x with RGB right).
inline CostVolume tiedVolume(int w, int h, int nd, cv::RNG& rng, double share_max, int levels,
                             bool rgb_is_left) {
  CostVolume v;
  v.width = w, v.height = h, v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < nd; ++d) {
        const bool outside = rgb_is_left ? d > x : d > w - 1 - x;
        v.at(x, y)[d] = outside || rng.uniform(0.0, 1.0) < share_max
                            ? std::uint8_t{CostVolume::kMaxCost}
                            : static_cast<std::uint8_t>(rng.uniform(0, levels) * (254 / levels));
      }
  return v;
}

inline void expectWinnersEqual(const CostVolume& v, const std::string& what) {
  for (const bool left : {true, false}) {
    const std::string w = what + (left ? " left" : " right");
    const msstereo::PixelWinners fast = msstereo::pixelWinners(v, left);
    const msstereo::PixelWinners ref = msstereo::pixelWinnersReference(v, left);
    expectSameWinners(fast, ref, w);
    for (const int tol : {-2, 0, 1, 3}) {
      expectSameMat(msstereo::leftRightConsistent(ref, left, tol),
                    msstereo::leftRightConsistentReference(ref, left, tol), w + " consistent");
      expectSameMat(msstereo::occludedInOtherView(ref, left, tol),
                    msstereo::occludedInOtherViewReference(ref, left, tol), w + " occluded");
    }
  }
}

// A piecewise-constant map (blocks of random size at a few levels, so neighbours step by exactly
// max_step at some borders), noise, NaN holes (single pixels and blocks), and a confidence.
inline void blockyDisparity(cv::Size s, cv::RNG& rng, cv::Mat& d, cv::Mat& c) {
  d.create(s, CV_32FC1);
  c.create(s, CV_32FC1);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const int bx = x / (3 + (y / 5) % 4), by = y / (2 + x % 3);
      float v = static_cast<float>((bx * 7 + by * 3) % 5);
      if (rng.uniform(0.0, 1.0) < 0.2) v += static_cast<float>(rng.uniform(-1.5, 1.5));
      if (rng.uniform(0.0, 1.0) < 0.05) v += 20.f;
      d.at<float>(y, x) = v;
      c.at<float>(y, x) = static_cast<float>(rng.uniform(0.0, 1.0));
    }
  for (int i = 0; i < s.area() / 6; ++i)
    d.at<float>(rng.uniform(0, s.height), rng.uniform(0, s.width)) = kNaN;
  for (int i = 0; i < 3; ++i) {
    const int x0 = rng.uniform(0, s.width), y0 = rng.uniform(0, s.height);
    d(cv::Rect(x0, y0, 1, 1) |
      cv::Rect(x0, y0, std::min(9, s.width - x0), std::min(4, s.height - y0)))
        .setTo(kNaN);
  }
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      if (std::isnan(d.at<float>(y, x))) c.at<float>(y, x) = kNaN;
      if (rng.uniform(0.0, 1.0) < 0.03) c.at<float>(y, x) = kNaN;  // subpixel without confidence
    }
}

inline cv::Mat randomMask(cv::Size s, cv::RNG& rng, double share_set) {
  cv::Mat m(s, CV_8UC1);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      m.at<std::uint8_t>(y, x) = rng.uniform(0.0, 1.0) < share_set ? 255 : 0;
  return m;
}

// removeSpeckles, fillMissingDisparity and dropUnconfident in the pipeline's order, fast and
// reference, on copies of the same maps.
inline void expectFillEqual(const cv::Mat& d0, const cv::Mat& c0, const cv::Mat& fillable,
                            const cv::Mat& background, int speckle, float step,
                            const std::string& what) {
  cv::Mat df = d0.clone(), cf = c0.clone(), dr = d0.clone(), cr = c0.clone();
  EXPECT_EQ(msstereo::removeSpeckles(df, cf, speckle, step),
            msstereo::removeSpecklesReference(dr, cr, speckle, step))
      << what;
  expectSameMat(df, dr, what + " speckles disparity");
  expectSameMat(cf, cr, what + " speckles confidence");
  msstereo::fillMissingDisparity(df, cf, fillable, background, 0.05f);
  msstereo::fillMissingDisparityReference(dr, cr, fillable, background, 0.05f);
  expectSameMat(df, dr, what + " fill disparity");
  expectSameMat(cf, cr, what + " fill confidence");
  for (const float min_confidence : {0.f, 0.03f, 0.5f}) {
    cv::Mat a = df.clone(), b = cf.clone(), ar = dr.clone(), br = cr.clone();
    msstereo::dropUnconfident(a, b, min_confidence);
    msstereo::dropUnconfidentReference(ar, br, min_confidence);
    expectSameMat(a, ar, what + " dropUnconfident disparity");
    expectSameMat(b, br, what + " dropUnconfident confidence");
  }
}

struct FuseInputs {
  msstereo::PixelWinners winners;
  cv::Mat consistent, invalid;
  msstereo::Superpixels sp;
  msstereo::SuperpixelDisparity fallback;
};

// Superpixels of random rectangles (some cut by a random scatter of labels), winners that lie on
// a plane per superpixel with outliers, a fallback shorter than the label count with NaN values.
inline FuseInputs randomFuseInputs(cv::Size s, cv::RNG& rng) {
  FuseInputs in;
  const int bw = rng.uniform(2, 12), bh = rng.uniform(2, 9);
  const int cols = (s.width + bw - 1) / bw, rows = (s.height + bh - 1) / bh;
  in.sp.count = cols * rows + 2;
  in.sp.labels.create(s, CV_32SC1);
  in.winners.disparity.create(s, CV_16SC1);
  in.winners.margin.create(s, CV_32FC1);
  in.winners.other_disparity.create(s, CV_16SC1);
  std::vector<double> a(in.sp.count), b(in.sp.count), c(in.sp.count);
  for (int k = 0; k < in.sp.count; ++k)
    a[k] = rng.uniform(-0.3, 0.3), b[k] = rng.uniform(-0.3, 0.3), c[k] = rng.uniform(0.0, 40.0);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      int k = (y / bh) * cols + x / bw;
      if (rng.uniform(0.0, 1.0) < 0.05) k = rng.uniform(0, in.sp.count);
      in.sp.labels.at<int>(y, x) = k;
      double v = a[k] * x + b[k] * y + c[k];
      if (rng.uniform(0.0, 1.0) < 0.2) v = rng.uniform(0.0, 60.0);
      in.winners.disparity.at<short>(y, x) =
          rng.uniform(0.0, 1.0) < 0.05 ? short(-1) : static_cast<short>(std::max(0.0, v));
      in.winners.margin.at<float>(y, x) =
          rng.uniform(0.0, 1.0) < 0.1 ? 0.05f : static_cast<float>(rng.uniform(0.0, 0.6));
      in.winners.other_disparity.at<short>(y, x) = static_cast<short>(rng.uniform(-1, 60));
    }
  in.consistent = randomMask(s, rng, 0.7);
  in.invalid = randomMask(s, rng, 0.1);
  for (int k = 0; k + 1 < in.sp.count; ++k) {
    in.fallback.disparity.push_back(rng.uniform(0.0, 1.0) < 0.2 ? kNaN
                                                                : float(rng.uniform(0.0, 40.0)));
    in.fallback.confidence.push_back(static_cast<float>(rng.uniform(-0.5, 1.5)));
  }
  return in;
}

// fuseDisparity, then the pipeline's occlusion step (run_pipeline.cpp), fast and reference.
inline void expectFuseEqual(const FuseInputs& in, const cv::Mat& invalid,
                            const msstereo::PixelMatchConfig& config, const std::string& what) {
  msstereo::FusedDisparity f =
      msstereo::fuseDisparity(in.winners, in.consistent, in.sp, in.fallback, invalid, config);
  msstereo::FusedDisparity r = msstereo::fuseDisparityReference(in.winners, in.consistent, in.sp,
                                                                in.fallback, invalid, config);
  expectSameMat(f.disparity, r.disparity, what + " disparity");
  expectSameMat(f.confidence, r.confidence, what + " confidence");
  expectSameMat(f.own, r.own, what + " own");
}

}  // namespace msstereo::test
