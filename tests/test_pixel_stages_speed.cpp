// The fast forms of matcher v2's per-pixel stages (pixelWinners, leftRightConsistent,
// occludedInOtherView, fuseDisparity, removeSpeckles, fillMissingDisparity, dropUnconfident) give
// the same result as the scalar loops they replaced (host/matching/pixel_stages_reference.cpp),
// every element bit for bit, on random inputs of odd sizes (around the vector widths, with ties
// and kMaxCost entries) and on a real pair.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "matching/pixel_stages_reference.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"
#include "test_real_cases.hpp"

namespace {

using msstereo::CostVolume;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// Every element of a and b equal as bytes (a float NaN equals only the same NaN).
void expectSameMat(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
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

void expectSameWinners(const msstereo::PixelWinners& a, const msstereo::PixelWinners& b,
                       const std::string& what) {
  expectSameMat(a.disparity, b.disparity, what + " disparity");
  expectSameMat(a.margin, b.margin, what + " margin");
  expectSameMat(a.other_disparity, b.other_disparity, what + " other_disparity");
}

// Costs from a few values (ties in both views), kMaxCost at share_max of the entries and along
// the invalid triangle a real volume has (d > x with RGB left, d > w - 1 - x with RGB right).
CostVolume tiedVolume(int w, int h, int nd, cv::RNG& rng, double share_max, int levels,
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

void expectWinnersEqual(const CostVolume& v, const std::string& what) {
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

TEST(SpeedPixelWinners, EqualsReferenceOnRandomVolumes) {
  cv::RNG rng(1313);
  const cv::Size sizes[] = {{1, 1},  {2, 3},  {15, 2}, {16, 3}, {17, 2}, {31, 3},
                            {32, 2}, {33, 3}, {47, 5}, {64, 2}, {97, 3}, {130, 2}};
  for (const cv::Size s : sizes)
    for (const int nd : {1, 2, 17, 101, 300})
      for (const int levels : {3, 40}) {
        const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height) + " nd " +
                                 std::to_string(nd) + " levels " + std::to_string(levels);
        // The invalid triangle of either view (the other view's costs are read along it).
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.1, levels, true), what);
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.1, levels, false), what);
        // Whole pixels of kMaxCost: no winner in either view.
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.95, levels, true),
                           what + " mostly kMaxCost");
      }
}

TEST(SpeedPixelWinners, EqualsReferenceOnAllEqualAndAllMaxCosts) {
  for (const std::uint8_t value :
       {std::uint8_t{0}, std::uint8_t{7}, std::uint8_t{254}, std::uint8_t{CostVolume::kMaxCost}}) {
    CostVolume v;
    v.width = 37, v.height = 3, v.disparities = 33;
    v.cost.assign(static_cast<std::size_t>(v.width) * v.height * v.disparities, value);
    expectWinnersEqual(v, "all " + std::to_string(value));
  }
}

