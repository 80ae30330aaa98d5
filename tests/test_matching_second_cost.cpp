// Matcher v2's second cost: the census and the self-similarity descriptor of hand-built patches,
// their invariance to a monotone remap of one image (census) and to an inverted one (census of
// gradient magnitudes, self-similarity), the row-parallel transforms and the fusion into the cost
// volume against plain nested loops on random odd-sized inputs. Core only (no image files):
// tools/cross_test.sh runs it under qemu. Real data: test_second_cost_real_data.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/matching.hpp"
#include "test_cost_volumes.hpp"

using msstereo::CostVolume;
using msstereo::DescriptorImage;

namespace {

// The obvious census: clamp every neighbour's coordinates to the image.
template <class T>
DescriptorImage naiveCensus(const cv::Mat& img, int rx, int ry) {
  DescriptorImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.bits.assign(static_cast<std::size_t>(img.cols) * img.rows, 0);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      std::uint64_t b = 0;
      int bit = 0;
      for (int dy = -ry; dy <= ry; ++dy)
        for (int dx = -rx; dx <= rx; ++dx) {
          if (!dx && !dy) continue;
          const int yy = std::clamp(y + dy, 0, img.rows - 1);
          const int xx = std::clamp(x + dx, 0, img.cols - 1);
          if (img.at<T>(yy, xx) < img.at<T>(y, x)) b |= std::uint64_t{1} << bit;
          ++bit;
        }
      out.bits[static_cast<std::size_t>(y) * img.cols + x] = b;
    }
  return out;
}

// The obvious self-similarity descriptor: every sum S_k from its box, coordinates clamped.
DescriptorImage naiveSelfSimilarity(const cv::Mat& img, int radius, int box) {
  const auto off = msstereo::selfSimilarityOffsets(radius);
  auto at = [&](int x, int y) {
    return int(
        img.at<std::uint8_t>(std::clamp(y, 0, img.rows - 1), std::clamp(x, 0, img.cols - 1)));
  };
  DescriptorImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.bits.assign(static_cast<std::size_t>(img.cols) * img.rows, 0);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      std::array<int, 16> sum{};
      for (int k = 0; k < 16; ++k)
        for (int dy = -box; dy <= box; ++dy)
          for (int dx = -box; dx <= box; ++dx) {
            const int qx = x + dx, qy = y + dy;
            sum[k] += std::abs(at(qx, qy) - at(qx + off[k].x, qy + off[k].y));
          }
      std::uint64_t b = 0;
      for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 4; ++j)
          if (sum[k] < sum[(k + j + 1) % 16]) b |= std::uint64_t{1} << (4 * k + j);
      out.bits[static_cast<std::size_t>(y) * img.cols + x] = b;
    }
  return out;
}

// Same size and every word equal; `what` names the case in the failure message.
void expectSameDescriptors(const DescriptorImage& fast, const DescriptorImage& ref,
                           const std::string& what) {
  ASSERT_EQ(fast.width, ref.width) << what;
  ASSERT_EQ(fast.height, ref.height) << what;
  ASSERT_EQ(fast.bits.size(), ref.bits.size()) << what;
  for (std::size_t i = 0; i < ref.bits.size(); ++i)
    ASSERT_EQ(fast.bits[i], ref.bits[i]) << what << " @" << i;
}

cv::Mat randomImage(int w, int h, int type, cv::RNG& rng) {
  cv::Mat m(h, w, type);
  rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_8UC1 ? 256 : 4096);
  return m;
}

}  // namespace

// Winner-takes-all over disparities 0..15 on the Hamming distance of two descriptor images: more
// than 90 % of the pixels in `area` (left-image coordinates) must find `shift`.
static void expectWinnersFindShift(const DescriptorImage& l, const DescriptorImage& r, int shift,
                                   const cv::Rect& area) {
  int hits = 0, total = 0;
  for (int y = area.y; y < area.y + area.height; ++y)
    for (int x = area.x; x < area.x + area.width; ++x) {
      int best = -1, best_h = 65;
      for (int d = 0; d <= 15; ++d) {
        const int h = __builtin_popcountll(l.at(x, y) ^ r.at(x - d, y));
        if (h < best_h) best_h = h, best = d;
      }
      hits += best == shift;
      ++total;
    }
  EXPECT_GT(hits, 0.9 * total) << hits << " of " << total;
}

