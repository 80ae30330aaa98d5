// The fast forms of matcher v2's per-pixel stages (pixelWinners, leftRightConsistent,
// occludedInOtherView, fuseDisparity, removeSpeckles, fillMissingDisparity, dropUnconfident) give
// the same result as the scalar loops they replaced (host/matching/pixel_stages_reference.cpp),
// every element bit for bit, on random inputs of odd sizes (around the vector widths, with ties
// and kMaxCost entries). Core only: the aarch64 cross test runs it (NEON lowering of the vector
// code). The real pair: test_pixel_stages_speed.cpp.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "matching/reliable_match.hpp"
#include "pixel_stages_parity.hpp"

namespace {

using msstereo::CostVolume;
using namespace msstereo::test;

TEST(SpeedPixelWinners, EqualsReferenceOnRandomVolumes) {
  cv::RNG rng(1313);
  const cv::Size sizes[] = {{1, 1},  {2, 3},  {15, 2}, {16, 3}, {17, 2}, {31, 3},
                            {32, 2}, {33, 3}, {47, 5}, {64, 2}, {97, 3}, {130, 2}};
  for (const cv::Size s : sizes)
    for (const int nd : {1, 2, 17, 63, 64, 65, 101, 128, 129, 191, 192, 193, 256, 300})
      for (const int levels : {3, 40}) {
        const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height) + " nd " +
                                 std::to_string(nd) + " levels " + std::to_string(levels);
        // The invalid triangle of either view (the other view's costs are read along it).
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.1, levels, true), what);
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.1, levels, false), what);
        // Whole pixels of kMaxCost: no winner in either view.
        expectWinnersEqual(tiedVolume(s.width, s.height, nd, rng, 0.95, levels, true),
                           what + " mostly kMaxCost");
      }
}

TEST(SpeedPixelWinners, OfRowsAreTheRowsOfTheWholeImage) {
  cv::RNG rng(77);
  for (const int nd : {5, 64, 101, 200})
    for (const int step : {1, 2, 4, 7})
      for (const bool left : {true, false}) {
        const CostVolume v = tiedVolume(45, 13, nd, rng, 0.1, 6, left);
        const msstereo::PixelWinners all = msstereo::pixelWinners(v, left);
        const msstereo::PixelWinners some = msstereo::pixelWinnersOfRows(v, left, step);
        const std::string what =
            "nd " + std::to_string(nd) + " step " + std::to_string(step) + (left ? " left" : "");
        ASSERT_EQ(some.disparity.rows, (v.height + step - 1) / step) << what;
        for (int r = 0; r < some.disparity.rows; ++r) {
          const int y = r * step;
          expectSameMat(some.disparity.row(r), all.disparity.row(y), what);
          expectSameMat(some.margin.row(r), all.margin.row(y), what);
          expectSameMat(some.other_disparity.row(r), all.other_disparity.row(y), what);
        }
      }
}

// The colour model's pairs are the samples whose match reliableMatchAt finds reliable (the
// per-sample definition they were first taken with), each with the NIR pixel it matches.
TEST(SpeedColourSamples, AreTheReliableMatchesOfTheSampledPixels) {
  cv::RNG rng(91);
  for (const int nd : {17, 101})
    for (const bool left : {true, false}) {
      const int w = 131, h = 37;
      CostVolume v = tiedVolume(w, h, nd, rng, 0.05, 12, left);
      // A surface most pixels match at (its costs 0, the others at least 40): many reliable
      // matches, some not.
      for (std::uint8_t& c : v.cost) c = std::max<std::uint8_t>(c, 40);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const int d = (x / 9 + y / 5) % std::min(nd, 12);
          if ((left ? x - d : x + d) >= 0 && (left ? x - d : x + d) < w &&
              rng.uniform(0.0, 1.0) < 0.7)
            v.at(x, y)[d] = 0;
        }
      cv::Mat rgb(h, w, CV_8UC3), nir(h, w, CV_8UC1), skip(h, w, CV_8UC1);
      rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
      rng.fill(nir, cv::RNG::UNIFORM, 0, 256);
      rng.fill(skip, cv::RNG::UNIFORM, 0, 2);
      skip *= 255;
      for (const double uniqueness : {0.0, 0.1})
        for (const int tolerance : {0, 1}) {
          std::vector<msstereo::ColourSample> want;
          for (int y = 0; y < h; y += msstereo::kColourSampleStride)
            for (int x = 0; x < w; x += msstereo::kColourSampleStride) {
              if (skip.at<std::uint8_t>(y, x)) continue;
              const int d = msstereo::reliableMatchAt(v, x, y, left, uniqueness, tolerance);
              if (d < 0) continue;
              const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
              want.push_back({c[0], c[1], c[2], nir.at<std::uint8_t>(y, left ? x - d : x + d)});
            }
          const std::vector<msstereo::ColourSample> got =
              msstereo::sampleMatchedColours(rgb, nir, v, skip, left, uniqueness, tolerance);
          const std::string what = "nd " + std::to_string(nd) + (left ? " left" : " right") +
                                   " uniqueness " + std::to_string(uniqueness);
          ASSERT_EQ(got.size(), want.size()) << what;
          ASSERT_GT(want.size(), 20u) << what;
          for (std::size_t i = 0; i < got.size(); ++i) {
            EXPECT_EQ(got[i].b, want[i].b) << what << " sample " << i;
            EXPECT_EQ(got[i].g, want[i].g) << what << " sample " << i;
            EXPECT_EQ(got[i].r, want[i].r) << what << " sample " << i;
            EXPECT_EQ(got[i].nir, want[i].nir) << what << " sample " << i;
          }
        }
    }
}

