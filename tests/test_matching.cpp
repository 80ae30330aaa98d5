// Unit tests of the matcher stages (matching.hpp): sampling patterns, descriptors, pre-matching,
// aggregation (box and semi-global), subpixel refinement, exclusion zones, superpixels and the
// two refinements. Exact stages are compared element by element with naive references written
// here from the documented definitions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "msstereo/matching.hpp"
#include "msstereo/preprocess.hpp"
#include "test_cost_volumes.hpp"

using msstereo::CostVolume;
using msstereo::DescriptorImage;
using msstereo::SamplePair;
using msstereo::SamplingPattern;
using msstereo::SuperpixelDisparity;
using msstereo::Superpixels;
using msstereo::SuperpixelStats;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

int popcount64(std::uint64_t v) {
  int n = 0;
  for (; v; v &= v - 1) ++n;
  return n;
}

std::uint64_t random64(cv::RNG& rng) {
  return (static_cast<std::uint64_t>(static_cast<unsigned>(rng)) << 32) |
         static_cast<unsigned>(rng);
}

cv::Mat randomEdges(int rows, int cols, int max_value, cv::RNG& rng) {
  cv::Mat e(rows, cols, CV_16UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) e.at<std::uint16_t>(y, x) = rng.uniform(0, max_value + 1);
  return e;
}

DescriptorImage randomDescriptors(int w, int h, cv::RNG& rng) {
  DescriptorImage d;
  d.width = w;
  d.height = h;
  d.bits.resize(static_cast<std::size_t>(w) * h);
  for (auto& b : d.bits) b = random64(rng);
  return d;
}

using msstereo::test::randomVolume;

int cost(const CostVolume& v, int x, int y, int d) {
  return v.at(x, y)[d];
}

// Winner-takes-all disparity (first minimum) of a pixel.
int winner(const CostVolume& v, int x, int y) {
  const std::uint8_t* c = v.at(x, y);
  return static_cast<int>(std::min_element(c, c + v.disparities) - c);
}

double meanAbsOffset(const SamplingPattern& p) {
  double s = 0;
  for (const SamplePair& q : p)
    s += std::abs(int(q.ax)) + std::abs(int(q.ay)) + std::abs(int(q.bx)) + std::abs(int(q.by));
  return s / (4.0 * p.size());
}

bool samePattern(const SamplingPattern& a, const SamplingPattern& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].ax != b[i].ax || a[i].ay != b[i].ay || a[i].bx != b[i].bx || a[i].by != b[i].by)
      return false;
  return true;
}

}  // namespace

// ---- Sampling patterns ----------------------------------------------------------------------

TEST(MatchingPatterns, SixtyFourDistinctPairsWithinRadius) {
  struct Case {
    bool local;
    int radius;
    double sigma;
  };
  for (const Case& c :
       {Case{true, 4, 1.8}, Case{false, 7, 3.5}, Case{true, 1, 5.0}, Case{false, 2, 0.6}}) {
    const SamplingPattern p = c.local ? msstereo::localPattern(c.radius, c.sigma)
                                      : msstereo::areaPattern(c.radius, c.sigma);
    ASSERT_EQ(p.size(), 64u);
    for (const SamplePair& q : p) {
      EXPECT_FALSE(q.ax == q.bx && q.ay == q.by) << "a == b";
      for (int v : {int(q.ax), int(q.ay), int(q.bx), int(q.by)}) {
        EXPECT_LE(v, c.radius);
        EXPECT_GE(v, -c.radius);
      }
    }
  }
}

TEST(MatchingPatterns, DeterministicAndDistinct) {
  EXPECT_TRUE(samePattern(msstereo::localPattern(4, 1.8), msstereo::localPattern(4, 1.8)));
  EXPECT_TRUE(samePattern(msstereo::areaPattern(7, 3.5), msstereo::areaPattern(7, 3.5)));
  // Different seeds: not the same pattern even with identical parameters.
  EXPECT_FALSE(samePattern(msstereo::localPattern(7, 3.5), msstereo::areaPattern(7, 3.5)));
}

TEST(MatchingPatterns, LocalIsMoreConcentratedThanArea) {
  const double local = meanAbsOffset(msstereo::localPattern(4, 1.8));
  const double area = meanAbsOffset(msstereo::areaPattern(7, 3.5));
  EXPECT_LT(local, area);
  // Gaussian: E|g| = sigma * sqrt(2/pi): about 1.44 and 2.8 (rounding and clamping aside).
  EXPECT_NEAR(local, 1.8 * 0.798, 0.5);
  EXPECT_NEAR(area, 3.5 * 0.798, 0.8);
}

TEST(MatchingPatterns, RejectsBadRadius) {
  EXPECT_THROW(msstereo::localPattern(0, 1.0), std::invalid_argument);
  EXPECT_THROW(msstereo::areaPattern(128, 1.0), std::invalid_argument);
}

// ---- Descriptors ----------------------------------------------------------------------------

TEST(MatchingDescriptors, MatchNaiveReferenceWithClampedCoordinates) {
  cv::RNG rng(20240601);
  const SamplingPattern patterns[] = {msstereo::localPattern(4, 1.8),
                                      msstereo::areaPattern(7, 3.5)};
  struct Size {
    int w, h, max_value;
  };
  // The small value range makes ties frequent: a tie must give 0 (strictly greater).
  for (const Size s :
       {Size{1, 1, 1020}, Size{17, 3, 1020}, Size{61, 47, 1020}, Size{17, 3, 2}, Size{3, 17, 3}}) {
    const cv::Mat edges = randomEdges(s.h, s.w, s.max_value, rng);
    for (const SamplingPattern& p : patterns) {
      const DescriptorImage d = msstereo::computeDescriptors(edges, p);
      ASSERT_EQ(d.width, s.w);
      ASSERT_EQ(d.height, s.h);
      ASSERT_EQ(d.bits.size(), static_cast<std::size_t>(s.w) * s.h);
      auto e = [&](int x, int y) {
        return edges.at<std::uint16_t>(std::clamp(y, 0, s.h - 1), std::clamp(x, 0, s.w - 1));
      };
      for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x) {
          std::uint64_t expected = 0;
          for (int i = 0; i < 64; ++i) {
            const SamplePair& q = p[i];
            if (e(x + q.ax, y + q.ay) > e(x + q.bx, y + q.by)) expected |= std::uint64_t{1} << i;
          }
          ASSERT_EQ(d.at(x, y), expected) << s.w << "x" << s.h << " at x=" << x << " y=" << y;
        }
    }
  }
}