TEST(MatchingSecondCostCensus, KnownPatch) {
  // 3x3 window on a 3x3 image: neighbours in row-major order, centre 50 skipped.
  const cv::Mat img = (cv::Mat_<std::uint8_t>(3, 3) << 10, 60, 50, 49, 50, 51, 90, 0, 50);
  DescriptorImage c;
  msstereo::censusTransform(img, 1, 1, c);
  EXPECT_EQ(msstereo::censusBits(1, 1), 8);
  // Neighbours 10 60 50 49 | 51 90 0 50: darker than 50 are #0 (10), #3 (49), #6 (0).
  EXPECT_EQ(c.at(1, 1), (1u << 0) | (1u << 3) | (1u << 6));
  // Corner (0,0) = 10: the window clamps to (10 10 60)(10 . 60)(49 49 50): nothing darker.
  EXPECT_EQ(c.at(0, 0), 0u);
  // (1,2) = 0: nothing is darker than 0.
  EXPECT_EQ(c.at(1, 2), 0u);
  // (1,0) = 60: the window clamps to (10 60 50)(10 . 50)(49 50 51): all darker but #1 (60).
  EXPECT_EQ(c.at(1, 0), 0xFFu & ~(1u << 1));
}

TEST(MatchingSecondCostCensus, EqualsNaiveLoopsOnRandomOddSizes) {
  cv::RNG rng(11);
  for (const int type : {CV_8UC1, CV_16UC1})
    for (const auto& [w, h, rx, ry] : {std::array<int, 4>{37, 23, 4, 3},
                                       {61, 9, 3, 4},
                                       {5, 7, 4, 3},
                                       {129, 31, 1, 1},
                                       {3, 3, 3, 3}}) {
      const cv::Mat img = randomImage(w, h, type, rng);
      DescriptorImage fast;
      msstereo::censusTransform(img, rx, ry, fast);
      const DescriptorImage ref = type == CV_8UC1 ? naiveCensus<std::uint8_t>(img, rx, ry)
                                                  : naiveCensus<std::uint16_t>(img, rx, ry);
      expectSameDescriptors(fast, ref,
                            std::to_string(w) + "x" + std::to_string(h) + " r " +
                                std::to_string(rx) + "," + std::to_string(ry));
    }
  // A reused output of another size is resized, not read.
  DescriptorImage reused;
  msstereo::censusTransform(randomImage(40, 40, CV_8UC1, rng), 2, 2, reused);
  const cv::Mat small = randomImage(9, 5, CV_8UC1, rng);
  msstereo::censusTransform(small, 2, 2, reused);
  EXPECT_EQ(reused.bits, naiveCensus<std::uint8_t>(small, 2, 2).bits);
}

TEST(MatchingSecondCostCensus, RejectsBadWindowAndType) {
  DescriptorImage c;
  const cv::Mat img(8, 8, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(msstereo::censusTransform(img, 4, 4, c), std::invalid_argument);  // 80 bits
  EXPECT_THROW(msstereo::censusTransform(img, 0, 0, c), std::invalid_argument);  // none
  EXPECT_THROW(msstereo::censusTransform(cv::Mat(8, 8, CV_32FC1), 1, 1, c), std::invalid_argument);
}

TEST(MatchingSecondCostCensus, InvariantToMonotoneRemapNotToInversion) {
  cv::RNG rng(5);
  const cv::Mat img = randomImage(47, 29, CV_8UC1, rng);
  // A strictly increasing, strongly non-linear map into 16 bits (a different band response).
  cv::Mat remapped(img.size(), CV_16UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int v = img.at<std::uint8_t>(y, x);
      remapped.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v * v + v);
    }
  DescriptorImage a, b, inv;
  msstereo::censusTransform(img, 4, 3, a);
  msstereo::censusTransform(remapped, 4, 3, b);
  EXPECT_EQ(a.bits, b.bits);
  // Intensity census is not inversion-invariant (why the default is the gradient's census)...
  msstereo::censusTransform(cv::Scalar(255) - img, 4, 3, inv);
  EXPECT_NE(a.bits, inv.bits);
  // ...the gradient magnitude is the same for an image and its inverse, so its census is too.
  const cv::Mat g = msstereo::gradientMagnitude(img);
  const cv::Mat gi = msstereo::gradientMagnitude(cv::Scalar(255) - img);
  ASSERT_EQ(g.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(g != gi), 0);
  EXPECT_GT(cv::countNonZero(g), g.total() / 2);  // and it is not trivially zero
}

