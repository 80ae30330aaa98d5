// Cross-shaped support windows (crossArms, aggregateCrossSupport): the arms against their
// definition, the banded in-place filter bit for bit against the obvious loops, and the property
// the windows exist for: a thin object's costs are never averaged with its background's.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>

#include "msstereo/matching.hpp"
#include "test_cost_volumes.hpp"

namespace {

using msstereo::CostVolume;
using msstereo::CrossArms;
using msstereo::test::randomVolume;

// A guide with plain patches, ramps and borders (blurred noise), so arms of every length occur.
cv::Mat patchyGuide(int w, int h, int channels, cv::RNG& rng) {
  cv::Mat g(h, w, CV_8UC(channels));
  rng.fill(g, cv::RNG::UNIFORM, 0, 256);
  if (w > 1 && h > 1) cv::GaussianBlur(g, g, cv::Size(0, 0), 1.5);
  return g;
}

// Arm length by its definition: steps while the pixel k away differs from the centre by less than
// `edge` in every channel, at most `radius`, inside the image.
int naiveArm(const cv::Mat& g, int x, int y, int dx, int dy, int radius, int edge) {
  const int ch = g.channels();
  int k = 0;
  while (k < radius) {
    const int qx = x + dx * (k + 1), qy = y + dy * (k + 1);
    if (qx < 0 || qy < 0 || qx >= g.cols || qy >= g.rows) break;
    bool similar = true;
    for (int c = 0; c < ch; ++c)
      similar = similar && std::abs(g.ptr<std::uint8_t>(y)[x * ch + c] -
                                    g.ptr<std::uint8_t>(qy)[qx * ch + c]) < edge;
    if (!similar) break;
    ++k;
  }
  return k;
}

}  // namespace

TEST(MatchingCrossSupport, ArmsFollowTheirDefinition) {
  cv::RNG rng(2412);
  for (int channels : {1, 3, 4})
    for (const cv::Size s : {cv::Size(1, 1), cv::Size(5, 3), cv::Size(37, 29), cv::Size(70, 9)})
      for (int radius : {0, 1, 4, 7})
        for (int edge : {1, 12, 24, 255}) {
          const cv::Mat g = patchyGuide(s.width, s.height, channels, rng);
          const CrossArms a = msstereo::crossArms(g, radius, edge);
          ASSERT_EQ(a.width, s.width);
          ASSERT_EQ(a.height, s.height);
          ASSERT_EQ(a.radius, radius);
          for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
              const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
              const auto where = ::testing::Message()
                                 << channels << " channels, " << s << " r=" << radius
                                 << " edge=" << edge << " at (" << x << ", " << y << ")";
              ASSERT_EQ(a.left[i], naiveArm(g, x, y, -1, 0, radius, edge)) << where;
              ASSERT_EQ(a.right[i], naiveArm(g, x, y, 1, 0, radius, edge)) << where;
              ASSERT_EQ(a.up[i], naiveArm(g, x, y, 0, -1, radius, edge)) << where;
              ASSERT_EQ(a.down[i], naiveArm(g, x, y, 0, 1, radius, edge)) << where;
            }
        }
}

TEST(MatchingCrossSupport, ArmsRefuseBadArguments) {
  const cv::Mat g(4, 4, CV_8UC3, cv::Scalar::all(9));
  EXPECT_THROW(msstereo::crossArms(cv::Mat(), 2, 24), std::invalid_argument);
  EXPECT_THROW(msstereo::crossArms(cv::Mat(4, 4, CV_16UC1), 2, 24), std::invalid_argument);
  EXPECT_THROW(msstereo::crossArms(g, 8, 24), std::invalid_argument);
  EXPECT_THROW(msstereo::crossArms(g, -1, 24), std::invalid_argument);
  EXPECT_THROW(msstereo::crossArms(g, 2, 0), std::invalid_argument);
  EXPECT_THROW(msstereo::crossArms(g, 2, 256), std::invalid_argument);
}

