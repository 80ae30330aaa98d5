// superpixelDisparity's vectorised per-pixel scan against the scalar loops it replaced (kept
// here, unchanged, as the reference): every output of every superpixel equal, on random volumes
// with many ties, kMaxCost runs and disparity counts around the vector width.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "matching/group_pixels.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

SuperpixelDisparity referenceSuperpixelDisparity(const CostVolume& costs,
                                                 const Superpixels& superpixels,
                                                 const cv::Mat& invalid_mask,
                                                 const SuperpixelMatchConfig& config) {
  const int nd = costs.disparities, n = superpixels.count;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  SuperpixelDisparity out;
  out.disparity.assign(n, nan);
  out.confidence.assign(n, 0.f);
  out.best_cost.assign(n, static_cast<float>(CostVolume::kMaxCost));

  std::vector<int> start, order;
  groupPixels(superpixels, invalid_mask, start, order);
  const int minima_tol =
      static_cast<int>(std::lround(config.minima_tolerance * CostVolume::kMaxCost));
  const double cost_tol = config.cost_tolerance * CostVolume::kMaxCost;
  const int bin_width =
      std::max(1, (nd + config.histogram_bins - 1) / std::max(1, config.histogram_bins));
  const int max_minima = std::max(1, config.max_minima_per_pixel);

  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    std::vector<int> count(nd);
    std::vector<double> cost_sum(nd);
    std::vector<std::pair<int, int>> minima;  // (cost, d)
    for (int k = range.start; k < range.end; ++k) {
      const int b = start[k], e = start[k + 1];
      if (b == e) continue;
      std::fill(count.begin(), count.end(), 0);
      std::fill(cost_sum.begin(), cost_sum.end(), 0.0);
      double best_sum = 0;
      int voters = 0;
      for (int i = b; i < e; ++i) {
        const int p = order[i];
        const std::uint8_t* c = costs.at(p % costs.width, p / costs.width);
        int best = CostVolume::kMaxCost;
        for (int d = 0; d < nd; ++d) best = std::min<int>(best, c[d]);
        if (best >= CostVolume::kMaxCost) continue;  // no disparity lands inside the NIR image
        minima.clear();
        for (int d = 0; d < nd; ++d) {
          const int v = c[d];
          if (v > best + minima_tol) continue;
          const bool local_min = (d == 0 || v <= c[d - 1]) && (d == nd - 1 || v <= c[d + 1]);
          if (local_min) minima.emplace_back(v, d);
        }
        if (static_cast<int>(minima.size()) > max_minima) {
          std::partial_sort(minima.begin(), minima.begin() + max_minima, minima.end());
          minima.resize(max_minima);
        }
        for (const auto& m : minima) {
          ++count[m.second];
          cost_sum[m.second] += m.first;
        }
        best_sum += best;
        ++voters;
      }
      if (voters == 0) continue;
      out.best_cost[k] = static_cast<float>(best_sum / voters);

      double min_mean = std::numeric_limits<double>::infinity();
      for (int d = 0; d < nd; ++d)
        if (count[d] > 0) min_mean = std::min(min_mean, cost_sum[d] / count[d]);
      // Second histogram: count-weighted, only disparities whose mean cost is near the minimum.
      std::vector<int>& weight = count;
      for (int d = 0; d < nd; ++d)
        if (count[d] > 0 && cost_sum[d] / count[d] > min_mean + cost_tol) weight[d] = 0;
      int window = 0, best_window = -1, best_start = 0;
      for (int d = 0; d < nd; ++d) {
        window += weight[d];
        if (d >= bin_width) window -= weight[d - bin_width];
        if (window > best_window) best_window = window, best_start = std::max(0, d - bin_width + 1);
      }
      double wsum = 0, dsum = 0;
      for (int d = best_start; d < std::min(nd, best_start + bin_width); ++d) {
        wsum += weight[d];
        dsum += static_cast<double>(weight[d]) * d;
      }
      const double support = best_window / static_cast<double>(voters);
      out.confidence[k] = static_cast<float>(std::min(1.0, support));
      if (wsum > 0 && support >= config.min_support)
        out.disparity[k] = static_cast<float>(dsum / wsum);
    }
  });
  return out;
}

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
  for (const Case c : {Case{1, 1, 1, 3}, Case{3, 2, 2, 2}, Case{17, 9, 31, 4}, Case{16, 5, 32, 3},
                       Case{19, 13, 33, 6}, Case{41, 23, 101, 5}, Case{40, 30, 101, 256},
                       Case{7, 5, 64, 2}, Case{9, 7, 65, 3}}) {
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
        expectSame(superpixelDisparity(v, sp, mask, config),
                   referenceSuperpixelDisparity(v, sp, mask, config), what);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 54);
}

}  // namespace msstereo
