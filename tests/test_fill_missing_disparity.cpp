// Matcher v2's speckle removal (removeSpeckles), hole filling (fillMissingDisparity) and the
// occlusion case of the left-right check (occludedInOtherView), on hand-built maps. Core only (no
// image files); the effect on real data is guarded in test_confidence_real_data.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace {

const float kNan = std::numeric_limits<float>::quiet_NaN();

}  // namespace

TEST(MatchingV2Fill, HoleTakesMedianBorderFilledSkyStaysEmpty) {
  // Left half d = 10, right half d = 30 (a step at x = 20); a 3x3 hole inside the left half, the
  // outer 2-px border empty (descriptor border), and rows 0..3 of columns 30..39 are sky.
  const int w = 40, h = 16;
  cv::Mat d(h, w, CV_32FC1), c(h, w, CV_32FC1, cv::Scalar(0.8f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = x < 20 ? 10.f : 30.f;
  cv::Mat fillable(h, w, CV_8UC1, cv::Scalar(255));
  fillable(cv::Rect(30, 0, 10, 4)).setTo(0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool hole = x >= 8 && x < 11 && y >= 6 && y < 9;
      const bool border = x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
      if (hole || border || !fillable.at<std::uint8_t>(y, x)) {
        d.at<float>(y, x) = kNan;
        c.at<float>(y, x) = kNan;
      }
    }
  msstereo::fillMissingDisparity(d, c, fillable, cv::Mat(), 0.05f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float v = d.at<float>(y, x), k = c.at<float>(y, x);
      if (!fillable.at<std::uint8_t>(y, x)) {
        EXPECT_TRUE(std::isnan(v) && std::isnan(k)) << "sky must stay empty at " << x << "," << y;
        continue;
      }
      ASSERT_TRUE(std::isfinite(v)) << x << "," << y;
      ASSERT_TRUE(std::isfinite(k)) << "a filled pixel has a confidence, " << x << "," << y;
      const bool was_empty =
          (x >= 8 && x < 11 && y >= 6 && y < 9) || x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
      if (was_empty) {
        EXPECT_LE(k, 0.05f) << "a filled pixel ranks below every matched one";
        if (x < 18) {
          EXPECT_EQ(v, 10.f) << x << "," << y;
        } else if (x > 21) {
          EXPECT_EQ(v, 30.f) << x << "," << y;
        }
      } else {
        EXPECT_EQ(k, 0.8f) << "matched pixels keep their confidence";
      }
    }
  // The hole is surrounded by one surface: all 8 directions agree, the full fill confidence.
  EXPECT_FLOAT_EQ(c.at<float>(7, 9), 0.05f);
}

TEST(MatchingV2Fill, SpecklesRemovedThinPostKept) {
  // A slanted plane d = 10 + 0.1 x (steps 0.1 px: one region), a 3x3 island at d = 40 and a
  // 2-px-wide post of 30 rows at d = 25, max_size 20: the island goes, the post (60 px) stays.
  const int w = 40, h = 30;
  cv::Mat d(h, w, CV_32FC1), c(h, w, CV_32FC1, cv::Scalar(0.7f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = 10.f + 0.1f * x;
  d(cv::Rect(5, 5, 3, 3)).setTo(40.f);
  d(cv::Rect(30, 0, 2, h)).setTo(25.f);
  d.at<float>(20, 10) = kNan;  // an empty pixel is no region and splits nothing here
  c.at<float>(20, 10) = kNan;
  const cv::Mat before = d.clone();
  EXPECT_EQ(msstereo::removeSpeckles(d, c, 20, 1.f), 9);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool island = x >= 5 && x < 8 && y >= 5 && y < 8;
      if (island || (x == 10 && y == 20)) {
        EXPECT_TRUE(std::isnan(d.at<float>(y, x)) && std::isnan(c.at<float>(y, x)));
      } else {
        EXPECT_EQ(d.at<float>(y, x), before.at<float>(y, x)) << x << "," << y;
        EXPECT_EQ(c.at<float>(y, x), 0.7f);
      }
    }
  // max_size 0 removes nothing.
  cv::Mat d2 = before.clone(), c2(h, w, CV_32FC1, cv::Scalar(0.7f));
  EXPECT_EQ(msstereo::removeSpeckles(d2, c2, 0, 1.f), 0);
}

TEST(MatchingV2Fill, OccludedPixelsTakeTheFartherSide) {
  // Background d = 5 left of x = 12, a foreground d = 20 from x = 12 on, with a 2x3 hole at its
  // left edge (x 12..13, y 3..5). As a plain hole it takes the median of its 8 directions (3
  // see the background, 5 the foreground); marked occluded, the farther side.
  const int w = 30, h = 9;
  cv::Mat d(h, w, CV_32FC1), c(h, w, CV_32FC1, cv::Scalar(0.9f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = x < 12 ? 5.f : 20.f;
  const cv::Rect hole(12, 3, 2, 3);
  d(hole).setTo(kNan);
  c(hole).setTo(kNan);
  const cv::Mat fillable(h, w, CV_8UC1, cv::Scalar(255));
  cv::Mat occluded = cv::Mat::zeros(h, w, CV_8UC1);
  occluded(hole).setTo(255);
  cv::Mat d_plain = d.clone(), c_plain = c.clone();
  msstereo::fillMissingDisparity(d_plain, c_plain, fillable, cv::Mat(), 0.05f);
  msstereo::fillMissingDisparity(d, c, fillable, occluded, 0.05f);
  for (int x = 12; x < 14; ++x) {
    EXPECT_EQ(d.at<float>(4, x), 5.f) << "occluded pixel " << x << " takes the background";
    EXPECT_EQ(d_plain.at<float>(4, x), 20.f) << "a plain hole takes the median, x=" << x;
    EXPECT_FLOAT_EQ(c.at<float>(4, x), 0.05f * 3 / 8) << "3 of 8 directions agree";
  }
  EXPECT_EQ(d.at<float>(4, 11), 5.f) << "matched pixels are not touched";
  EXPECT_EQ(c.at<float>(4, 11), 0.9f);
}

TEST(MatchingV2Fill, OccludedInOtherViewOnlyWhereTheOtherViewSeesNearer) {
  // RGB left: reference x matches other-view x - d. Reference winners 4 everywhere, the other
  // view's 4 except 9 at xo = 10 (something nearer: reference x = 14) and 1 at xo = 14 (farther).
  msstereo::PixelWinners win;
  const int w = 24;
  win.disparity = cv::Mat(1, w, CV_16SC1, cv::Scalar(4));
  win.other_disparity = cv::Mat(1, w, CV_16SC1, cv::Scalar(4));
  win.margin = cv::Mat(1, w, CV_32FC1, cv::Scalar(1.f));
  win.other_disparity.at<short>(0, 10) = 9;
  win.other_disparity.at<short>(0, 14) = 1;
  win.disparity.at<short>(0, 20) = -1;  // no winner: not occluded
  const cv::Mat occ = msstereo::occludedInOtherView(win, true, 1);
  for (int x = 0; x < w; ++x) EXPECT_EQ(occ.at<std::uint8_t>(0, x), x == 14 ? 255 : 0) << "x=" << x;
  // RGB right: reference x matches x + d, so xo = 10 is reference pixel 6.
  const cv::Mat occ_r = msstereo::occludedInOtherView(win, false, 1);
  for (int x = 0; x < w; ++x)
    EXPECT_EQ(occ_r.at<std::uint8_t>(0, x), x == 6 ? 255 : 0) << "x=" << x;
}