TEST(MatchingDescriptors, FlatImageGivesZeroBits) {
  const cv::Mat flat(9, 11, CV_16UC1, cv::Scalar(300));
  const DescriptorImage d = msstereo::computeDescriptors(flat, msstereo::areaPattern(7, 3.5));
  for (std::uint64_t b : d.bits) EXPECT_EQ(b, 0u);
}

// ---- combinedCost / quantizedLocalWeight ----------------------------------------------------

TEST(MatchingCombinedCost, QuantizedWeight) {
  EXPECT_EQ(msstereo::quantizedLocalWeight(0.4), 102);  // 102.4 rounded
  EXPECT_EQ(msstereo::quantizedLocalWeight(0.5), 128);
  EXPECT_EQ(msstereo::quantizedLocalWeight(0.0), 0);
  EXPECT_EQ(msstereo::quantizedLocalWeight(1.0), 256);
  EXPECT_EQ(msstereo::quantizedLocalWeight(0.3), 77);   // 76.8
  EXPECT_EQ(msstereo::quantizedLocalWeight(1.5), 256);  // clamped
  EXPECT_EQ(msstereo::quantizedLocalWeight(-0.2), 0);
}

TEST(MatchingCombinedCost, HandComputed) {
  // (102*10 + 154*20) * 255 / 16384 = 4100 * 255 / 16384 = 63.8 -> 63.
  EXPECT_EQ(msstereo::combinedCost(10, 20, 102), 63);
  // 102*64*255/16384 = 101.6 -> 101; 154*64*255/16384 = 153.4 -> 153.
  EXPECT_EQ(msstereo::combinedCost(64, 0, 102), 101);
  EXPECT_EQ(msstereo::combinedCost(0, 64, 102), 153);
  // 128*32*255/16384 = 63.75 -> 63.
  EXPECT_EQ(msstereo::combinedCost(32, 0, 128), 63);
  EXPECT_EQ(msstereo::combinedCost(0, 0, 102), 0);
  for (int w : {0, 1, 102, 128, 255, 256}) EXPECT_EQ(msstereo::combinedCost(64, 64, w), 255) << w;
  EXPECT_EQ(msstereo::combinedCost(64, 3, 256), 255);
  EXPECT_EQ(msstereo::combinedCost(3, 64, 0), 255);
}

// ---- prematchCosts --------------------------------------------------------------------------

TEST(MatchingPrematch, MatchesNaiveReference) {
  cv::RNG rng(31337);
  struct Size {
    int w, h;
  };
  for (const Size s : {Size{1, 1}, Size{13, 5}, Size{31, 7}}) {
    const DescriptorImage rl = randomDescriptors(s.w, s.h, rng),
                          ra = randomDescriptors(s.w, s.h, rng);
    DescriptorImage ol = randomDescriptors(s.w, s.h, rng), oa = randomDescriptors(s.w, s.h, rng);
    // A few exact matches so cost 0 occurs.
    ol.bits[0] = rl.bits[0];
    oa.bits[0] = ra.bits[0];
    for (int max_d : {1, 5, 16}) {
      for (bool rgb_is_left : {true, false}) {
        for (double lw : {0.4, 0.0, 1.0}) {
          const CostVolume v = msstereo::prematchCosts(rl, ra, ol, oa, max_d, lw, rgb_is_left);
          ASSERT_EQ(v.width, s.w);
          ASSERT_EQ(v.height, s.h);
          ASSERT_EQ(v.disparities, max_d + 1);
          ASSERT_EQ(v.cost.size(), static_cast<std::size_t>(s.w) * s.h * (max_d + 1));
          const int w = static_cast<int>(std::lround(lw * 256));
          for (int y = 0; y < s.h; ++y)
            for (int x = 0; x < s.w; ++x)
              for (int d = 0; d <= max_d; ++d) {
                const int xn = rgb_is_left ? x - d : x + d;
                int expected = 255;
                if (xn >= 0 && xn < s.w) {
                  const int hl = popcount64(rl.at(x, y) ^ ol.at(xn, y));
                  const int ha = popcount64(ra.at(x, y) ^ oa.at(xn, y));
                  expected = ((w * hl + (256 - w) * ha) * 255) / 16384;
                }
                ASSERT_EQ(cost(v, x, y, d), expected)
                    << s.w << "x" << s.h << " max " << max_d << " left " << rgb_is_left << " w "
                    << lw << " at x=" << x << " y=" << y << " d=" << d;
              }
        }
      }
    }
  }
}

TEST(MatchingPrematch, ReusesOutputAcrossSizes) {
  cv::RNG rng(5);
  CostVolume out;
  for (int w : {19, 7, 19}) {
    const DescriptorImage a = randomDescriptors(w, 3, rng), b = randomDescriptors(w, 3, rng);
    msstereo::prematchCosts(a, b, a, b, 4, 0.4, true, out);
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.cost.size(), static_cast<std::size_t>(w) * 3 * 5);
    // Identical views: d = 0 costs 0 everywhere; d > x is outside.
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < w; ++x) {
        EXPECT_EQ(cost(out, x, y, 0), 0);
        for (int d = x + 1; d <= 4; ++d) EXPECT_EQ(cost(out, x, y, d), 255);
      }
  }
}

// ---- aggregateCosts (box) -------------------------------------------------------------------

namespace {

// The floored mean of the (2r+1)^2 window at (x, y), clipped to the volume.
int naiveBoxMean(const CostVolume& v, int x, int y, int d, int r) {
  int sum = 0, n = 0;
  for (int yy = std::max(0, y - r); yy <= std::min(v.height - 1, y + r); ++yy)
    for (int xx = std::max(0, x - r); xx <= std::min(v.width - 1, x + r); ++xx)
      sum += cost(v, xx, yy, d), ++n;
  return sum / n;
}

}  // namespace

TEST(MatchingAggregateBox, MatchesNaiveFlooredMean) {
  cv::RNG rng(8080);
  struct Size {
    int w, h, nd;
  };
  // 101 disparities: the vector loops of the usual volume, with their tails.
  for (const Size s :
       {Size{11, 9, 5}, Size{1, 1, 3}, Size{6, 2, 4}, Size{17, 13, 2}, Size{13, 8, 101}}) {
    // Include saturated costs so the largest sums occur.
    const CostVolume v = randomVolume(s.w, s.h, s.nd, rng, 0.2);
    for (int r : {0, 1, 2, 3}) {
      const CostVolume a = msstereo::aggregateCosts(v, r);
      ASSERT_EQ(a.width, s.w);
      ASSERT_EQ(a.height, s.h);
      ASSERT_EQ(a.disparities, s.nd);
      for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x)
          for (int d = 0; d < s.nd; ++d) {
            ASSERT_EQ(cost(a, x, y, d), naiveBoxMean(v, x, y, d, r))
                << s.w << "x" << s.h << " r=" << r << " at x=" << x << " y=" << y << " d=" << d;
          }
    }
  }
}

