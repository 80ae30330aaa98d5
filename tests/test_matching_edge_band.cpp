// extendEdgeBand: the band at the NIR-facing edge takes the disparity of the row's first reliable
// pixel whose match lies inside the NIR image; reliable pixels, empty pixels, pixels that must
// stay empty and pixels beyond the band keep theirs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

struct Maps {
  cv::Mat d, c, fillable;
};

// 20 x 4, every pixel a guess (disparity 1, confidence 0.05), everything fillable.
Maps guesses() {
  Maps m{cv::Mat(4, 20, CV_32FC1, cv::Scalar(1)), cv::Mat(4, 20, CV_32FC1, cv::Scalar(0.05)),
         cv::Mat(4, 20, CV_8UC1, cv::Scalar(255))};
  return m;
}

void set(Maps& m, int y, int x, float d, float c) {
  m.d.at<float>(y, x) = d;
  m.c.at<float>(y, x) = c;
}

}  // namespace

TEST(MatchingEdgeBand, RgbLeftTakesTheFirstReliableMatchInside) {
  Maps m = guesses();
  // Row 0: reliable at x = 5 with d = 3 (match at x 2, inside): x 0..4 take 3.
  set(m, 0, 5, 3.f, 0.9f);
  // Row 1: reliable at x = 2 with d = 5 (match outside: skipped, kept), then x = 6 with d = 4.
  set(m, 1, 2, 5.f, 0.8f);
  set(m, 1, 6, 4.f, 0.7f);
  m.d.at<float>(1, 0) = kNan;  // no disparity: stays empty
  m.c.at<float>(1, 0) = kNan;
  m.fillable.at<std::uint8_t>(1, 1) = 0;  // sky: stays as it is
  // Row 2: the first reliable pixel is beyond the band (8 columns): only x 0..7 change.
  set(m, 2, 12, 2.f, 0.6f);
  // Row 3: no reliable pixel: unchanged.
  msstereo::extendEdgeBand(m.d, m.c, m.fillable, true, 8, 0.5f, 0.05f);
  for (int x = 0; x < 5; ++x) EXPECT_EQ(m.d.at<float>(0, x), 3.f) << x;
  EXPECT_EQ(m.d.at<float>(0, 5), 3.f);
  EXPECT_EQ(m.d.at<float>(0, 6), 1.f) << "right of the first reliable pixel";
  EXPECT_TRUE(std::isnan(m.d.at<float>(1, 0)));
  EXPECT_EQ(m.d.at<float>(1, 1), 1.f) << "not fillable";
  EXPECT_EQ(m.d.at<float>(1, 2), 5.f) << "a reliable pixel keeps its own value";
  EXPECT_EQ(m.c.at<float>(1, 2), 0.8f);
  for (int x : {3, 4, 5}) EXPECT_EQ(m.d.at<float>(1, x), 4.f) << x;
  for (int x = 0; x < 8; ++x) EXPECT_EQ(m.d.at<float>(2, x), 2.f) << x;
  for (int x = 8; x < 12; ++x) EXPECT_EQ(m.d.at<float>(2, x), 1.f) << "beyond the band " << x;
  for (int x = 0; x < 20; ++x) EXPECT_EQ(m.d.at<float>(3, x), 1.f) << x;
  // A replaced pixel is a guess.
  EXPECT_EQ(m.c.at<float>(0, 0), 0.05f);
}

TEST(MatchingEdgeBand, RgbRightMirrorsAtTheRightEdge) {
  Maps m = guesses();
  set(m, 0, 14, 3.f, 0.9f);  // match at 17, inside the 20 columns: x 15..19 take 3
  set(m, 1, 17, 5.f, 0.9f);  // match at 22: outside, so x 18, 19 stay
  msstereo::extendEdgeBand(m.d, m.c, cv::Mat(), false, 8, 0.5f, 0.05f);
  for (int x = 15; x < 20; ++x) EXPECT_EQ(m.d.at<float>(0, x), 3.f) << x;
  EXPECT_EQ(m.d.at<float>(0, 13), 1.f);
  for (int x = 18; x < 20; ++x) EXPECT_EQ(m.d.at<float>(1, x), 1.f) << x;
}

TEST(MatchingEdgeBand, ZeroBandChangesNothing) {
  Maps m = guesses();
  set(m, 0, 5, 3.f, 0.9f);
  const cv::Mat before = m.d.clone();
  msstereo::extendEdgeBand(m.d, m.c, m.fillable, true, 0, 0.5f, 0.05f);
  EXPECT_EQ(cv::countNonZero(m.d != before), 0);
}
