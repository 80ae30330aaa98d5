// superpixelDisparity (banded, vectorised) against the scalar loops it replaced (kept, unchanged,
// as the reference in superpixel_reference.hpp): every output of every superpixel equal, on random
// volumes with many ties, kMaxCost runs and disparity counts around the vector width.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "superpixel_reference.hpp"

namespace msstereo {
namespace {

// Random labels in blocks (so superpixels have many pixels), a few labels unused.
Superpixels blockLabels(int w, int h, int block, cv::RNG& rng) {
  Superpixels sp;
  sp.labels.create(h, w, CV_32SC1);
  const int bw = (w + block - 1) / block, bh = (h + block - 1) / block;
  sp.count = bw * bh + 2;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      sp.labels.at<int>(y, x) =
          rng.uniform(0, 8) == 0 ? rng.uniform(0, sp.count) : (y / block) * bw + x / block;
  return sp;
}

// Costs from few levels, so equal neighbours (plateaus) and equal minima are common; some pixels
// entirely kMaxCost.
CostVolume tiedVolume(int w, int h, int nd, int levels, cv::RNG& rng) {
  CostVolume v;
  v.width = w;
  v.height = h;
  v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  for (int p = 0; p < w * h; ++p) {
    std::uint8_t* c = v.cost.data() + static_cast<std::size_t>(p) * nd;
    const bool outside = rng.uniform(0, 10) == 0;
    for (int d = 0; d < nd; ++d)
      c[d] =
          outside || rng.uniform(0, 12) == 0
              ? std::uint8_t{CostVolume::kMaxCost}
              : static_cast<std::uint8_t>(rng.uniform(0, levels) * (254 / std::max(1, levels - 1)));
  }
  return v;
}

void expectSame(const SuperpixelDisparity& a, const SuperpixelDisparity& b,
                const std::string& what) {
  ASSERT_EQ(a.disparity.size(), b.disparity.size()) << what;
  for (std::size_t k = 0; k < a.disparity.size(); ++k) {
    const bool na = std::isnan(a.disparity[k]), nb = std::isnan(b.disparity[k]);
    ASSERT_EQ(na, nb) << what << " superpixel " << k;
    if (!na) ASSERT_EQ(a.disparity[k], b.disparity[k]) << what << " superpixel " << k;
    ASSERT_EQ(a.confidence[k], b.confidence[k]) << what << " superpixel " << k;
    ASSERT_EQ(a.best_cost[k], b.best_cost[k]) << what << " superpixel " << k;
  }
}

}  // namespace

TEST(MatchingSuperpixelVector, EqualsScalarLoopsOnRandomVolumes) {
  cv::RNG rng(4242);
  struct Case {
    int w, h, nd, levels;
  };
  int compared = 0;
  for (const Case c :
       {Case{1, 1, 1, 3}, Case{3, 2, 2, 2}, Case{17, 9, 31, 4}, Case{16, 5, 32, 3},
        Case{19, 13, 33, 6}, Case{41, 23, 101, 5}, Case{40, 30, 101, 256}, Case{7, 5, 64, 2},
        Case{9, 7, 65, 3}, Case{13, 11, 129, 4}, Case{11, 9, 150, 3}}) {
    const CostVolume v = tiedVolume(c.w, c.h, c.nd, c.levels, rng);
    const Superpixels sp = blockLabels(c.w, c.h, 4, rng);
    cv::Mat invalid(c.h, c.w, CV_8UC1);
    rng.fill(invalid, cv::RNG::UNIFORM, 0, 2);
    invalid *= 255;
    SuperpixelMatchConfig tight, loose, many;
    loose.minima_tolerance = 1.0;  // every local minimum qualifies (the limit passes 255)
    loose.max_minima_per_pixel = 1000;
    many.minima_tolerance = 0.3;
    many.max_minima_per_pixel = 1;
    for (const SuperpixelMatchConfig& config : {tight, loose, many}) {
      for (const cv::Mat& mask : {cv::Mat(), invalid}) {
        const std::string what = std::to_string(c.w) + "x" + std::to_string(c.h) + "x" +
                                 std::to_string(c.nd) + " tolerance " +
                                 std::to_string(config.minima_tolerance) +
                                 (mask.empty() ? "" : " masked");
        const SuperpixelDisparity want = test::referenceSuperpixelDisparity(v, sp, mask, config);
        expectSame(superpixelDisparity(v, sp, mask, config), want, what);
        // The pixels' least costs read from their winners (as the pipeline does) instead of
        // searched: the same result.
        for (const bool left : {true, false})
          expectSame(superpixelDisparity(v, sp, mask, config, pixelWinners(v, left).disparity),
                     want, what + " with the winners");
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 66);
}

// The row bands (a few per thread) add their pixels' minima into histograms of their own: over
// thread counts, with superpixels in several bands (a column stripe through all rows, blocks
// across band borders), the result is still the reference's.
TEST(MatchingSuperpixelVector, EqualsScalarLoopsOverThreadCounts) {
  cv::RNG rng(77);
  const int threads = cv::getNumThreads();
  int compared = 0;
  for (const int nd : {33, 101}) {
    const int w = 37, h = 29;
    const CostVolume v = tiedVolume(w, h, nd, 5, rng);
    Superpixels sp = blockLabels(w, h, 5, rng);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < 2; ++x) sp.labels.at<int>(y, x) = sp.count - 1;  // in every band
    cv::Mat invalid(h, w, CV_8UC1);
    rng.fill(invalid, cv::RNG::UNIFORM, 0, 2);
    invalid *= 255;
    const SuperpixelMatchConfig config;
    for (const cv::Mat& mask : {cv::Mat(), invalid}) {
      cv::setNumThreads(1);
      const SuperpixelDisparity want = test::referenceSuperpixelDisparity(v, sp, mask, config);
      for (const int t : {1, 2, 3, 8}) {
        cv::setNumThreads(t);
        const SuperpixelDisparity got = superpixelDisparity(v, sp, mask, config);
        const SuperpixelDisparity with_winners =
            superpixelDisparity(v, sp, mask, config, pixelWinners(v, true).disparity);
        cv::setNumThreads(threads);
        expectSame(got, want, std::to_string(nd) + " disparities, threads " + std::to_string(t));
        expectSame(
            with_winners, want,
            std::to_string(nd) + " disparities with the winners, threads " + std::to_string(t));
        ++compared;
      }
    }
  }
  cv::setNumThreads(threads);
  EXPECT_EQ(compared, 16);
}

}  // namespace msstereo