TEST(SpeedPixelWinners, EqualsReferenceOnAllEqualAndAllMaxCosts) {
  for (const std::uint8_t value :
       {std::uint8_t{0}, std::uint8_t{7}, std::uint8_t{254}, std::uint8_t{CostVolume::kMaxCost}}) {
    CostVolume v;
    v.width = 37, v.height = 3, v.disparities = 33;
    v.cost.assign(static_cast<std::size_t>(v.width) * v.height * v.disparities, value);
    expectWinnersEqual(v, "all " + std::to_string(value));
  }
}

TEST(SpeedFillHoles, EqualsReferenceOnRandomMaps) {
  cv::RNG rng(99);
  const cv::Size sizes[] = {{1, 1},  {2, 3},  {3, 2},  {15, 4},  {16, 5},  {17, 3},
                            {31, 7}, {32, 6}, {33, 9}, {61, 37}, {128, 3}, {3, 70}};
  for (const cv::Size s : sizes) {
    cv::Mat d, c;
    blockyDisparity(s, rng, d, c);
    const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height);
    const cv::Mat all(s, CV_8UC1, cv::Scalar(255));
    const cv::Mat fillable = randomMask(s, rng, 0.9), background = randomMask(s, rng, 0.3);
    for (const int speckle : {0, 1, 4, 20, 100000}) {
      expectFillEqual(d, c, all, cv::Mat(), speckle, 1.f,
                      what + " speckle " + std::to_string(speckle));
      expectFillEqual(d, c, fillable, background, speckle, 0.5f,
                      what + " masks speckle " + std::to_string(speckle));
    }
  }
}

TEST(SpeedFillHoles, EqualsReferenceWithoutAnyDisparity) {
  const cv::Size s(23, 5);
  const cv::Mat d(s, CV_32FC1, cv::Scalar(kNaN)), c(s, CV_32FC1, cv::Scalar(kNaN));
  cv::RNG rng(3);
  expectFillEqual(d, c, randomMask(s, rng, 0.8), randomMask(s, rng, 0.5), 50, 1.f, "all NaN");
}

TEST(SpeedFusePlanes, EqualsReferenceOnRandomSuperpixels) {
  cv::RNG rng(2024);
  const cv::Size sizes[] = {{1, 1}, {2, 3}, {15, 4}, {16, 5}, {17, 3}, {33, 9}, {61, 37}, {97, 41}};
  for (const cv::Size s : sizes)
    for (int rep = 0; rep < 3; ++rep) {
      const FuseInputs in = randomFuseInputs(s, rng);
      const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height);
      msstereo::PixelMatchConfig config;
      expectFuseEqual(in, in.invalid, config, what);
      expectFuseEqual(in, cv::Mat(), config, what + " no invalid");
      config.plane_min_pixels = 3;
      config.uniqueness = 0.2;
      expectFuseEqual(in, in.invalid, config, what + " small planes");
      config.fill = "none";
      expectFuseEqual(in, in.invalid, config, what + " fill none");
    }
}

TEST(SpeedPixelStages, EqualsReferenceWithOneThreadAndAll) {
  // The fast forms split rows into bands by thread count; the result must not depend on it.
  const int threads = cv::getNumThreads();
  cv::RNG rng(77);
  const cv::Size s(83, 29);
  const CostVolume v = tiedVolume(s.width, s.height, 37, rng, 0.1, 5, true);
  cv::Mat d, c;
  blockyDisparity(s, rng, d, c);
  const FuseInputs in = randomFuseInputs(s, rng);
  const cv::Mat fillable = randomMask(s, rng, 0.9), background = randomMask(s, rng, 0.3);
  for (const int n : {1, std::max(2, cv::getNumberOfCPUs())}) {
    cv::setNumThreads(n);
    const std::string what = std::to_string(n) + " threads";
    expectWinnersEqual(v, what);
    expectFuseEqual(in, in.invalid, msstereo::PixelMatchConfig{}, what);
    expectFillEqual(d, c, fillable, background, 20, 1.f, what);
  }
  cv::setNumThreads(threads);
}