// In place (out is the input) with 1..5 worker bands: every element equals the naive mean of the
// original costs, including bands thinner than the radius and radii beyond the image height.
TEST(MatchingAggregateBox, InPlaceEqualsNaiveWithAnyBandCount) {
  cv::RNG rng(4242);
  struct Size {
    int w, h, nd;
  };
  const int threads = cv::getNumThreads();
  for (int bands : {1, 2, 3, 5}) {
    cv::setNumThreads(bands);
    for (const Size s :
         {Size{9, 23, 5}, Size{4, 3, 7}, Size{1, 1, 2}, Size{7, 11, 17}, Size{16, 17, 101}}) {
      const CostVolume v = randomVolume(s.w, s.h, s.nd, rng, 0.2);
      for (int r : {1, 2, 4, 7}) {
        CostVolume in_place = v, out_of_place;
        msstereo::aggregateCosts(in_place, r, in_place);
        msstereo::aggregateCosts(v, r, out_of_place);
        ASSERT_EQ(in_place.cost.size(), v.cost.size());
        for (int y = 0; y < s.h; ++y)
          for (int x = 0; x < s.w; ++x)
            for (int d = 0; d < s.nd; ++d) {
              const int expected = naiveBoxMean(v, x, y, d, r);
              ASSERT_EQ(cost(in_place, x, y, d), expected)
                  << "in place, " << bands << " threads, " << s.w << "x" << s.h << " r=" << r
                  << " at x=" << x << " y=" << y << " d=" << d;
              ASSERT_EQ(cost(out_of_place, x, y, d), expected)
                  << "out of place, " << bands << " threads, " << s.w << "x" << s.h << " r=" << r
                  << " at x=" << x << " y=" << y << " d=" << d;
            }
      }
    }
  }
  cv::setNumThreads(threads);
}

TEST(MatchingAggregateBox, AllMaxStaysMaxAtLargestRadius) {
  CostVolume v;
  v.width = 20;
  v.height = 18;
  v.disparities = 3;
  v.cost.assign(20 * 18 * 3, 255);
  const CostVolume a = msstereo::aggregateCosts(v, 7);
  for (std::uint8_t c : a.cost) ASSERT_EQ(c, 255);
  EXPECT_THROW(msstereo::aggregateCosts(v, 8), std::invalid_argument);
}

// ---- aggregateSemiGlobal --------------------------------------------------------------------

namespace {

// Naive 4-path SGM from the documented definition:
//   L_r(p,d) = C(p,d) + min(L(p-r,d), L(p-r,d-1)+P1, L(p-r,d+1)+P1, min_k L(p-r,k)+P2)
//              - min_k L(p-r,k),   L_r = C at the first pixel of the path;
// result = min(sum of the 4 paths >> 2, 254), 255 where C was 255.
std::vector<int> naiveSgm(const CostVolume& v, int p1, int p2) {
  const int w = v.width, h = v.height, nd = v.disparities;
  std::vector<long> sum(static_cast<std::size_t>(w) * h * nd, 0);
  const int dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  auto idx = [&](int x, int y, int d) { return (static_cast<std::size_t>(y) * w + x) * nd + d; };
  for (const auto& dir : dirs) {
    const int dx = dir[0], dy = dir[1];
    std::vector<long> L(sum.size(), 0);
    // Traversal order so that p - r is done before p.
    for (int iy = 0; iy < h; ++iy) {
      const int y = dy < 0 ? h - 1 - iy : iy;
      for (int ix = 0; ix < w; ++ix) {
        const int x = dx < 0 ? w - 1 - ix : ix;
        const int px = x - dx, py = y - dy;
        const bool first = px < 0 || px >= w || py < 0 || py >= h;
        long prev_min = 0;
        if (!first) {
          prev_min = std::numeric_limits<long>::max();
          for (int k = 0; k < nd; ++k) prev_min = std::min(prev_min, L[idx(px, py, k)]);
        }
        for (int d = 0; d < nd; ++d) {
          const long c = cost(v, x, y, d);
          if (first) {
            L[idx(x, y, d)] = c;
            continue;
          }
          long m = L[idx(px, py, d)];
          if (d > 0) m = std::min(m, L[idx(px, py, d - 1)] + p1);
          if (d + 1 < nd) m = std::min(m, L[idx(px, py, d + 1)] + p1);
          m = std::min(m, prev_min + p2);
          L[idx(x, y, d)] = c + m - prev_min;
        }
      }
    }
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += L[i];
  }
  std::vector<int> out(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i)
    out[i] = v.cost[i] == 255 ? 255 : static_cast<int>(std::min<long>(sum[i] >> 2, 254));
  return out;
}

}  // namespace

TEST(MatchingAggregateSgm, MatchesNaiveFourPathReference) {
  cv::RNG rng(271828);
  struct Size {
    int w, h, nd;
  };
  struct Penalty {
    int p1, p2;
  };
  for (const Size s :
       {Size{13, 9, 7}, Size{1, 1, 4}, Size{5, 1, 3}, Size{1, 6, 5}, Size{8, 7, 1}}) {
    const CostVolume v = randomVolume(s.w, s.h, s.nd, rng, 0.1);
    for (const Penalty p :
         {Penalty{40, 300}, Penalty{7, 7}, Penalty{0, 0}, Penalty{0, 4096}, Penalty{4096, 4096}}) {
      const CostVolume a = msstereo::aggregateSemiGlobal(v, p.p1, p.p2);
      ASSERT_EQ(a.width, s.w);
      ASSERT_EQ(a.height, s.h);
      ASSERT_EQ(a.disparities, s.nd);
      const std::vector<int> expected = naiveSgm(v, p.p1, p.p2);
      for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x)
          for (int d = 0; d < s.nd; ++d)
            ASSERT_EQ(cost(a, x, y, d),
                      expected[(static_cast<std::size_t>(y) * s.w + x) * s.nd + d])
                << s.w << "x" << s.h << "x" << s.nd << " P1=" << p.p1 << " P2=" << p.p2
                << " at x=" << x << " y=" << y << " d=" << d;
    }
  }
}