// Every element of the banded filter, in place and out of place, at 1, 2, 3 and 8 bands (bands
// thinner than the radius included), equals the reference on random odd-sized volumes.
TEST(MatchingCrossSupport, EqualsReferenceInPlaceAtAnyBandCount) {
  cv::RNG rng(1224);
  struct Size {
    int w, h, nd;
  };
  const int threads = cv::getNumThreads();
  for (int bands : {1, 2, 3, 8}) {
    cv::setNumThreads(bands);
    for (const Size s :
         {Size{1, 1, 3}, Size{9, 23, 5}, Size{17, 4, 7}, Size{31, 19, 101}, Size{3, 40, 2},
          // whole blocks of 32 disparities, and one more than a block
          Size{13, 9, 32}, Size{11, 7, 64}, Size{7, 6, 33}}) {
      const CostVolume v = randomVolume(s.w, s.h, s.nd, rng, 0.2);  // saturated sums occur
      for (int radius : {0, 1, 4, 7})
        for (int edge : {8, 24, 255}) {
          const CrossArms arms = msstereo::crossArms(patchyGuide(s.w, s.h, 3, rng), radius, edge);
          CostVolume expected, out_of_place, in_place = v;
          msstereo::aggregateCrossSupportReference(v, arms, expected);
          msstereo::aggregateCrossSupport(v, arms, out_of_place);
          msstereo::aggregateCrossSupport(in_place, arms, in_place);
          ASSERT_EQ(out_of_place.width, s.w);
          ASSERT_EQ(out_of_place.height, s.h);
          ASSERT_EQ(out_of_place.disparities, s.nd);
          for (std::size_t i = 0; i < v.cost.size(); ++i) {
            ASSERT_EQ(out_of_place.cost[i], expected.cost[i])
                << "out of place, " << bands << " bands, " << s.w << "x" << s.h << "x" << s.nd
                << " r=" << radius << " edge=" << edge << " element " << i;
            ASSERT_EQ(in_place.cost[i], expected.cost[i])
                << "in place, " << bands << " bands, " << s.w << "x" << s.h << "x" << s.nd
                << " r=" << radius << " edge=" << edge << " element " << i;
          }
        }
    }
  }
  cv::setNumThreads(threads);
}

// The reference itself against hand-worked means: a 3x1 row and a plain 3x3 image.
TEST(MatchingCrossSupport, ReferenceIsTheMeanOfRowMeans) {
  CostVolume v;
  v.width = 3;
  v.height = 3;
  v.disparities = 1;
  v.cost = {0, 3, 7, 10, 20, 30, 255, 255, 254};
  const cv::Mat plain(3, 3, CV_8UC1, cv::Scalar(50));
  CostVolume out;
  msstereo::aggregateCrossSupportReference(v, msstereo::crossArms(plain, 1, 10), out);
  // Centre: rows (0+3+7)/3 = 3, (10+20+30)/3 = 20, (255+255+254)/3 = 254; (3+20+254)/3 = 92.
  EXPECT_EQ(out.cost[4], 92);
  // Corner (0, 0): rows (0+3)/2 = 1 and (10+20)/2 = 15; (1+15)/2 = 8.
  EXPECT_EQ(out.cost[0], 8);
  msstereo::aggregateCrossSupport(v, msstereo::crossArms(plain, 1, 10), out);
  EXPECT_EQ(out.cost[4], 92);
  EXPECT_EQ(out.cost[0], 8);
}

// A rod 3 px wide of its own colour before a hedge: with the cross window every rod pixel keeps
// exactly the rod's costs and every hedge pixel the hedge's, however wide the arms; the square
// box of the same radius mixes the two at every rod pixel.
TEST(MatchingCrossSupport, ThinRodKeepsItsOwnCosts) {
  const int w = 41, h = 30, nd = 6, x0 = 19, x1 = 21;
  cv::Mat guide(h, w, CV_8UC3, cv::Scalar(40, 140, 50));        // green hedge
  guide.colRange(x0, x1 + 1).setTo(cv::Scalar(150, 150, 160));  // grey rod
  CostVolume v;
  v.width = w;
  v.height = h;
  v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  // The rod matches at d = 2, less clearly than the hedge at d = 0.
  const std::uint8_t rod_costs[nd] = {90, 80, 40, 70, 90, 100};
  const std::uint8_t hedge_costs[nd] = {0, 60, 120, 100, 110, 120};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < nd; ++d)
        v.at(x, y)[d] = (x >= x0 && x <= x1) ? rod_costs[d] : hedge_costs[d];
  for (int radius : {2, 4, 7}) {
    CostVolume cross = v;
    msstereo::aggregateCrossSupport(cross, msstereo::crossArms(guide, radius, 24), cross);
    const CostVolume box = msstereo::aggregateCosts(v, radius);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool rod = x >= x0 && x <= x1;
        for (int d = 0; d < nd; ++d)
          ASSERT_EQ(cross.at(x, y)[d], rod ? rod_costs[d] : hedge_costs[d])
              << "r=" << radius << " at (" << x << ", " << y << ") d=" << d;
        if (rod) {
          // The box's winner at the rod is no longer the rod's (d = 2) for radius >= 2.
          const std::uint8_t* c = box.at(x, y);
          EXPECT_NE(std::min_element(c, c + nd) - c, 2) << "box r=" << radius << " x=" << x;
        }
      }
  }
}
