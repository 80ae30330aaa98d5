// Matcher v2: the vectorised semi-global aggregation against its scalar reference (bit-exact on
// random odd-sized volumes), per-pixel winners in both views, the left-right check and the fusion
// with superpixel planes. Core only (no image files), so tools/cross_test.sh runs it under qemu;
// the real-data checks of the confidence are in test_confidence_real_data.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "test_cost_volumes.hpp"

using msstereo::CostVolume;
using msstereo::SemiGlobalParams;

using msstereo::test::randomVolume;
TEST(MatchingV2Sgm, VectorisedEqualsScalarReference) {
  cv::RNG rng(8128);
  struct Size {
    int w, h, nd;
  };
  // Disparity counts around the 16-lane width (1, 15, 16, 17, 33) and odd image sizes.
  for (const Size s : {Size{13, 9, 7}, Size{31, 17, 33}, Size{1, 1, 1}, Size{5, 1, 16},
                       Size{1, 6, 17}, Size{23, 19, 15}, Size{2, 3, 101},
                       // wide enough for a sweep's lines to be split between several threads,
                       // tall enough for many bands
                       Size{97, 61, 40}}) {
    const CostVolume v = randomVolume(s.w, s.h, s.nd, rng, 0.1);
    for (int channels : {0, 1, 2, 3, 4}) {
      cv::Mat guide;
      if (channels > 0) {
        guide.create(s.h, s.w, CV_8UC(channels));
        rng.fill(guide, cv::RNG::UNIFORM, 0, 256);
      }
      for (const SemiGlobalParams p :
           {SemiGlobalParams{40, 300, 8, 16}, SemiGlobalParams{40, 300, 4, 16},
            SemiGlobalParams{7, 7, 8, 0}, SemiGlobalParams{0, 4096, 8, 255},
            SemiGlobalParams{4096, 4096, 8, 1}, SemiGlobalParams{0, 0, 4, 0}}) {
        CostVolume fast, ref;
        msstereo::LargeBuffer<std::uint16_t> scratch;
        msstereo::aggregateSemiGlobal(v, p, guide, fast, scratch);
        msstereo::aggregateSemiGlobalReference(v, p, guide, ref);
        ASSERT_EQ(fast.width, s.w);
        ASSERT_EQ(fast.height, s.h);
        ASSERT_EQ(fast.disparities, s.nd);
        // The size Pipeline::prepare allocates is the size used.
        ASSERT_EQ(scratch.size(), msstereo::semiGlobalScratchSize(s.w, s.h, s.nd, p.paths));
        // In place: the input volume itself becomes the result.
        CostVolume in_place = v;
        msstereo::aggregateSemiGlobal(in_place, p, guide, in_place, scratch);
        ASSERT_EQ(fast.cost.size(), ref.cost.size());
        ASSERT_EQ(in_place.cost.size(), ref.cost.size());
        for (std::size_t i = 0; i < ref.cost.size(); ++i) {
          ASSERT_EQ(fast.cost[i], ref.cost[i])
              << s.w << "x" << s.h << "x" << s.nd << " paths " << p.paths << " P1 " << p.p1
              << " P2 " << p.p2 << " edge " << p.p2_edge << " guide channels " << channels
              << " at element " << i;
          ASSERT_EQ(in_place.cost[i], ref.cost[i])
              << "in place, " << s.w << "x" << s.h << "x" << s.nd << " paths " << p.paths << " P1 "
              << p.p1 << " P2 " << p.p2 << " edge " << p.p2_edge << " guide channels " << channels
              << " at element " << i;
        }
      }
    }
  }
}

