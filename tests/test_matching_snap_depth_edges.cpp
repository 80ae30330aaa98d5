// snapDepthEdges: a depth step that a nearer surface has pushed past its outline moves back onto
// the outline's colour edge; thin objects, steps already on an edge, faint edges and pixels that
// look like the near surface stay as they are.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "msstereo/matching.hpp"

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kGuess = 0.025f;
constexpr int kRadius = 12;

const cv::Vec3b kPost(200, 200, 190), kGrass(40, 150, 60);

struct Row {
  cv::Mat d, c, bgr;
};

// One row of `width` pixels: grass at disparity 10 everywhere, confidence 1.
Row grass(int width) {
  return {cv::Mat(1, width, CV_32FC1, cv::Scalar(10)), cv::Mat(1, width, CV_32FC1, cv::Scalar(1)),
          cv::Mat(1, width, CV_8UC3, cv::Scalar(kGrass))};
}

// Pixels [x0, x1) show the post; pixels [d0, d1) have the post's disparity 30.
void post(Row& r, int x0, int x1, int d0, int d1) {
  for (int x = x0; x < x1; ++x) r.bgr.at<cv::Vec3b>(0, x) = kPost;
  for (int x = d0; x < d1; ++x) r.d.at<float>(0, x) = 30.f;
}

int snap(Row& r) {
  return msstereo::snapDepthEdges(r.d, r.c, r.bgr, kRadius, kGuess);
}

}  // namespace

TEST(SnapDepthEdges, FattenedPixelsTakeTheFarSideOnBothSides) {
  // A post of 20 px whose depth spilled 5 px to its right and 3 px to its left.
  Row r = grass(80);
  post(r, 30, 50, 27, 55);
  EXPECT_EQ(snap(r), 8);
  for (int x = 0; x < 80; ++x) {
    const bool on_post = x >= 30 && x < 50, moved = (x >= 27 && x < 30) || (x >= 50 && x < 55);
    EXPECT_FLOAT_EQ(r.d.at<float>(0, x), on_post ? 30.f : 10.f) << x;
    EXPECT_FLOAT_EQ(r.c.at<float>(0, x), moved ? kGuess : 1.f) << x;
  }
}

TEST(SnapDepthEdges, TheFarSideIsTheFirstPixelBeyondTheStep) {
  // A slanted background: the moved pixels take the value right beside the step.
  Row r = grass(80);
  for (int x = 0; x < 80; ++x) r.d.at<float>(0, x) = 10.f + 0.25f * x;
  post(r, 30, 50, 30, 54);
  EXPECT_EQ(snap(r), 4);
  for (int x = 50; x < 54; ++x) EXPECT_FLOAT_EQ(r.d.at<float>(0, x), 10.f + 0.25f * 54) << x;
  EXPECT_FLOAT_EQ(r.d.at<float>(0, 54), 10.f + 0.25f * 54);
}