TEST(MatchingAggregateSgm, ReusedScratchGivesSameResult) {
  cv::RNG rng(3);
  const CostVolume big = randomVolume(15, 11, 6, rng, 0.05);
  const CostVolume small = randomVolume(7, 5, 4, rng, 0.05);
  CostVolume out;
  msstereo::LargeBuffer<std::uint16_t> scratch;
  msstereo::aggregateSemiGlobal(big, 40, 300, out, scratch);
  msstereo::aggregateSemiGlobal(small, 40, 300, out, scratch);
  const std::vector<int> expected = naiveSgm(small, 40, 300);
  ASSERT_EQ(out.cost.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(out.cost[i], expected[i]) << i;
}

TEST(MatchingAggregateSgm, RejectsBadPenalties) {
  cv::RNG rng(1);
  const CostVolume v = randomVolume(3, 3, 3, rng, 0.0);
  EXPECT_THROW(msstereo::aggregateSemiGlobal(v, -1, 10), std::invalid_argument);
  EXPECT_THROW(msstereo::aggregateSemiGlobal(v, 20, 10), std::invalid_argument);
  EXPECT_THROW(msstereo::aggregateSemiGlobal(v, 10, 4097), std::invalid_argument);
}

// ---- Property: a shifted copy is found at its shift ------------------------------------------

namespace {

// Share of interior pixels whose winner-takes-all disparity is s, for a random texture and its
// copy shifted so that the true disparity is s (RGB is the reference).
double shareAtShift(int s, bool rgb_is_left, const std::string& aggregation) {
  const int w = 96, h = 48, max_d = 16;
  cv::RNG rng(1000 + s + (rgb_is_left ? 0 : 50));
  cv::Mat rgb(h, w, CV_8UC1), nir(h, w, CV_8UC1);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  rng.fill(nir, cv::RNG::UNIFORM, 0, 256);  // what the shift leaves uncovered stays random
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // rgb_is_left: NIR(x - s) = RGB(x); otherwise NIR(x + s) = RGB(x).
      const int src = rgb_is_left ? x + s : x - s;
      if (src >= 0 && src < w) nir.at<std::uint8_t>(y, x) = rgb.at<std::uint8_t>(y, src);
    }
  const SamplingPattern lp = msstereo::localPattern(4, 1.8), ap = msstereo::areaPattern(7, 3.5);
  const DescriptorImage rl = msstereo::computeDescriptors(msstereo::laplaceEdges(rgb), lp);
  const DescriptorImage ra = msstereo::computeDescriptors(msstereo::robinsonEdges(rgb), ap);
  const DescriptorImage nl = msstereo::computeDescriptors(msstereo::laplaceEdges(nir), lp);
  const DescriptorImage na = msstereo::computeDescriptors(msstereo::robinsonEdges(nir), ap);
  CostVolume v = msstereo::prematchCosts(rl, ra, nl, na, max_d, 0.4, rgb_is_left);
  if (aggregation == "box" || aggregation == "sgm") v = msstereo::aggregateCosts(v, 2);
  if (aggregation == "sgm") v = msstereo::aggregateSemiGlobal(v, 40, 300);
  // Interior: 8 pixels (area radius 7 + the 3x3 edge filter) from every border of both views.
  const int x0 = rgb_is_left ? 8 + s : 8, x1 = rgb_is_left ? w - 9 : w - 9 - s;
  int good = 0, total = 0;
  for (int y = 8; y <= h - 9; ++y)
    for (int x = x0; x <= x1; ++x) {
      ++total;
      good += winner(v, x, y) == s;
    }
  return static_cast<double>(good) / total;
}

}  // namespace

TEST(MatchingProperty, ShiftedCopyIsFoundAtItsShift) {
  for (int s : {3, 7})
    for (bool left : {true, false})
      for (const char* agg : {"none", "box", "sgm"})
        EXPECT_GE(shareAtShift(s, left, agg), 0.95)
            << "shift " << s << " rgb_is_left " << left << " aggregation " << agg;
}

// ---- Subpixel -------------------------------------------------------------------------------

TEST(MatchingSubpixel, ParabolaOffsetByHand) {
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(5, 1, 5), 0.f);    // symmetric
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(4, 1, 2), 0.25f);  // vertex of (−1,4),(0,1),(1,2)
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(2, 1, 4), -0.25f);
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(17, 1, 5), 0.3f);   // 0.5 * 12 / 20
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(10, 0, 0), 0.5f);   // exactly at the limit
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(10, 1, 0), 0.5f);   // 0.625 clamped
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(0, 1, 10), -0.5f);  // -0.625 clamped
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(3, 3, 3), 0.f);     // flat
  EXPECT_FLOAT_EQ(msstereo::parabolaOffset(1, 5, 1), 0.f);     // a maximum, not a minimum
}

TEST(MatchingSubpixel, RecoversParabolaMinimum) {
  const int nd = 10, w = 7;
  CostVolume v;
  v.width = w;
  v.height = 1;
  v.disparities = nd;
  v.cost.resize(w * nd);
  auto setParabola = [&](int x, double m) {
    for (int d = 0; d < nd; ++d)
      v.at(x, 0)[d] =
          static_cast<std::uint8_t>(std::min(254L, std::lround(10 * (d - m) * (d - m))));
  };
  setParabola(0, 4.3);
  setParabola(1, 6.7);
  setParabola(2, 4.3);
  setParabola(3, 4.3);
  std::fill(v.at(4, 0), v.at(4, 0) + nd, std::uint8_t{255});
  setParabola(5, 0.0);
  setParabola(6, 9.0);
  cv::Mat coarse = (cv::Mat_<float>(1, w) << 5.f, 7.f, kNaN, 8.f, 4.f, 0.f, 9.f);
  const cv::Mat out = msstereo::subpixelDisparity(coarse, v, 2);
  ASSERT_EQ(out.type(), CV_32FC1);
  ASSERT_EQ(out.size(), coarse.size());
  EXPECT_NEAR(out.at<float>(0, 0), 4.3f, 0.05f);
  EXPECT_NEAR(out.at<float>(0, 1), 6.7f, 0.05f);
  EXPECT_TRUE(std::isnan(out.at<float>(0, 2)));
  // Radius 2 from 8 reaches 6: the true minimum at 4 is out of reach; best is 6 (c=29), with
  // neighbours 5 (c=5) and 7 (c=73): offset 0.5*(5-73)/(5-58+73) = -1.7 -> clamped -0.5.
  EXPECT_NEAR(out.at<float>(0, 3), 5.5f, 1e-6f);
  EXPECT_TRUE(std::isnan(out.at<float>(0, 4))) << "all costs outside the NIR image";
  EXPECT_FLOAT_EQ(out.at<float>(0, 5), 0.f) << "minimum at d = 0: no parabola";
  EXPECT_FLOAT_EQ(out.at<float>(0, 6), 9.f) << "minimum at the last disparity: no parabola";

  // Radius 0 keeps the coarse disparity's own cost and only refines it.
  const cv::Mat r0 = msstereo::subpixelDisparity(coarse, v, 0);
  EXPECT_NEAR(r0.at<float>(0, 0), 4.5f, 1e-6f);  // at 5: (c4, c5, c6) = (1, 5, 29): -0.5
  EXPECT_NEAR(r0.at<float>(0, 3), 7.5f, 1e-6f);  // at 8: (73, 137, 221): clamped -0.5
}