// The scratch holds a band of rows and the checkpoints, not the sums of the whole volume: at the
// rig's 1280x1024 x 101 under an eighth of the 16-bit volume (265 MB), and it grows more slowly
// than the image.
TEST(MatchingV2Sgm, ScratchIsFarSmallerThanTheVolume) {
  for (int paths : {4, 8}) {
    const std::size_t volume = std::size_t{1280} * 1024 * 101;
    const std::size_t scratch = msstereo::semiGlobalScratchSize(1280, 1024, 101, paths);
    EXPECT_GT(scratch, 0u);
    EXPECT_LT(scratch, volume / 8) << paths << " paths";
    EXPECT_LT(msstereo::semiGlobalScratchSize(1280, 4096, 101, paths), 3 * scratch)
        << "4x the rows should take about 2x the scratch";
  }
  EXPECT_EQ(msstereo::semiGlobalScratchSize(0, 10, 5, 8), 0u);
}

TEST(MatchingV2Sgm, EdgeAwarePenaltyLetsDepthStepAtGuideEdge) {
  // Left half: strong evidence for d = 2; right half: weak evidence for d = 7 (a textured
  // foreground beside a weakly textured background); the guide has an edge where the costs
  // change. A constant, strong P2 carries d = 2 into the weak half (fattening); the edge-aware P2
  // lets the step happen at the edge.
  const int w = 40, h = 3, nd = 10, edge = 20;
  CostVolume v;
  v.width = w, v.height = h, v.disparities = nd;
  v.cost.assign(static_cast<std::size_t>(w) * h * nd, 50);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v.at(x, y)[x < edge ? 2 : 7] = x < edge ? 20 : 48;
  cv::Mat guide(h, w, CV_8UC1, cv::Scalar(40));
  guide.colRange(edge, w).setTo(200);
  auto stepErrors = [&](int p2_edge) {
    CostVolume out;
    msstereo::LargeBuffer<std::uint16_t> scratch;
    msstereo::aggregateSemiGlobal(v, SemiGlobalParams{5, 400, 8, p2_edge}, guide, out, scratch);
    int wrong = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = out.at(x, y);
        const int best = static_cast<int>(std::min_element(c, c + nd) - c);
        wrong += best != (x < edge ? 2 : 7);
      }
    return wrong;
  };
  const int with_edges = stepErrors(8), constant = stepErrors(0);
  EXPECT_LE(with_edges, h) << "at most one column off the edge";
  EXPECT_GE(constant, 4 * h) << "the constant P2 should fatten the strong side (else the test "
                                "is void); edge-aware: "
                             << with_edges;
}

TEST(MatchingV2Sgm, ThinStripBetweenTwoBordersKeepsItsDisparity) {
  // A rod 3 px wide (d = 7, weak evidence, as a thin object's windows are mostly background) in
  // front of a background at d = 2 with strong evidence; the guide marks the rod's two borders.
  // With P2 at both borders the background wins the rod; with P1 there the rod keeps d = 7.
  const int w = 41, h = 5, nd = 10, x0 = 19, x1 = 22;
  CostVolume v;
  v.width = w, v.height = h, v.disparities = nd;
  v.cost.assign(static_cast<std::size_t>(w) * h * nd, 60);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool rod = x >= x0 && x < x1;
      v.at(x, y)[rod ? 7 : 2] = rod ? 40 : 10;
    }
  cv::Mat guide(h, w, CV_8UC3, cv::Scalar(60, 90, 40));
  guide.colRange(x0, x1).setTo(cv::Scalar(140, 140, 140));  // largest channel step 100
  auto rodPixelsKept = [&](int p2_edge) {
    CostVolume out;
    msstereo::LargeBuffer<std::uint16_t> scratch;
    msstereo::aggregateSemiGlobal(v, SemiGlobalParams{10, 200, 8, p2_edge}, guide, out, scratch);
    int kept = 0;
    for (int y = 0; y < h; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::uint8_t* c = out.at(x, y);
        kept += std::min_element(c, c + nd) - c == 7;
      }
    return kept;
  };
  EXPECT_EQ(rodPixelsKept(48), 3 * h) << "a border step (100 >= 48) costs P1";
  EXPECT_EQ(rodPixelsKept(0), 0) << "constant P2 must erase the rod, else the test is void";
  EXPECT_EQ(rodPixelsKept(101), 0) << "a step below the threshold is texture and costs the full P2";
}

