// extendEdgeBand: the band at the NIR-facing edge takes the disparity of the row's first anchor (a
// reliable pixel whose match lies inside the NIR image and that starts a run of agreeing ones);
// reliable pixels, empty pixels, pixels that must stay empty and pixels beyond the band keep
// theirs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

struct Maps {
  cv::Mat d, c, fillable;
};

// 40 x 6, every pixel a guess (disparity 1, confidence 0.05), everything fillable.
Maps guesses() {
  Maps m{cv::Mat(6, 40, CV_32FC1, cv::Scalar(1)), cv::Mat(6, 40, CV_32FC1, cv::Scalar(0.05)),
         cv::Mat(6, 40, CV_8UC1, cv::Scalar(255))};
  return m;
}

void set(Maps& m, int y, int x, float d, float c) {
  m.d.at<float>(y, x) = d;
  m.c.at<float>(y, x) = c;
}

// n reliable pixels from x0 on (step +1) with disparity d.
void run(Maps& m, int y, int x0, int n, float d) {
  for (int x = x0; x < x0 + n; ++x) set(m, y, x, d, 0.9f);
}

}  // namespace

TEST(MatchingEdgeBand, RgbLeftTakesTheFirstAnchorInside) {
  Maps m = guesses();
  // Row 0: a run of 10 reliable pixels from x = 5 with d = 3 (match at x 2, inside): x 0..4
  // take 3.
  run(m, 0, 5, 10, 3.f);
  // Row 1: reliable at x = 2 with d = 5 (match outside: skipped, kept), then a run from x = 6
  // with d = 4.
  set(m, 1, 2, 5.f, 0.8f);
  run(m, 1, 6, 10, 4.f);
  m.d.at<float>(1, 0) = kNan;  // no disparity: stays empty
  m.c.at<float>(1, 0) = kNan;
  m.fillable.at<std::uint8_t>(1, 1) = 0;  // sky: stays as it is
  // Row 2: the first anchor is beyond the band (8 columns): only x 0..7 change.
  run(m, 2, 12, 10, 2.f);
  // Row 3: no reliable pixel: unchanged.
  // Row 4: a lone reliable pixel (x = 1, d = 0: inside, a chance match) is no anchor and keeps
  // its value; the run from x = 10 with d = 6 is the anchor.
  set(m, 4, 1, 0.f, 0.9f);
  run(m, 4, 10, 16, 6.f);
  msstereo::extendEdgeBand(m.d, m.c, m.fillable, true, 8, 0.5f, 0.05f);
  for (int x = 0; x < 5; ++x) EXPECT_EQ(m.d.at<float>(0, x), 3.f) << x;
  EXPECT_EQ(m.d.at<float>(0, 15), 1.f) << "right of the run";
  EXPECT_TRUE(std::isnan(m.d.at<float>(1, 0)));
  EXPECT_EQ(m.d.at<float>(1, 1), 1.f) << "not fillable";
  EXPECT_EQ(m.d.at<float>(1, 2), 5.f) << "a reliable pixel keeps its own value";
  EXPECT_EQ(m.c.at<float>(1, 2), 0.8f);
  for (int x : {3, 4, 5}) EXPECT_EQ(m.d.at<float>(1, x), 4.f) << x;
  for (int x = 0; x < 8; ++x) EXPECT_EQ(m.d.at<float>(2, x), 2.f) << x;
  for (int x = 8; x < 12; ++x) EXPECT_EQ(m.d.at<float>(2, x), 1.f) << "beyond the band " << x;
  for (int x = 0; x < 40; ++x) EXPECT_EQ(m.d.at<float>(3, x), 1.f) << x;
  EXPECT_EQ(m.d.at<float>(4, 1), 0.f) << "a lone reliable pixel keeps its own value";
  for (int x : {0, 2, 3, 7}) EXPECT_EQ(m.d.at<float>(4, x), 6.f) << "from the run, " << x;
  // A replaced pixel is a guess.
  EXPECT_EQ(m.c.at<float>(0, 0), 0.05f);
}

TEST(MatchingEdgeBand, ReliablePixelsThatDisagreeOrAreTooFewAreNoAnchor) {
  Maps m = guesses();
  // Row 0: 16 reliable pixels, alternately d = 3 and d = 9: half agree, fewer than 80 %.
  for (int x = 4; x < 20; ++x) set(m, 0, x, x % 2 ? 9.f : 3.f, 0.9f);
  // Row 1: 7 agreeing reliable pixels, fewer than the 8 a run needs.
  run(m, 1, 4, 7, 3.f);
  // Row 2: 8 agreeing reliable pixels among 16: an anchor at x = 4.
  for (int x = 4; x < 20; x += 2) set(m, 2, x, 3.f, 0.9f);
  const cv::Mat before = m.d.clone();
  msstereo::extendEdgeBand(m.d, m.c, m.fillable, true, 8, 0.5f, 0.05f);
  for (int y : {0, 1})
    for (int x = 0; x < 40; ++x)
      EXPECT_EQ(m.d.at<float>(y, x), before.at<float>(y, x)) << y << " " << x;
  for (int x = 0; x < 4; ++x) EXPECT_EQ(m.d.at<float>(2, x), 3.f) << x;
}

TEST(MatchingEdgeBand, RgbRightMirrorsAtTheRightEdge) {
  Maps m = guesses();
  run(m, 0, 25, 10, 3.f);  // x 25..34; x = 34 matches at 37, inside the 40 columns: x 35..39 take 3
  // Row 1: reliable with d = 5 at x 37..39 only: their matches lie outside, so x 35, 36 stay.
  run(m, 1, 37, 3, 5.f);
  msstereo::extendEdgeBand(m.d, m.c, cv::Mat(), false, 8, 0.5f, 0.05f);
  for (int x = 35; x < 40; ++x) EXPECT_EQ(m.d.at<float>(0, x), 3.f) << x;
  EXPECT_EQ(m.d.at<float>(0, 24), 1.f);
  for (int x = 35; x < 37; ++x) EXPECT_EQ(m.d.at<float>(1, x), 1.f) << x;
}

TEST(MatchingEdgeBand, ZeroBandChangesNothing) {
  Maps m = guesses();
  run(m, 0, 5, 10, 3.f);
  const cv::Mat before = m.d.clone();
  msstereo::extendEdgeBand(m.d, m.c, m.fillable, true, 0, 0.5f, 0.05f);
  EXPECT_EQ(cv::countNonZero(m.d != before), 0);
}