// The integer half that the kernels must reproduce: rounding of the coarse value (half away
// from zero, exact just below a half), ties to the first disparity, kMaxCost past the ends.
TEST(MatchingSubpixel, ParabolaInputsRoundHalfAwayAndMarkEnds) {
  const int nd = 6;
  CostVolume v;
  v.width = 6;
  v.height = 1;
  v.disparities = nd;
  v.cost.assign(6 * nd, 0);
  for (int x = 0; x < 6; ++x)
    for (int d = 0; d < nd; ++d) v.at(x, 0)[d] = static_cast<std::uint8_t>(10 * d + 1);
  std::fill(v.at(2, 0) + 1, v.at(2, 0) + 4, std::uint8_t{3});  // a tie at 1, 2, 3
  const cv::Mat coarse = (cv::Mat_<float>(1, 6) << 0.49999997f, 0.5f, 2.5f, -0.5f, 1e30f, kNaN);
  cv::Mat in;
  msstereo::parabolaInputs(coarse, v, 0, in);
  ASSERT_EQ(in.type(), CV_16SC4);
  EXPECT_EQ(in.at<cv::Vec4s>(0, 0), cv::Vec4s(0, 255, 1, 11)) << "0.49999997 rounds to 0";
  EXPECT_EQ(in.at<cv::Vec4s>(0, 1), cv::Vec4s(1, 1, 11, 21)) << "0.5 rounds up";
  EXPECT_EQ(in.at<cv::Vec4s>(0, 2), cv::Vec4s(3, 3, 3, 41)) << "2.5 rounds to 3";
  EXPECT_EQ(in.at<cv::Vec4s>(0, 3), cv::Vec4s(0, 255, 1, 11)) << "-0.5 -> -1, clamped to 0";
  EXPECT_EQ(in.at<cv::Vec4s>(0, 4), cv::Vec4s(5, 41, 51, 255)) << "huge -> last disparity";
  EXPECT_EQ(in.at<cv::Vec4s>(0, 5)[0], -1) << "NaN";
  msstereo::parabolaInputs(coarse, v, 2, in);
  EXPECT_EQ(in.at<cv::Vec4s>(0, 2), cv::Vec4s(1, 1, 3, 3)) << "first of the equal costs";
  const cv::Mat out = msstereo::subpixelFromParabola(in, nd);
  EXPECT_TRUE(std::isnan(out.at<float>(0, 5)));
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.f);
}

TEST(MatchingSubpixel, CoarseDisparityBeyondRangeStaysInRange) {
  // A coarse disparity whose search window lies above 0..max must not give a disparity beyond
  // max (nor read costs beyond the pixel's own). The pixel is the last one of the volume, so an
  // out-of-range read runs past the buffer (visible under AddressSanitizer).
  const int nd = 10;
  CostVolume v;
  v.width = 3;
  v.height = 1;
  v.disparities = nd;
  v.cost.assign(3 * nd, 100);
  const cv::Mat coarse = (cv::Mat_<float>(1, 3) << 4.f, 12.f, 50.f);
  const cv::Mat out = msstereo::subpixelDisparity(coarse, v, 2);
  for (int x = 1; x < 3; ++x) {
    const float d = out.at<float>(0, x);
    EXPECT_TRUE(std::isnan(d) || (d >= 0.f && d <= nd - 1))
        << "coarse " << coarse.at<float>(0, x) << " gave " << d;
  }
}

// ---- Exclusion zones ------------------------------------------------------------------------

