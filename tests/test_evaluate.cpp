// Unit tests of the Middlebury-style disparity scores.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>

#include "msstereo/evaluate.hpp"

using msstereo::DisparityScores;
using msstereo::scoreDisparity;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// 4 wide, 3 high. Ground truth: two unknown pixels (NaN, inf) in row 1.
cv::Mat groundTruth() {
  return (cv::Mat_<float>(3, 4) << 10, 10, 10, 10,  //
          20, kNaN, 20, kInf,                       //
          5, 5, 5, 5);
}

// Errors: row 0: 0.2, 0.7, 1.5, missing; row 1: 3, (unknown GT), missing, (unknown GT);
// row 2: 5, 0, 0.6, 2.5.
cv::Mat estimate() {
  return (cv::Mat_<float>(3, 4) << 10.2f, 10.7f, 11.5f, kNaN,  //
          23, 7, kNaN, 20,                                     //
          10, 5, 4.4f, 7.5f);
}

}  // namespace

TEST(EvaluateScores, HandComputed4x3) {
  const DisparityScores s = scoreDisparity(estimate(), groundTruth());
  EXPECT_EQ(s.known, 10);
  EXPECT_EQ(s.estimated, 8);
  // > 0.5: 0.7, 1.5, 3, 5, 0.6, 2.5 + 2 missing = 8 of 10.
  EXPECT_NEAR(s.bad05, 80.0, 1e-9);
  // > 1: 1.5, 3, 5, 2.5 + 2 missing = 6.
  EXPECT_NEAR(s.bad1, 60.0, 1e-9);
  // > 2: 3, 5, 2.5 + 2 = 5.
  EXPECT_NEAR(s.bad2, 50.0, 1e-9);
  // > 4: 5 + 2 = 3.
  EXPECT_NEAR(s.bad4, 30.0, 1e-9);
  // Mean and RMS over the 8 estimated pixels only.
  EXPECT_NEAR(s.mean_error, 13.5 / 8.0, 1e-5);
  EXPECT_NEAR(s.rms_error, std::sqrt(43.39 / 8.0), 1e-5);
  EXPECT_NEAR(s.density, 80.0, 1e-9);
}

TEST(EvaluateScores, MaskRestrictsThePixels) {
  cv::Mat mask = cv::Mat::zeros(3, 4, CV_8UC1);
  mask.rowRange(0, 2).setTo(1);  // any non-zero value counts; row 2 is left out
  const DisparityScores s = scoreDisparity(estimate(), groundTruth(), mask);
  EXPECT_EQ(s.known, 6);
  EXPECT_EQ(s.estimated, 4);
  // Errors 0.2, 0.7, 1.5, 3 and 2 missing.
  EXPECT_NEAR(s.bad05, 500.0 / 6.0, 1e-9);
  EXPECT_NEAR(s.bad1, 400.0 / 6.0, 1e-9);
  EXPECT_NEAR(s.bad2, 300.0 / 6.0, 1e-9);
  EXPECT_NEAR(s.bad4, 200.0 / 6.0, 1e-9);
  EXPECT_NEAR(s.mean_error, 5.4 / 4.0, 1e-5);
  EXPECT_NEAR(s.rms_error, std::sqrt(11.78 / 4.0), 1e-5);
  EXPECT_NEAR(s.density, 400.0 / 6.0, 1e-9);
}

TEST(EvaluateScores, ThresholdsAreStrict) {
  // Errors of exactly 0.5, 1, 2 and 4 are not bad at their own threshold.
  const cv::Mat gt = (cv::Mat_<float>(1, 4) << 10, 10, 10, 10);
  const cv::Mat est = (cv::Mat_<float>(1, 4) << 10.5f, 11, 12, 14);
  const DisparityScores s = scoreDisparity(est, gt);
  EXPECT_NEAR(s.bad05, 75.0, 1e-9);  // 1, 2, 4
  EXPECT_NEAR(s.bad1, 50.0, 1e-9);   // 2, 4
  EXPECT_NEAR(s.bad2, 25.0, 1e-9);   // 4
  EXPECT_NEAR(s.bad4, 0.0, 1e-9);
  EXPECT_NEAR(s.mean_error, 7.5 / 4.0, 1e-6);
  EXPECT_NEAR(s.density, 100.0, 1e-9);
}

TEST(EvaluateScores, InfiniteEstimateCountsAsMissing) {
  const cv::Mat gt = (cv::Mat_<float>(1, 2) << 3, 3);
  const cv::Mat est = (cv::Mat_<float>(1, 2) << kInf, 3);
  const DisparityScores s = scoreDisparity(est, gt);
  EXPECT_EQ(s.known, 2);
  EXPECT_EQ(s.estimated, 1);
  EXPECT_NEAR(s.bad4, 50.0, 1e-9);
  EXPECT_NEAR(s.mean_error, 0.0, 1e-12);
  EXPECT_NEAR(s.density, 50.0, 1e-9);
}

TEST(EvaluateScores, NothingKnownGivesZeros) {
  const cv::Mat gt(2, 2, CV_32FC1, cv::Scalar(kNaN));
  const cv::Mat est(2, 2, CV_32FC1, cv::Scalar(1.0));
  const DisparityScores s = scoreDisparity(est, gt);
  EXPECT_EQ(s.known, 0);
  EXPECT_EQ(s.estimated, 0);
  EXPECT_EQ(s.bad05, 0.0);
  EXPECT_EQ(s.bad4, 0.0);
  EXPECT_EQ(s.mean_error, 0.0);
  EXPECT_EQ(s.rms_error, 0.0);
  EXPECT_EQ(s.density, 0.0);

  // Known pixels but no estimate: everything bad, no error statistics.
  const cv::Mat gt2(2, 2, CV_32FC1, cv::Scalar(4.0));
  const cv::Mat none(2, 2, CV_32FC1, cv::Scalar(kNaN));
  const DisparityScores m = scoreDisparity(none, gt2);
  EXPECT_EQ(m.known, 4);
  EXPECT_EQ(m.estimated, 0);
  EXPECT_NEAR(m.bad05, 100.0, 1e-9);
  EXPECT_NEAR(m.bad4, 100.0, 1e-9);
  EXPECT_EQ(m.mean_error, 0.0);
  EXPECT_EQ(m.density, 0.0);
}

TEST(EvaluateScores, RejectsMismatchedInputs) {
  const cv::Mat a(2, 3, CV_32FC1, cv::Scalar(1.0)), b(3, 2, CV_32FC1, cv::Scalar(1.0));
  EXPECT_ANY_THROW(scoreDisparity(a, b));
  EXPECT_ANY_THROW(scoreDisparity(a, a, cv::Mat(3, 2, CV_8UC1, cv::Scalar(1))));
  EXPECT_ANY_THROW(scoreDisparity(a, cv::Mat(2, 3, CV_64FC1, cv::Scalar(1.0))));
}