// A piecewise-constant map (blocks of random size at a few levels, so neighbours step by exactly
// max_step at some borders), noise, NaN holes (single pixels and blocks), and a confidence.
void blockyDisparity(cv::Size s, cv::RNG& rng, cv::Mat& d, cv::Mat& c) {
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

cv::Mat randomMask(cv::Size s, cv::RNG& rng, double share_set) {
  cv::Mat m(s, CV_8UC1);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      m.at<std::uint8_t>(y, x) = rng.uniform(0.0, 1.0) < share_set ? 255 : 0;
  return m;
}

// removeSpeckles, fillMissingDisparity and dropUnconfident in the pipeline's order, fast and
// reference, on copies of the same maps.
void expectFillEqual(const cv::Mat& d0, const cv::Mat& c0, const cv::Mat& fillable,
                     const cv::Mat& background, int speckle, float step, const std::string& what) {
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

TEST(SpeedFillHoles, EqualsReferenceOnRandomMaps) {
  cv::RNG rng(99);
  const cv::Size sizes[] = {{1, 1},  {2, 3},  {3, 2},  {15, 4},  {16, 5},  {17, 3},
                            {31, 7}, {32, 6}, {33, 9}, {61, 37}, {128, 3}, {3, 70}};
  for (const cv::Size s : sizes) {
    cv::Mat d, c;
    blockyDisparity(s, rng, d, c);
    const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height);
    const cv::Mat all(s, CV_8UC1, cv::Scalar(255));
    const cv::Mat fillable = randomMask(s, rng, 0.9), background = randomMask(s, rng, 0.3);
    for (const int speckle : {0, 1, 4, 20, 100000}) {
      expectFillEqual(d, c, all, cv::Mat(), speckle, 1.f,
                      what + " speckle " + std::to_string(speckle));
      expectFillEqual(d, c, fillable, background, speckle, 0.5f,
                      what + " masks speckle " + std::to_string(speckle));
    }
  }
}

TEST(SpeedFillHoles, EqualsReferenceWithoutAnyDisparity) {
  const cv::Size s(23, 5);
  const cv::Mat d(s, CV_32FC1, cv::Scalar(kNaN)), c(s, CV_32FC1, cv::Scalar(kNaN));
  cv::RNG rng(3);
  expectFillEqual(d, c, randomMask(s, rng, 0.8), randomMask(s, rng, 0.5), 50, 1.f, "all NaN");
}

struct FuseInputs {
  msstereo::PixelWinners winners;
  cv::Mat consistent, invalid;
  msstereo::Superpixels sp;
  msstereo::SuperpixelDisparity fallback;
};

// Superpixels of random rectangles (some cut by a random scatter of labels), winners that lie on
// a plane per superpixel with outliers, a fallback shorter than the label count with NaN values.
FuseInputs randomFuseInputs(cv::Size s, cv::RNG& rng) {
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
void expectFuseEqual(const FuseInputs& in, const cv::Mat& invalid,
                     const msstereo::PixelMatchConfig& config, const std::string& what) {
  msstereo::FusedDisparity f =
      msstereo::fuseDisparity(in.winners, in.consistent, in.sp, in.fallback, invalid, config);
  msstereo::FusedDisparity r = msstereo::fuseDisparityReference(in.winners, in.consistent, in.sp,
                                                                in.fallback, invalid, config);
  expectSameMat(f.disparity, r.disparity, what + " disparity");
  expectSameMat(f.confidence, r.confidence, what + " confidence");
  expectSameMat(f.own, r.own, what + " own");
}

TEST(SpeedFusePlanes, EqualsReferenceOnRandomSuperpixels) {
  cv::RNG rng(2024);
  const cv::Size sizes[] = {{1, 1}, {2, 3}, {15, 4}, {16, 5}, {17, 3}, {33, 9}, {61, 37}, {97, 41}};
  for (const cv::Size s : sizes)
    for (int rep = 0; rep < 3; ++rep) {
      const FuseInputs in = randomFuseInputs(s, rng);
      const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height);
      msstereo::PixelMatchConfig config;
      expectFuseEqual(in, in.invalid, config, what);
      expectFuseEqual(in, cv::Mat(), config, what + " no invalid");
      config.plane_min_pixels = 3;
      config.uniqueness = 0.2;
      expectFuseEqual(in, in.invalid, config, what + " small planes");
      config.fill = "none";
      expectFuseEqual(in, in.invalid, config, what + " fill none");
    }
}

TEST(SpeedPixelStages, EqualsReferenceOnRealPair) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / "xspectral-middlebury/teddy";
  msstereo::test::RealCase real;
  if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
  cv::Mat rgb, nir, gray;
  cv::resize(real.rgb, rgb, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(real.nir, nir, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U, 1.0 / 257);
  if (nir.depth() != CV_8U) nir.convertTo(nir, CV_8U, 1.0 / 257);
  if (nir.channels() == 3) cv::cvtColor(nir, nir, cv::COLOR_BGR2GRAY);
  cv::cvtColor(rgb, gray, cv::COLOR_BGR2GRAY);
  const auto lp = msstereo::localPattern(4, 1.8), ap = msstereo::areaPattern(7, 3.5);
  const cv::Mat er = msstereo::laplaceEdges(gray), en = msstereo::laplaceEdges(nir);
  CostVolume v = msstereo::prematchCosts(
      msstereo::computeDescriptors(er, lp), msstereo::computeDescriptors(er, ap),
      msstereo::computeDescriptors(en, lp), msstereo::computeDescriptors(en, ap), 40, 0.4, true);
  msstereo::aggregateCosts(v, 2, v);
  expectWinnersEqual(v, "teddy");

  const msstereo::PixelWinners win = msstereo::pixelWinners(v, true);
  FuseInputs in;
  in.winners = win;
  in.consistent = msstereo::leftRightConsistent(win, true, 1);
  in.sp = msstereo::meanShiftSuperpixels(rgb, msstereo::SegmentationConfig{});
  cv::RNG rng(8);
  for (int k = 0; k < in.sp.count; ++k) {
    in.fallback.disparity.push_back(static_cast<float>(rng.uniform(0.0, 40.0)));
    in.fallback.confidence.push_back(static_cast<float>(rng.uniform(0.0, 1.0)));
  }
  cv::Mat invalid = cv::Mat::zeros(rgb.size(), CV_8UC1);
  invalid.colRange(0, 7).setTo(255);
  expectFuseEqual(in, invalid, msstereo::PixelMatchConfig{}, "teddy");

  // The fill chain on the fused map with the occluded pixels emptied, as in run_pipeline.cpp.
  msstereo::FusedDisparity fused =
      msstereo::fuseDisparity(in.winners, in.consistent, in.sp, in.fallback, invalid, {});
  cv::Mat occluded = msstereo::occludedInOtherView(win, true, 1);
  occluded.setTo(0, fused.own);
  fused.disparity.setTo(kNaN, occluded);
  fused.confidence.setTo(kNaN, occluded);
  cv::Mat fillable;
  cv::bitwise_not(invalid, fillable);
  expectFillEqual(fused.disparity, fused.confidence, fillable, occluded, 50, 1.f, "teddy");
}

}  // namespace