TEST(MatchingExclusion, HandComputedBands) {
  const int w = 12, h = 8;
  for (bool left : {true, false}) {
    const cv::Mat m = msstereo::exclusionMask(cv::Size(w, h), 2, 1, 3, left);
    ASSERT_EQ(m.type(), CV_8UC1);
    ASSERT_EQ(m.size(), cv::Size(w, h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool card = y < 2;
        const bool border = y == 0 || y == h - 1 || x == 0 || x == w - 1;
        const bool no_overlap = left ? x < 3 : x >= w - 3;
        const int expected = (card || border || no_overlap) ? 255 : 0;
        EXPECT_EQ(m.at<std::uint8_t>(y, x), expected)
            << "left " << left << " x=" << x << " y=" << y;
      }
  }
  // Only the gray card; no border, no band.
  const cv::Mat card = msstereo::exclusionMask(cv::Size(w, h), 3, 0, 0, true);
  EXPECT_EQ(cv::countNonZero(card), 3 * w);
  EXPECT_EQ(cv::countNonZero(card.rowRange(0, 3)), 3 * w);
  // Nothing at all.
  EXPECT_EQ(cv::countNonZero(msstereo::exclusionMask(cv::Size(w, h), 0, 0, 0, false)), 0);
  // Bands wider than the image are clipped.
  EXPECT_EQ(cv::countNonZero(msstereo::exclusionMask(cv::Size(w, h), 0, 0, 50, false)), w * h);
  EXPECT_EQ(cv::countNonZero(msstereo::exclusionMask(cv::Size(w, h), 20, 0, 0, false)), w * h);
}

// ---- Superpixels ----------------------------------------------------------------------------

TEST(MatchingSuperpixels, FourFlatQuadrantsGiveFourLabels) {
  const int w = 64, h = 48;
  cv::Mat img(h, w, CV_8UC3);
  const cv::Vec3b colours[4] = {cv::Vec3b(200, 30, 30), cv::Vec3b(30, 200, 30),
                                cv::Vec3b(30, 30, 200), cv::Vec3b(220, 220, 220)};
  auto quadrant = [&](int x, int y) { return (y < h / 2 ? 0 : 2) + (x < w / 2 ? 0 : 1); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<cv::Vec3b>(y, x) = colours[quadrant(x, y)];
  const Superpixels sp = msstereo::meanShiftSuperpixels(img, msstereo::SegmentationConfig{});
  ASSERT_EQ(sp.labels.type(), CV_32SC1);
  ASSERT_EQ(sp.labels.size(), img.size());
  ASSERT_EQ(sp.count, 4);
  int label_of[4] = {-1, -1, -1, -1};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = sp.labels.at<int>(y, x);
      ASSERT_GE(l, 0);
      ASSERT_LT(l, sp.count);
      int& q = label_of[quadrant(x, y)];
      if (q < 0) q = l;
      ASSERT_EQ(l, q) << "quadrant " << quadrant(x, y) << " split at x=" << x << " y=" << y;
    }
  const std::set<int> distinct(label_of, label_of + 4);
  EXPECT_EQ(distinct, (std::set<int>{0, 1, 2, 3}));
}

TEST(MatchingSuperpixels, OddSizeAndDownsampleOne) {
  // Labels must cover every pixel of an odd-sized image, 0..count-1 all used.
  cv::Mat img(37, 23, CV_8UC3, cv::Scalar(50, 60, 70));
  img(cv::Rect(0, 0, 11, 37)).setTo(cv::Scalar(200, 200, 40));
  for (int ds : {1, 2, 3}) {
    msstereo::SegmentationConfig config;
    config.downsample = ds;
    const Superpixels sp = msstereo::meanShiftSuperpixels(img, config);
    ASSERT_EQ(sp.labels.size(), img.size());
    ASSERT_GE(sp.count, 2);
    std::vector<int> used(sp.count, 0);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const int l = sp.labels.at<int>(y, x);
        ASSERT_GE(l, 0);
        ASSERT_LT(l, sp.count);
        used[l] = 1;
      }
    for (int l = 0; l < sp.count; ++l) EXPECT_TRUE(used[l]) << "label " << l << " unused";
    EXPECT_NE(sp.labels.at<int>(18, 2), sp.labels.at<int>(18, 20));
  }
}

TEST(MatchingSuperpixelStats, HandComputedTinyImage) {
  // Labels:        Colours (BGR):
  //  0 0 1 1 3      red red green green blue
  //  0 0 1 2 3      red red green' grey blue
  //  4 4 4 2 3      yel yel yel grey blue        green' = (0,195,0)
  Superpixels sp;
  sp.count = 5;
  sp.labels = (cv::Mat_<int>(3, 5) << 0, 0, 1, 1, 3, 0, 0, 1, 2, 3, 4, 4, 4, 2, 3);
  const cv::Vec3b red(0, 0, 255), green(0, 255, 0), green2(0, 195, 0), blue(255, 0, 0),
      grey(128, 128, 128), yellow(0, 255, 255);
  cv::Mat img(3, 5, CV_8UC3);
  const cv::Vec3b colours[3][5] = {{red, red, green, green, blue},
                                   {red, red, green2, grey, blue},
                                   {yellow, yellow, yellow, grey, blue}};
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) img.at<cv::Vec3b>(y, x) = colours[y][x];
  const SuperpixelStats s = msstereo::computeSuperpixelStats(sp, img);

  EXPECT_EQ(s.pixel_count, (std::vector<int>{4, 3, 2, 3, 3}));
  const cv::Vec3f means[5] = {cv::Vec3f(0, 0, 255), cv::Vec3f(0, 235, 0), cv::Vec3f(128, 128, 128),
                              cv::Vec3f(255, 0, 0), cv::Vec3f(0, 255, 255)};
  for (int k = 0; k < 5; ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.mean_bgr[k][c], means[k][c], 1e-3) << k << "," << c;
  // Green channel of label 1: 255, 255, 195 -> mean 235, variance (400+400+1600)/3 = 800; the
  // other channels 0; mean of the three variances 800/3.
  EXPECT_NEAR(s.color_variance[1], 800.0 / 3.0, 1e-2);
  for (int k : {0, 2, 3, 4}) EXPECT_NEAR(s.color_variance[k], 0.0, 1e-3) << k;

  auto hueDistance = [](double a, double b) {
    const double d = std::fabs(a - b);
    return std::min(d, 360.0 - d);
  };
  EXPECT_LT(hueDistance(s.mean_hue[0], 0.0), 1.5) << s.mean_hue[0];
  EXPECT_LT(hueDistance(s.mean_hue[1], 120.0), 1.5) << s.mean_hue[1];
  EXPECT_LT(hueDistance(s.mean_hue[3], 240.0), 1.5) << s.mean_hue[3];
  EXPECT_LT(hueDistance(s.mean_hue[4], 60.0), 1.5) << s.mean_hue[4];
  for (int k = 0; k < 5; ++k) {
    EXPECT_GE(s.mean_hue[k], 0.f);
    EXPECT_LT(s.mean_hue[k], 360.f);
  }
  for (int k : {0, 1, 3, 4}) EXPECT_NEAR(s.hue_concentration[k], 1.0, 1e-3) << k;
  EXPECT_NEAR(s.hue_concentration[2], 0.0, 1e-6) << "grey has no hue";

  const std::vector<std::vector<int>> neighbours = {
      {1, 4}, {0, 2, 3, 4}, {1, 3, 4}, {1, 2}, {0, 1, 2}};
  ASSERT_EQ(s.neighbours.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(s.neighbours[k], neighbours[k]) << "label " << k;
    EXPECT_TRUE(std::is_sorted(s.neighbours[k].begin(), s.neighbours[k].end()));
    for (int j : s.neighbours[k]) {
      const auto& back = s.neighbours[j];
      EXPECT_TRUE(std::find(back.begin(), back.end(), k) != back.end()) << k << " <-> " << j;
    }
  }
}

TEST(MatchingSuperpixelStats, HueWrapsAround) {
  // Half the pixels at hue ~350 degrees, half at ~10: the circular mean is ~0, not 180.
  Superpixels sp;
  sp.count = 1;
  sp.labels = cv::Mat::zeros(1, 2, CV_32SC1);
  cv::Mat img(1, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = cv::Vec3b(43, 0, 255);  // red with a little blue: hue ~350
  img.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 43, 255);  // red with a little green: hue ~10
  const SuperpixelStats s = msstereo::computeSuperpixelStats(sp, img);
  const double h = s.mean_hue[0];
  EXPECT_LT(std::min(h, 360.0 - h), 1.5) << h;
  EXPECT_GT(s.hue_concentration[0], 0.9f);
}