TEST(MatchingSecondCostFusion, FusedCostFormula) {
  // weight 0: the descriptor cost unchanged; weight 1: the census distance on the 0..255 scale.
  const auto none = msstereo::binaryCostBlend(0.0, 62);
  const auto all = msstereo::binaryCostBlend(1.0, 51);  // 255 / 51 = 5 exactly
  const auto half = msstereo::binaryCostBlend(0.5, 62);
  for (int c = 0; c <= 254; ++c) EXPECT_EQ(msstereo::fusedBinaryCost(c, 17, none), c);
  EXPECT_EQ(msstereo::fusedBinaryCost(200, 0, all), 0);
  EXPECT_EQ(msstereo::fusedBinaryCost(0, 31, all), 155);     // 31 * 5
  EXPECT_EQ(msstereo::fusedBinaryCost(0, 51, all), 254);     // 255 capped below kMaxCost
  EXPECT_EQ(msstereo::fusedBinaryCost(100, 31, half), 114);  // (100 + 127.5) / 2 = 113.75
  EXPECT_EQ(msstereo::fusedBinaryCost(255, 62, half), 254);
}

TEST(MatchingSecondCostFusion, EqualsScalarLoopsOnRandomOddSizes) {
  cv::RNG rng(3);
  for (const bool rgb_is_left : {true, false})
    for (const auto& [w, h, nd] :
         {std::array<int, 3>{37, 11, 13}, {9, 5, 17}, {63, 7, 33}, {101, 3, 1}}) {
      DescriptorImage ref, other;
      msstereo::censusTransform(randomImage(w, h, CV_8UC1, rng), 4, 3, ref);
      msstereo::censusTransform(randomImage(w, h, CV_8UC1, rng), 4, 3, other);
      // Inside the other image the costs are random 0..255; outside they are kMaxCost, as
      // prematchCosts writes them.
      CostVolume v = msstereo::test::randomVolume(w, h, nd, rng, 0.05);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int d = 0; d < nd; ++d) {
            const int xo = rgb_is_left ? x - d : x + d;
            if (xo < 0 || xo >= w) v.at(x, y)[d] = CostVolume::kMaxCost;
          }
      const CostVolume before = v;
      const double weight = rng.uniform(0.0, 1.0);
      msstereo::fuseBinaryCosts(ref, other, 62, weight, rgb_is_left, v);
      const auto blend = msstereo::binaryCostBlend(weight, 62);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int d = 0; d < nd; ++d) {
            const int xo = rgb_is_left ? x - d : x + d;
            int expect = CostVolume::kMaxCost;
            if (xo >= 0 && xo < w) {
              const std::uint64_t diff = ref.at(x, y) ^ other.at(xo, y);
              expect = msstereo::fusedBinaryCost(
                  before.at(x, y)[d], static_cast<std::uint32_t>(__builtin_popcountll(diff)),
                  blend);
            }
            ASSERT_EQ(v.at(x, y)[d], expect) << w << "x" << h << " x " << x << " y " << y << " d "
                                             << d << " left " << rgb_is_left;
          }
    }
  CostVolume wrong = msstereo::test::randomVolume(5, 5, 3, rng, 0.0);
  DescriptorImage c;
  msstereo::censusTransform(randomImage(6, 5, CV_8UC1, rng), 1, 1, c);
  EXPECT_THROW(msstereo::fuseBinaryCosts(c, c, 8, 0.5, true, wrong), std::invalid_argument);
}

// Random descriptor words with `bits` meaningful bits (the rest zero, as census leaves them).
static DescriptorImage randomDescriptors(int w, int h, int bits, cv::RNG& rng) {
  DescriptorImage out;
  out.width = w;
  out.height = h;
  out.bits.resize(static_cast<std::size_t>(w) * h);
  const std::uint64_t mask = bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
  for (auto& b : out.bits) b = ((static_cast<std::uint64_t>(rng.next()) << 32) | rng.next()) & mask;
  return out;
}