// removeSpeckles floods bands of rows in parallel and decides the regions that cross a band's
// border afterwards. A 1 px wide post taller than the speckle size has only a pixel or two in each
// band (4 bands per thread) and must stay; a small blob across a border must go; with any number
// of threads (bands), as the reference.
TEST(SpeedFillHoles, SpecklesAcrossBandsEqualReferenceAtAnyThreadCount) {
  const int threads = cv::getNumThreads();
  cv::RNG rng(4242);
  const cv::Size s(41, 60);
  cv::Mat d, c;
  blockyDisparity(s, rng, d, c);
  // Isolated from everything around it by a disparity step of 30.
  d(cv::Rect(5, 2, 1, 55)).setTo(60.f);     // a post: 55 px
  d(cv::Rect(20, 27, 2, 6)).setTo(90.f);    // a blob: 12 px, across the middle
  d(cv::Rect(30, 0, 1, 60)).setTo(120.f);   // a post over every row: 60 px
  d(cv::Rect(35, 10, 1, 19)).setTo(150.f);  // 19 px: one fewer than the speckle size
  for (const int n : {1, 2, 3, 8}) {
    cv::setNumThreads(n);
    const std::string what = std::to_string(n) + " threads";
    cv::Mat df = d.clone(), cf = c.clone();
    msstereo::removeSpeckles(df, cf, 20, 1.f);
    EXPECT_EQ(df.at<float>(30, 5), 60.f) << what;
    EXPECT_EQ(df.at<float>(0, 30), 120.f) << what;
    EXPECT_TRUE(std::isnan(df.at<float>(29, 20))) << what;
    EXPECT_TRUE(std::isnan(df.at<float>(15, 35))) << what;
    const cv::Mat all(s, CV_8UC1, cv::Scalar(255));
    for (const int speckle : {2, 20, 56, 61})
      expectFillEqual(d, c, all, cv::Mat(), speckle, 1.f,
                      what + " speckle " + std::to_string(speckle));
  }
  cv::setNumThreads(threads);
}

// removeSpeckles unites runs of rows, the pairs inside each band of rows in parallel and the pairs
// across bands afterwards. Three levels of noise at a step of 1 (levels 0, 1 and 3: 0 and 1 join,
// 3 joins neither) make regions of every size and shape, winding across band borders again and
// again, with holes; every size of speckle and any number of threads (bands) must remove what
// the flood fill of the reference removes.
TEST(SpeedFillHoles, SpecklesOfWindingRegionsEqualReference) {
  const int threads = cv::getNumThreads();
  cv::RNG rng(77);
  for (const cv::Size s :
       {cv::Size(97, 61), cv::Size(203, 149), cv::Size(1, 90), cv::Size(90, 1)}) {
    cv::Mat d(s, CV_32FC1), c(s, CV_32FC1);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const int level = rng.uniform(0, 7);
        d.at<float>(y, x) = level < 3 ? 0.f : level < 5 ? 1.f : level < 6 ? 3.f : kNaN;
        c.at<float>(y, x) = static_cast<float>(rng.uniform(0.0, 1.0));
      }
    for (const int n : {1, 2, 3, 8}) {
      cv::setNumThreads(n);
      for (const int speckle : {2, 5, 20, 200, 5000}) {
        const std::string what = std::to_string(s.width) + "x" + std::to_string(s.height) + ", " +
                                 std::to_string(n) + " threads, speckle " + std::to_string(speckle);
        cv::Mat df = d.clone(), cf = c.clone(), dr = d.clone(), cr = c.clone();
        const int removed = msstereo::removeSpeckles(df, cf, speckle, 1.f);
        EXPECT_EQ(removed, msstereo::removeSpecklesReference(dr, cr, speckle, 1.f)) << what;
        // Lone pixels of level 3 are everywhere: the smallest speckle size removes some.
        if (speckle == 2) {
          EXPECT_GT(removed, 0) << what;
        }
        expectSameMat(df, dr, what + " disparity");
        expectSameMat(cf, cr, what + " confidence");
      }
    }
  }
  cv::setNumThreads(threads);
}

}  // namespace