TEST(MatchingV2Sgm, StepsBelowTheBorderThresholdCostTheFullP2) {
  // Texture inside a surface: guide differences up to p2_edge - 1 aggregate exactly as with a
  // constant P2 (the old law, P2 * e / (e + g), shrank P2 at every difference).
  const int w = 23, h = 9, nd = 7;
  CostVolume v;
  v.width = w, v.height = h, v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  cv::RNG rng(7);
  for (std::uint8_t& c : v.cost) c = static_cast<std::uint8_t>(rng.uniform(0, 256));
  cv::Mat guide(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      guide.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x * 7 + y * 13) % 40);
  CostVolume with_guide, constant;
  msstereo::LargeBuffer<std::uint16_t> scratch;
  msstereo::aggregateSemiGlobal(v, SemiGlobalParams{8, 90, 8, 40}, guide, with_guide, scratch);
  msstereo::aggregateSemiGlobal(v, SemiGlobalParams{8, 90, 8, 0}, guide, constant, scratch);
  ASSERT_EQ(with_guide.cost.size(), constant.cost.size());
  EXPECT_TRUE(std::equal(constant.cost.begin(), constant.cost.end(), with_guide.cost.begin()));
  guide.at<std::uint8_t>(4, 11) = 200;  // one border: now the two must differ near it
  msstereo::aggregateSemiGlobal(v, SemiGlobalParams{8, 90, 8, 40}, guide, with_guide, scratch);
  EXPECT_FALSE(std::equal(constant.cost.begin(), constant.cost.end(), with_guide.cost.begin()));
  // A difference of exactly p2_edge is a border too: (4, 11) 40 above its left neighbour (2), and
  // less than 40 from its other neighbours (16, 36, 22).
  guide.at<std::uint8_t>(4, 11) = 42;
  ASSERT_EQ(guide.at<std::uint8_t>(4, 10), 2);
  msstereo::aggregateSemiGlobal(v, SemiGlobalParams{8, 90, 8, 40}, guide, with_guide, scratch);
  EXPECT_FALSE(std::equal(constant.cost.begin(), constant.cost.end(), with_guide.cost.begin()));
}

TEST(MatchingV2Winners, BothViewsAndLeftRightCheck) {
  // A volume whose costs are those of a scene at constant disparity 3 (RGB left), except one
  // pixel whose winner is made inconsistent.
  const int w = 24, h = 3, nd = 8, s = 3;
  CostVolume v;
  v.width = w, v.height = h, v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int d = 0; d < nd; ++d)
        v.at(x, y)[d] = d > x ? 255 : static_cast<std::uint8_t>(d == s ? 10 : 100 + 5 * d);
  v.at(12, 1)[6] = 5;  // pixel (12,1) now prefers d = 6 ...
  v.at(9, 1)[3] = 2;   // ... but NIR pixel 6 matches reference pixel 9 better: inconsistent
  const msstereo::PixelWinners win = msstereo::pixelWinners(v, true);
  EXPECT_EQ(win.disparity.at<short>(1, 12), 6);
  EXPECT_EQ(win.disparity.at<short>(0, 12), 3);
  EXPECT_EQ(win.disparity.at<short>(0, 0), 0);  // only d = 0 is inside the NIR image
  // Margin of a clean pixel: second-best outside +-1 of 3 is d = 0 (100) or, for x >= 5, d = 5.
  EXPECT_NEAR(win.margin.at<float>(0, 12), (100.f - 10.f) / 100.f, 1e-6);
  // The NIR view: pixel xo sees reference pixel xo + d; its winner is 3 where xo + 3 < w.
  for (int xo = 0; xo + s < w; ++xo)
    if (xo != 12 - s) EXPECT_EQ(win.other_disparity.at<short>(0, xo), s) << xo;
  const cv::Mat ok = msstereo::leftRightConsistent(win, true, 1);
  EXPECT_EQ(ok.at<std::uint8_t>(0, 12), 255);
  EXPECT_EQ(ok.at<std::uint8_t>(1, 12), 0);
  // RGB right: the NIR pixel is at x + d; the same costs read the other way round.
  const msstereo::PixelWinners right = msstereo::pixelWinners(v, false);
  EXPECT_EQ(right.disparity.at<short>(2, 10), 3);
}