// The six inputs of fusedPrematchCosts, random: both views' local, area and second descriptors
// (the second with `bits` meaningful bits).
struct PrematchInputs {
  DescriptorImage rl, ra, ol, oa, rs, os;
  PrematchInputs(int w, int h, int bits, cv::RNG& rng)
      : rl(randomDescriptors(w, h, 64, rng)),
        ra(randomDescriptors(w, h, 64, rng)),
        ol(randomDescriptors(w, h, 64, rng)),
        oa(randomDescriptors(w, h, 64, rng)),
        rs(randomDescriptors(w, h, bits, rng)),
        os(randomDescriptors(w, h, bits, rng)) {}
};

TEST(MatchingSecondCostFusion, OnePassEqualsPrematchThenFuse) {
  // fusedPrematchCosts against the two passes it replaces, every element, on odd sizes (also
  // more disparities than columns), both camera sides, random weights and descriptor lengths.
  cv::RNG rng(11);
  CostVolume fused;  // reused across sizes, as the pipeline reuses its volume
  for (const bool rgb_is_left : {true, false})
    for (const auto& [w, h, max_d, bits] : {std::array<int, 4>{37, 11, 12, 64},
                                            {9, 5, 16, 62},
                                            {63, 7, 32, 20},
                                            {101, 3, 0, 64},
                                            {131, 9, 100, 48},
                                            // whole blocks of 32 disparities, and many blocks
                                            {70, 5, 31, 64},
                                            {97, 4, 63, 33},
                                            {300, 2, 160, 64}}) {
      const PrematchInputs in(w, h, bits, rng);
      const auto& [rl, ra, ol, oa, rs, os] = in;
      const double local_weight = rng.uniform(0.0, 1.0), weight = rng.uniform(0.0, 1.0);
      CostVolume two_pass;
      msstereo::prematchCosts(rl, ra, ol, oa, max_d, local_weight, rgb_is_left, two_pass);
      msstereo::fuseBinaryCosts(rs, os, bits, weight, rgb_is_left, two_pass);
      msstereo::fusedPrematchCosts(rl, ra, ol, oa, rs, os, bits, weight, max_d, local_weight,
                                   rgb_is_left, fused);
      ASSERT_EQ(fused.width, w);
      ASSERT_EQ(fused.height, h);
      ASSERT_EQ(fused.disparities, max_d + 1);
      ASSERT_EQ(fused.cost.size(), two_pass.cost.size());
      for (std::size_t i = 0; i < fused.cost.size(); ++i)
        ASSERT_EQ(fused.cost[i], two_pass.cost[i])
            << w << "x" << h << " element " << i << " left " << rgb_is_left;
    }
  {
    // Distances near 64 saturate the blend at 254: the reference all zeros, the other view's
    // descriptors all ones or with a few bits set.
    PrematchInputs in(90, 4, 64, rng);
    auto& [rl, ra, ol, oa, rs, os] = in;
    for (DescriptorImage* ref : {&rl, &ra, &rs}) std::fill(ref->bits.begin(), ref->bits.end(), 0);
    for (DescriptorImage* other : {&ol, &oa, &os})
      for (std::uint64_t& bits : other->bits)
        bits = rng.uniform(0, 4) == 0 ? bits & 0x0101010101010101ull : ~0ull;
    for (const bool rgb_is_left : {true, false}) {
      CostVolume two_pass;
      msstereo::prematchCosts(rl, ra, ol, oa, 40, 0.3, rgb_is_left, two_pass);
      msstereo::fuseBinaryCosts(rs, os, 64, 0.6, rgb_is_left, two_pass);
      msstereo::fusedPrematchCosts(rl, ra, ol, oa, rs, os, 64, 0.6, 40, 0.3, rgb_is_left, fused);
      ASSERT_EQ(fused.cost.size(), two_pass.cost.size());
      int saturated = 0;
      for (std::size_t i = 0; i < fused.cost.size(); ++i) {
        ASSERT_EQ(fused.cost[i], two_pass.cost[i]) << "saturating case, element " << i;
        saturated += two_pass.cost[i] == 254;
      }
      EXPECT_GT(saturated, 1000);
    }
  }
  const DescriptorImage a = randomDescriptors(8, 4, 64, rng), b = randomDescriptors(7, 4, 64, rng);
  EXPECT_THROW(msstereo::fusedPrematchCosts(a, a, a, a, a, b, 64, 0.5, 3, 0.5, true, fused),
               std::invalid_argument);
  EXPECT_THROW(msstereo::fusedPrematchCosts(a, a, a, a, a, a, 65, 0.5, 3, 0.5, true, fused),
               std::invalid_argument);
  EXPECT_THROW(msstereo::fusedPrematchCosts(a, a, a, a, a, a, 64, 0.5, -1, 0.5, true, fused),
               std::invalid_argument);
}