TEST(SnapDepthEdges, ThinObjectsKeepTheirWidth) {
  // A 6 px post matched 10 px wide: the run of its depth is shorter than radius beyond the
  // edge, so nothing moves (a rod stays as wide as matched rather than being cut).
  Row r = grass(80);
  post(r, 30, 36, 28, 38);
  const cv::Mat before = r.d.clone();
  EXPECT_EQ(snap(r), 0);
  EXPECT_EQ(cv::norm(r.d, before, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(r.c != 1.f), 0);
}

TEST(SnapDepthEdges, StepsOnTheOutlineEdgesBeyondTheRadiusAndFaintEdgesStay) {
  Row on = grass(80);
  post(on, 30, 50, 30, 50);
  EXPECT_EQ(snap(on), 0);

  // The outline 13 px from the step, one more than the radius.
  Row far = grass(90);
  post(far, 30, 50, 30, 63);
  EXPECT_EQ(snap(far), 0);

  // A post nearly the grass's colour (contrast 20 < 24).
  Row faint = grass(80);
  post(faint, 30, 50, 30, 55);
  for (int x = 30; x < 50; ++x) faint.bgr.at<cv::Vec3b>(0, x) = cv::Vec3b(50, 155, 65);
  EXPECT_EQ(snap(faint), 0);

  Row off = grass(80);
  post(off, 30, 50, 30, 55);
  EXPECT_EQ(msstereo::snapDepthEdges(off.d, off.c, off.bgr, 0, kGuess), 0);
  EXPECT_FLOAT_EQ(off.d.at<float>(0, 52), 30.f);
}

TEST(SnapDepthEdges, PixelsLikeTheNearSideStay) {
  // A dark seam at 47 across the post: its edges are stronger than the outline at 54/55, but the
  // pixels between the seam and the step (48-54) look like the post beyond the seam (the seam
  // and pixel 46 on average), not like the grass: they are the post.
  Row r = grass(80);
  post(r, 30, 55, 30, 55);
  r.bgr.at<cv::Vec3b>(0, 47) = cv::Vec3b(0, 0, 0);
  const cv::Mat before = r.d.clone();
  EXPECT_EQ(snap(r), 0);
  EXPECT_EQ(cv::norm(r.d, before, cv::NORM_INF), 0.0);
}

TEST(SnapDepthEdges, EmptyPixelsAreNoStep) {
  // NaN beside the post's fattened depth: no step there, and the empty pixel stays empty.
  Row r = grass(80);
  post(r, 30, 50, 30, 55);
  r.d.at<float>(0, 55) = kNan;
  EXPECT_EQ(snap(r), 0);
  EXPECT_TRUE(std::isnan(r.d.at<float>(0, 55)));
  EXPECT_FLOAT_EQ(r.d.at<float>(0, 52), 30.f);
}

TEST(SnapDepthEdges, RandomMapsMoveOnlyNearPixelsOntoAFarValue) {
  // Odd sizes, random colours and piecewise-constant disparities with empty pixels: every changed
  // pixel takes the value of another pixel of its row within radius + 1 and becomes a guess;
  // every other pixel keeps both values.
  std::mt19937 rng(7);
  int total = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 37 + trial * 13, h = 3 + trial % 5;
    cv::Mat d(h, w, CV_32FC1), c(h, w, CV_32FC1), bgr(h, w, CV_8UC3);
    cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(256));
    cv::randu(c, 0.f, 1.f);
    for (int y = 0; y < h; ++y) {
      float v = 5.f;
      for (int x = 0; x < w; ++x) {
        if (rng() % 7 == 0) v = static_cast<float>(rng() % 40);
        d.at<float>(y, x) = rng() % 23 == 0 ? kNan : v + 0.1f * static_cast<float>(rng() % 5);
      }
    }
    const cv::Mat d0 = d.clone(), c0 = c.clone();
    // Radius 1 and 2 too: the colour test reads two pixels beyond the edge, which the run must
    // then hold however small the radius (ASan sees a read past the row otherwise).
    const int radius = trial % 4 == 0 ? 1 + trial % 8 / 4 : 5;
    const int moved = msstereo::snapDepthEdges(d, c, bgr, radius, kGuess);
    int changed = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float a = d0.at<float>(y, x), b = d.at<float>(y, x);
        if (c.at<float>(y, x) != c0.at<float>(y, x)) {
          ++changed;
          EXPECT_EQ(c.at<float>(y, x), kGuess);
          bool from_near = false;
          for (int q = std::max(0, x - radius - 1); q <= std::min(w - 1, x + radius + 1); ++q)
            from_near |= d0.at<float>(y, q) == b && q != x;
          EXPECT_TRUE(from_near) << "trial " << trial << " (" << x << ", " << y << ")";
        } else {
          EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b)));
        }
      }
    EXPECT_EQ(moved, changed) << "trial " << trial;
    total += moved;
  }
  EXPECT_GT(total, 50) << "the random maps should have fattened steps to move";
}
