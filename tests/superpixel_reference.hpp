// superpixelDisparity as first written (scalar loops over each superpixel's pixels, kept here,
// unchanged, as the reference of the parity tests).
#pragma once

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matching/group_pixels.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"

namespace msstereo::test {

inline SuperpixelDisparity referenceSuperpixelDisparity(const CostVolume& costs,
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

}  // namespace msstereo::test