TEST(MatchingSecondCostFusion, RowStepComputesItsRowsAndLeavesTheOthers) {
  // The colour model's bootstrap computes every fourth row only: those rows must equal the full
  // volume's element for element, every other row must keep what the volume held (a sentinel
  // here), on odd heights (the last computed row is the last row or not), both camera sides.
  cv::RNG rng(23);
  constexpr std::uint8_t kSentinel = 77;
  for (const bool rgb_is_left : {true, false})
    for (const auto& [w, h, max_d, step] : {std::array<int, 4>{37, 13, 12, 4},
                                            {41, 9, 20, 4},
                                            {23, 7, 5, 3},
                                            {19, 5, 30, 1},
                                            {17, 3, 8, 5}}) {
      const PrematchInputs in(w, h, 64, rng);
      const auto& [rl, ra, ol, oa, rs, os] = in;
      CostVolume full, sparse;
      msstereo::fusedPrematchCosts(rl, ra, ol, oa, rs, os, 64, 0.5, max_d, 0.4, rgb_is_left, full);
      sparse.width = w;
      sparse.height = h;
      sparse.disparities = max_d + 1;
      sparse.cost.assign(full.cost.size(), kSentinel);
      msstereo::fusedPrematchCosts(rl, ra, ol, oa, rs, os, 64, 0.5, max_d, 0.4, rgb_is_left, sparse,
                                   step);
      ASSERT_EQ(sparse.cost.size(), full.cost.size());
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int d = 0; d <= max_d; ++d)
            ASSERT_EQ(sparse.at(x, y)[d], y % step == 0 ? full.at(x, y)[d] : kSentinel)
                << w << "x" << h << " step " << step << " at " << x << "," << y << " d " << d
                << " left " << rgb_is_left;
    }
  const DescriptorImage a = randomDescriptors(8, 4, 64, rng);
  CostVolume out;
  EXPECT_THROW(msstereo::fusedPrematchCosts(a, a, a, a, a, a, 64, 0.5, 3, 0.5, true, out, 0),
               std::invalid_argument);
}

TEST(MatchingSecondCostCensus, GradientCensusFindsShiftAcrossInvertedContrast) {
  // The other view is the reference shifted by 6 px with its contrast inverted and squashed
  // (a band where the texture is dark that is bright here): the census of gradient magnitudes
  // still puts the least Hamming distance at the true disparity almost everywhere.
  cv::RNG rng(9);
  cv::Mat texture(41, 90, CV_8UC1);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::blur(texture, smooth, cv::Size(3, 3));
  const int shift = 6, w = 80;
  // RGB is the left view: its pixel x is the other view's pixel x - shift.
  const cv::Mat left = smooth(cv::Rect(0, 0, w, smooth.rows)).clone();
  cv::Mat right = smooth(cv::Rect(shift, 0, w, smooth.rows)).clone();
  right.convertTo(right, CV_8UC1, -0.6, 220.0);  // inverted, lower contrast
  DescriptorImage cl, cr;
  msstereo::censusTransform(msstereo::gradientMagnitude(left), 4, 3, cl);
  msstereo::censusTransform(msstereo::gradientMagnitude(right), 4, 3, cr);
  expectWinnersFindShift(cl, cr, shift, cv::Rect(20, 4, w - 5 - 20, left.rows - 8));
}