// ---- superpixelDisparity / paintSuperpixelDisparity -------------------------------------------

namespace {

// 40x10: superpixel k covers columns 10k..10k+9.
Superpixels stripeSuperpixels() {
  Superpixels sp;
  sp.count = 4;
  sp.labels.create(10, 40, CV_32SC1);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) sp.labels.at<int>(y, x) = x / 10;
  return sp;
}

}  // namespace

TEST(MatchingSuperpixelDisparity, HistogramWinnerPerSuperpixel) {
  const Superpixels sp = stripeSuperpixels();
  CostVolume v;
  v.width = 40;
  v.height = 10;
  v.disparities = 17;
  v.cost.resize(40 * 10 * 17);
  const int centre[4] = {5, 12, 3, -1};
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) {
      const int k = x / 10;
      std::uint8_t* c = v.at(x, y);
      if (centre[k] < 0) {  // superpixel 3: every disparity outside the NIR image
        std::fill(c, c + 17, std::uint8_t{255});
        continue;
      }
      // 80 % of the pixels have their minimum at the centre, 10 % one below, 10 % one above.
      const int i = (y * 10 + x % 10) % 10;
      const int m = centre[k] + (i == 0 ? -1 : i == 1 ? 1 : 0);
      for (int d = 0; d < 17; ++d)
        c[d] = static_cast<std::uint8_t>(std::min(254, 10 + 15 * std::abs(d - m)));
    }
  cv::Mat invalid = cv::Mat::zeros(10, 40, CV_8UC1);
  invalid.colRange(20, 30).setTo(255);  // superpixel 2 is excluded
  const SuperpixelDisparity r =
      msstereo::superpixelDisparity(v, sp, invalid, msstereo::SuperpixelMatchConfig{});
  ASSERT_EQ(r.disparity.size(), 4u);
  ASSERT_EQ(r.confidence.size(), 4u);
  ASSERT_EQ(r.best_cost.size(), 4u);
  EXPECT_NEAR(r.disparity[0], 5.f, 0.5f);
  EXPECT_NEAR(r.disparity[1], 12.f, 0.5f);
  EXPECT_TRUE(std::isnan(r.disparity[2])) << "excluded superpixel";
  EXPECT_TRUE(std::isnan(r.disparity[3])) << "no disparity inside the NIR image";
  EXPECT_NEAR(r.best_cost[0], 10.f, 1e-4f);
  EXPECT_NEAR(r.best_cost[1], 10.f, 1e-4f);
  EXPECT_GE(r.confidence[0], 0.8f);
  EXPECT_LE(r.confidence[0], 1.f);
  EXPECT_FLOAT_EQ(r.confidence[2], 0.f);

  // Without the mask superpixel 2 gets its own value.
  const SuperpixelDisparity all =
      msstereo::superpixelDisparity(v, sp, cv::Mat(), msstereo::SuperpixelMatchConfig{});
  EXPECT_NEAR(all.disparity[2], 3.f, 0.5f);
  EXPECT_NEAR(all.disparity[0], r.disparity[0], 1e-6f);

  // Painting: superpixel values, NaN where the mask is set or there is no value.
  cv::Mat paint_mask = cv::Mat::zeros(10, 40, CV_8UC1);
  paint_mask.at<std::uint8_t>(4, 3) = 255;
  const cv::Mat painted = msstereo::paintSuperpixelDisparity(all, sp, paint_mask);
  ASSERT_EQ(painted.type(), CV_32FC1);
  ASSERT_EQ(painted.size(), sp.labels.size());
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) {
      const float p = painted.at<float>(y, x);
      const float expected = (y == 4 && x == 3) ? kNaN : all.disparity[x / 10];
      if (std::isnan(expected))
        EXPECT_TRUE(std::isnan(p)) << x << "," << y;
      else
        EXPECT_FLOAT_EQ(p, expected) << x << "," << y;
    }
}

TEST(MatchingSuperpixelDisparity, LowSupportGivesNoValue) {
  // Every pixel of the single superpixel votes for a different disparity: no bin reaches
  // min_support, so there is no value.
  Superpixels sp;
  sp.count = 1;
  sp.labels = cv::Mat::zeros(1, 20, CV_32SC1);
  CostVolume v;
  v.width = 20;
  v.height = 1;
  v.disparities = 20;
  v.cost.resize(20 * 20);
  for (int x = 0; x < 20; ++x)
    for (int d = 0; d < 20; ++d) v.at(x, 0)[d] = static_cast<std::uint8_t>(d == x ? 10 : 200);
  msstereo::SuperpixelMatchConfig config;
  config.histogram_bins = 20;  // bins one disparity wide: best bin holds 1 of 20 = 5 %
  const SuperpixelDisparity r = msstereo::superpixelDisparity(v, sp, cv::Mat(), config);
  EXPECT_TRUE(std::isnan(r.disparity[0]));
  EXPECT_NEAR(r.confidence[0], 0.05f, 1e-6f);
  config.min_support = 0.05;
  EXPECT_FALSE(std::isnan(msstereo::superpixelDisparity(v, sp, cv::Mat(), config).disparity[0]));
}

// ---- Refinements ----------------------------------------------------------------------------

namespace {

// Hand-made statistics: superpixel 0 in the middle, neighbours 1..4 around it.
SuperpixelStats starStats(int centre_pixels, int other_pixels) {
  SuperpixelStats s;
  s.pixel_count = {centre_pixels, other_pixels, other_pixels, other_pixels, other_pixels};
  s.mean_bgr.assign(5, cv::Vec3f(100, 100, 100));
  s.color_variance.assign(5, 50.f);
  s.mean_hue.assign(5, 0.f);
  s.hue_concentration.assign(5, 0.f);
  s.neighbours = {{1, 2, 3, 4}, {0}, {0}, {0}, {0}};
  return s;
}

SuperpixelDisparity makeDisparity(std::vector<float> d, float best_cost) {
  SuperpixelDisparity r;
  r.confidence.assign(d.size(), 1.f);
  r.best_cost.assign(d.size(), best_cost);
  r.disparity = std::move(d);
  return r;
}

}  // namespace