TEST(MatchingV2Winners, OtherViewEqualsDiagonalScanOnRandomVolumes) {
  // The other view's winner from its definition: least cost along the diagonal, first of equal.
  cv::RNG rng(4242);
  for (const bool left : {true, false})
    for (const int nd : {1, 5, 17}) {
      CostVolume v = randomVolume(29, 7, nd, rng, 0.2);
      for (auto& c : v.cost) c = static_cast<std::uint8_t>(c == 255 ? 255 : c % 16 * 16);  // ties
      const msstereo::PixelWinners win = msstereo::pixelWinners(v, left);
      for (int y = 0; y < v.height; ++y)
        for (int xo = 0; xo < v.width; ++xo) {
          int best = -1, best_cost = CostVolume::kMaxCost;
          for (int d = 0; d < nd; ++d) {
            const int xr = left ? xo + d : xo - d;
            if (xr < 0 || xr >= v.width) break;
            if (v.at(xr, y)[d] < best_cost) best_cost = v.at(xr, y)[d], best = d;
          }
          ASSERT_EQ(win.other_disparity.at<short>(y, xo), best)
              << (left ? "left" : "right") << " nd " << nd << " at " << xo << "," << y;
        }
    }
}

TEST(MatchingV2Fuse, ReliablePixelsKeptPlaneFillsTheRest) {
  // One superpixel covering a slanted plane d = 10 + 0.25 x; every third column unreliable (its
  // winner wrong and left-right inconsistent); a 3-px-wide "post" at d = 30 that is reliable.
  const int w = 40, h = 12;
  msstereo::PixelWinners win;
  win.disparity.create(h, w, CV_16SC1);
  win.margin = cv::Mat(h, w, CV_32FC1, cv::Scalar(0.4f));
  cv::Mat consistent(h, w, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool post = x >= 20 && x < 23;
      win.disparity.at<short>(y, x) = static_cast<short>(post ? 30 : std::lround(10 + 0.25 * x));
      if (x % 3 == 0 && !post) {
        win.disparity.at<short>(y, x) = 50;
        consistent.at<std::uint8_t>(y, x) = 0;
      }
    }
  msstereo::Superpixels sp;
  sp.labels = cv::Mat(h, w, CV_32SC1, cv::Scalar(0));
  sp.count = 1;
  msstereo::SuperpixelDisparity fallback;
  fallback.disparity = {12.f};
  fallback.confidence = {1.f};
  msstereo::PixelMatchConfig config;
  const msstereo::FusedDisparity f =
      msstereo::fuseDisparity(win, consistent, sp, fallback, cv::Mat(), config);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = f.disparity.at<float>(y, x), c = f.confidence.at<float>(y, x);
      ASSERT_TRUE(std::isfinite(d) && c >= 0.f && c <= 1.f) << x << "," << y;
      if (x >= 20 && x < 23) {
        EXPECT_EQ(d, 30.f) << "the reliable post must keep its own disparity";
      } else if (x % 3 == 0) {
        EXPECT_NEAR(d, 10 + 0.25 * x, 0.75) << "unreliable pixel filled from the plane, x=" << x;
        EXPECT_LT(c, 0.5f);
      } else {
        EXPECT_GE(c, 0.5f);
      }
    }
  // fill: none leaves the unreliable pixels empty (NaN disparity and confidence).
  config.fill = "none";
  const msstereo::FusedDisparity g =
      msstereo::fuseDisparity(win, consistent, sp, fallback, cv::Mat(), config);
  EXPECT_TRUE(std::isnan(g.disparity.at<float>(0, 3)));
  EXPECT_TRUE(std::isnan(g.confidence.at<float>(0, 3)));
}