TEST(MatchingSecondCostSelfSimilarity, OffsetsAndKnownEdge) {
  const auto off = msstereo::selfSimilarityOffsets(3);
  EXPECT_EQ(off[0], cv::Point(3, 0));    // radius 3, 0 degrees
  EXPECT_EQ(off[1], cv::Point(6, 2));    // radius 6, 22.5 degrees
  EXPECT_EQ(off[2], cv::Point(2, 2));    // radius 3, 45 degrees
  EXPECT_EQ(off[15], cv::Point(6, -2));  // radius 6, 337.5 degrees
  // A vertical step 4 px to the right of the pixel (box 1x1): only the offsets reaching x + 4
  // (k = 1 and 15) see the other side, S_1 = S_15 = 200, all other S_k = 0. The bits set are
  // those of S_k = 0 < S_m = 200 with m = k + j + 1 (mod 16), j = 0..3.
  cv::Mat img(21, 30, CV_8UC1, cv::Scalar(0));
  img(cv::Rect(14, 0, 16, 21)).setTo(200);
  DescriptorImage d;
  msstereo::selfSimilarityDescriptors(img, 3, 0, d);
  std::uint64_t expect = 0;
  for (const int bit : {0, 47, 50, 53, 55, 56, 58}) expect |= std::uint64_t{1} << bit;
  EXPECT_EQ(d.at(10, 10), expect);
  EXPECT_EQ(d.at(3, 10), 0u);  // uniform around it: every S_k = 0, no bit
}

TEST(MatchingSecondCostSelfSimilarity, EqualsNaiveLoopsOnRandomOddSizes) {
  cv::RNG rng(21);
  const int threads = cv::getNumThreads();
  // The box sums run down each block of rows the threads get: 1 thread (one block) and 5 threads
  // (blocks starting inside the image) must agree with the loops.
  for (const int n : {1, 5}) {
    cv::setNumThreads(n);
    for (const auto& [w, h, r, b] : {std::array<int, 4>{37, 23, 3, 2},
                                     {61, 9, 2, 1},
                                     {5, 7, 3, 2},
                                     {29, 31, 1, 0},
                                     {13, 3, 4, 3},
                                     {41, 97, 3, 3}}) {
      const cv::Mat img = randomImage(w, h, CV_8UC1, rng);
      DescriptorImage fast;
      msstereo::selfSimilarityDescriptors(img, r, b, fast);
      const DescriptorImage ref = naiveSelfSimilarity(img, r, b);
      expectSameDescriptors(fast, ref,
                            std::to_string(w) + "x" + std::to_string(h) + " r " +
                                std::to_string(r) + " b " + std::to_string(b) + " threads " +
                                std::to_string(n));
    }
  }
  cv::setNumThreads(threads);
  DescriptorImage d;
  EXPECT_THROW(msstereo::selfSimilarityDescriptors(cv::Mat(9, 9, CV_16UC1), 3, 2, d),
               std::invalid_argument);
  EXPECT_THROW(msstereo::selfSimilarityDescriptors(cv::Mat(9, 9, CV_8UC1), 0, 2, d),
               std::invalid_argument);
  EXPECT_THROW(msstereo::selfSimilarityDescriptors(cv::Mat(9, 9, CV_8UC1), 3, 4, d),
               std::invalid_argument);
}

TEST(MatchingSecondCostSelfSimilarity, SameForInvertedImageAndFindsShiftAcrossInversion) {
  cv::RNG rng(13);
  cv::Mat texture(41, 90, CV_8UC1);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::blur(texture, smooth, cv::Size(3, 3));
  DescriptorImage a, inv;
  msstereo::selfSimilarityDescriptors(smooth, 3, 2, a);
  msstereo::selfSimilarityDescriptors(cv::Scalar(255) - smooth, 3, 2, inv);
  EXPECT_EQ(a.bits, inv.bits);
  // The other view: shifted by 5 px, inverted and squashed to 60 % contrast.
  const int shift = 5, w = 80;
  const cv::Mat left = smooth(cv::Rect(0, 0, w, smooth.rows)).clone();
  cv::Mat right = smooth(cv::Rect(shift, 0, w, smooth.rows)).clone();
  right.convertTo(right, CV_8UC1, -0.6, 220.0);
  DescriptorImage dl, dr;
  msstereo::selfSimilarityDescriptors(left, 3, 2, dl);
  msstereo::selfSimilarityDescriptors(right, 3, 2, dr);
  expectWinnersFindShift(dl, dr, shift, cv::Rect(24, 8, w - 8 - 24, left.rows - 16));
}