TEST(MatchingRefineVoting, OutlierTakesAgreeingNeighboursValue) {
  const SuperpixelStats s = starStats(100, 100);
  const SuperpixelDisparity in = makeDisparity({20.f, 10.f, 10.5f, 9.8f, 10.2f}, 30.f);
  const SuperpixelDisparity out = msstereo::refineByVoting(in, s, msstereo::RefineVoteConfig{});
  ASSERT_EQ(out.disparity.size(), 5u);
  // Support of 10 (within 1.5): all four neighbours, weighted mean 10.125.
  EXPECT_NEAR(out.disparity[0], 10.125f, 1e-4f);
  // The neighbours agree with half of their votes (own + the outlier): unchanged.
  for (int k = 1; k < 5; ++k) EXPECT_FLOAT_EQ(out.disparity[k], in.disparity[k]) << k;
}

TEST(MatchingRefineVoting, MissingValueIsFilledFromSimilarNeighbours) {
  const SuperpixelStats s = starStats(100, 100);
  const SuperpixelDisparity in = makeDisparity({kNaN, 10.f, 10.5f, 9.8f, 10.2f}, 30.f);
  const SuperpixelDisparity out = msstereo::refineByVoting(in, s, msstereo::RefineVoteConfig{});
  EXPECT_NEAR(out.disparity[0], 10.125f, 1e-4f);
}

TEST(MatchingRefineVoting, DissimilarNeighboursDoNotVote) {
  SuperpixelStats s = starStats(100, 100);
  for (int k = 1; k < 5; ++k) s.mean_bgr[k] = cv::Vec3f(100, 200, 100);  // colour distance 100
  const SuperpixelDisparity in = makeDisparity({20.f, 10.f, 10.5f, 9.8f, 10.2f}, 30.f);
  SuperpixelDisparity out = msstereo::refineByVoting(in, s, msstereo::RefineVoteConfig{});
  EXPECT_FLOAT_EQ(out.disparity[0], 20.f);

  // Same colour, but a variance 10x larger: not similar either (variance_ratio 3).
  s = starStats(100, 100);
  for (int k = 1; k < 5; ++k) s.color_variance[k] = 500.f;
  out = msstereo::refineByVoting(in, s, msstereo::RefineVoteConfig{});
  EXPECT_FLOAT_EQ(out.disparity[0], 20.f);

  // Zero iterations: unchanged.
  msstereo::RefineVoteConfig none;
  none.iterations = 0;
  out = msstereo::refineByVoting(in, starStats(100, 100), none);
  EXPECT_FLOAT_EQ(out.disparity[0], 20.f);
}

namespace {

// Superpixel 0 (10 pixels) inside a ring of four large ones (1000 pixels each) that form one
// cluster; colour distances from 0: 30, 20, 10, 40 (3 is the most similar).
SuperpixelStats ringStats() {
  SuperpixelStats s = starStats(10, 1000);
  s.mean_bgr = {cv::Vec3f(100, 100, 100), cv::Vec3f(130, 100, 100), cv::Vec3f(100, 120, 100),
                cv::Vec3f(100, 100, 110), cv::Vec3f(60, 100, 100)};
  s.neighbours = {{1, 2, 3, 4}, {0, 2, 4}, {0, 1, 3}, {0, 2, 4}, {0, 1, 3}};
  return s;
}

}  // namespace

TEST(MatchingRefineClusters, SmallClusterWithStepIsReplaced) {
  const SuperpixelStats s = ringStats();
  msstereo::RefineClusterConfig config;
  config.keep_confident_thin = false;
  const SuperpixelDisparity in = makeDisparity({30.f, 10.f, 10.5f, 11.f, 9.5f}, 20.f);
  const SuperpixelDisparity out = msstereo::refineClusters(in, s, config);
  // 10 of 4010 valid pixels < 0.004: eliminated, takes the most similar neighbour's (3) value.
  EXPECT_FLOAT_EQ(out.disparity[0], 11.f);
  EXPECT_FLOAT_EQ(out.confidence[0], 0.5f);
  for (int k = 1; k < 5; ++k) EXPECT_FLOAT_EQ(out.disparity[k], in.disparity[k]) << k;
}

TEST(MatchingRefineClusters, ConfidentThinClusterIsKept) {
  const SuperpixelStats s = ringStats();
  msstereo::RefineClusterConfig config;
  config.keep_confident_thin = true;
  // best_cost 20 < 0.25 * 255: matches well, kept.
  SuperpixelDisparity in = makeDisparity({30.f, 10.f, 10.5f, 11.f, 9.5f}, 20.f);
  EXPECT_FLOAT_EQ(msstereo::refineClusters(in, s, config).disparity[0], 30.f);
  // A poor match is still eliminated.
  in.best_cost[0] = 200.f;
  EXPECT_FLOAT_EQ(msstereo::refineClusters(in, s, config).disparity[0], 11.f);
}

TEST(MatchingRefineClusters, NoSimilarNeighbourGivesNoValue) {
  SuperpixelStats s = ringStats();
  s.mean_bgr[0] = cv::Vec3f(200, 200, 200);  // far from every neighbour
  msstereo::RefineClusterConfig config;
  config.keep_confident_thin = false;
  const SuperpixelDisparity in = makeDisparity({30.f, 10.f, 10.5f, 11.f, 9.5f}, 20.f);
  const SuperpixelDisparity out = msstereo::refineClusters(in, s, config);
  EXPECT_TRUE(std::isnan(out.disparity[0]));
  EXPECT_FLOAT_EQ(out.confidence[0], 0.f);
}

TEST(MatchingRefineClusters, SmoothOrLargeOrDisabledIsUnchanged) {
  const SuperpixelStats s = ringStats();
  msstereo::RefineClusterConfig config;
  config.keep_confident_thin = false;
  // No step above the threshold: one cluster, nothing small.
  SuperpixelDisparity in = makeDisparity({12.f, 10.f, 10.5f, 11.f, 9.5f}, 20.f);
  EXPECT_FLOAT_EQ(msstereo::refineClusters(in, s, config).disparity[0], 12.f);
  // A step, but the cluster is big enough (fraction 0.001: limit 4.01 pixels).
  in.disparity[0] = 30.f;
  config.max_cluster_fraction = 0.001;
  EXPECT_FLOAT_EQ(msstereo::refineClusters(in, s, config).disparity[0], 30.f);
  // Disabled.
  config.max_cluster_fraction = 0.004;
  config.enabled = false;
  EXPECT_FLOAT_EQ(msstereo::refineClusters(in, s, config).disparity[0], 30.f);
}
