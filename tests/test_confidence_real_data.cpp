// Matcher v2 on real data: the confidence ranks pixels honestly, thin posts are kept, and the
// sparsification curve of eval. Needs image files, so it is not in the core tests of
// tools/cross_test.sh (test_matching_v2.cpp has the core ones).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "msstereo/evaluate.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "test_cost_volumes.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;
// ---- Real data: the confidence ranks pixels honestly ------------------------------------------

namespace {

const fs::path kData = MSSTEREO_DATA_DIR;

struct HalfRates {
  double top = 0, bottom = 0;
};

// bad-2 (missing = bad) of the more confident half and of the other half of the known pixels.
HalfRates halves(const msstereo::PipelineResult& r, const cv::Mat& gt, const cv::Mat& mask) {
  std::vector<std::pair<float, bool>> px;  // (confidence, bad)
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) {
      const float g = gt.at<float>(y, x);
      if (!std::isfinite(g) || (!mask.empty() && !mask.at<std::uint8_t>(y, x))) continue;
      const float d = r.disparity.at<float>(y, x), c = r.confidence.at<float>(y, x);
      const bool has = std::isfinite(d);
      px.emplace_back(has ? c : -1.f, !has || std::fabs(d - g) > 2.f);
    }
  std::stable_sort(px.begin(), px.end(), [](auto& a, auto& b) { return a.first > b.first; });
  HalfRates h;
  const std::size_t half = px.size() / 2;
  for (std::size_t i = 0; i < px.size(); ++i) (i < half ? h.top : h.bottom) += px[i].second;
  h.top /= std::max<std::size_t>(1, half);
  h.bottom /= std::max<std::size_t>(1, px.size() - half);
  return h;
}

}  // namespace

TEST(MatchingV2Confidence, MoreConfidentHalfHasClearlyFewerBadPixels) {
  for (const char* name : {"xspectral-middlebury/teddy", "xspectral-warped/epfl-0044"}) {
    const fs::path dir = kData / name;
    msstereo::test::RealCase real;
    if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
    const cv::Mat &rgb = real.rgb, &nir = real.nir, &gt = real.gt, &mask = real.nonocc;
    msstereo::Config config;
    config.max_disparity = 64;
    const msstereo::PipelineResult r = msstereo::runPipeline(rgb, nir, config, true);
    ASSERT_EQ(r.confidence.type(), CV_32FC1);
    for (int y = 0; y < r.disparity.rows; ++y)
      for (int x = 0; x < r.disparity.cols; ++x) {
        const float d = r.disparity.at<float>(y, x), c = r.confidence.at<float>(y, x);
        ASSERT_EQ(std::isnan(d), std::isnan(c)) << "confidence NaN exactly where no disparity";
        if (!std::isnan(c)) ASSERT_TRUE(c >= 0.f && c <= 1.f);
      }
    const HalfRates h = halves(r, gt, mask);
    EXPECT_LT(h.top, 0.5 * h.bottom)
        << name << ": bad-2 of the confident half " << h.top << " vs the other half " << h.bottom;
  }
}

TEST(MatchingV2Confidence, ThinPostKeptOnRealNir) {
  // xspectral-warped/epfl-0044: real RGB against real NIR, a 3-7 px post. Before matcher v2 the
  // superpixel value kept 8.6 % of the post within 2 px; measured with v2: 65.9 %, non-occluded
  // bad-2 49.0 %. Floors with a margin for other machines' threading.
  const fs::path dir = kData / "xspectral-warped/epfl-0044";
  if (!fs::exists(dir / "thin_mask.png")) GTEST_SKIP() << "data missing: " << dir;
  const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
  const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = msstereo::readDisparityMap((dir / "gt.pfm").string(), {}, "gt");
  const cv::Mat thin = cv::imread((dir / "thin_mask.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat nonocc = cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
  msstereo::Config config;
  config.max_disparity = 64;
  const msstereo::PipelineResult r = msstereo::runPipeline(rgb, nir, config, true);
  const double thin_hit = 100.0 - msstereo::scoreDisparity(r.disparity, gt, thin).bad2;
  EXPECT_GE(thin_hit, 50.0);
  EXPECT_LE(msstereo::scoreDisparity(r.disparity, gt, nonocc).bad2, 53.0);
  // The same pair with --min-confidence 0.5: only confident values remain, and fewer of them.
  config.pixel.min_confidence = 0.5;
  const msstereo::PipelineResult s = msstereo::runPipeline(rgb, nir, config, true);
  long kept = 0, before = 0;
  for (int y = 0; y < s.disparity.rows; ++y)
    for (int x = 0; x < s.disparity.cols; ++x) {
      before += std::isfinite(r.disparity.at<float>(y, x));
      if (!std::isfinite(s.disparity.at<float>(y, x))) continue;
      ++kept;
      ASSERT_GE(s.confidence.at<float>(y, x), 0.5f);
    }
  EXPECT_GT(kept, 0);
  EXPECT_LT(kept, before);
}

TEST(MatchingV2Eval, SparsificationCurveRanksByConfidence) {
  // 10 known pixels, confidence 1.0, 0.9, ..., 0.1; the three least confident are wrong (one by
  // a missing estimate), plus one unknown pixel that must not count.
  cv::Mat est(1, 11, CV_32FC1, cv::Scalar(5.f)), gt(1, 11, CV_32FC1, cv::Scalar(5.f)),
      conf(1, 11, CV_32FC1);
  for (int i = 0; i < 10; ++i) conf.at<float>(0, i) = 1.f - 0.1f * i;
  est.at<float>(0, 7) = 9.f;
  est.at<float>(0, 8) = 2.5f;
  est.at<float>(0, 9) = std::numeric_limits<float>::quiet_NaN();
  conf.at<float>(0, 9) = std::numeric_limits<float>::quiet_NaN();
  gt.at<float>(0, 10) = std::numeric_limits<float>::quiet_NaN();
  conf.at<float>(0, 10) = 1.f;
  const auto curve = msstereo::sparsificationCurve(est, gt, conf);
  ASSERT_EQ(curve.size(), 10u);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(curve[k].bad2, 0.0) << curve[k].percent;
  EXPECT_NEAR(curve[7].bad2, 100.0 / 8, 1e-9);
  EXPECT_NEAR(curve[8].bad2, 200.0 / 9, 1e-9);
  EXPECT_NEAR(curve[9].bad2, 30.0, 1e-9);
  EXPECT_EQ(curve[9].pixels, 10);
  EXPECT_NEAR(curve[9].bad2, msstereo::scoreDisparity(est, gt).bad2, 1e-9);
}
