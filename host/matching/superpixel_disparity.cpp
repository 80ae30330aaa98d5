// findMatchesForSuperpixels of Algorithm 2. The paper's description, step by step, and the
// choices it leaves open:
//  1. every valid pixel contributes its minimum cost disparity and the other local minima close
//     to it ("additional minima located near the minimum matching result are also stored");
//  2. per superpixel and disparity: count and mean cost of those minima;
//  3. the minimum mean cost is found; disparities whose mean cost is close to it enter a second,
//     count-weighted histogram with few bins;
//  4. the bin with the highest count wins and the superpixel gets the mean disparity inside it.
// Our choice: the bin is a window of the bin width slid over the disparity range, so a peak that
// straddles two fixed bins is not split in half.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "matching/group_pixels.hpp"

namespace msstereo {
namespace {

// The per-pixel scan in vector steps (GCC/Clang vector extensions: AVX2 on x86, NEON pairs on
// aarch64): the scalar loops over the 101 costs of every pixel took most of this stage.
typedef std::uint8_t v32b __attribute__((vector_size(32)));
constexpr int kLanes = 32;

inline v32b loadBytes(const std::uint8_t* p) {
  v32b v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// A pixel's costs between two sentinels of kMaxCost (so d = 0 and d = nd - 1 need no test of
// their own, as `v <= kMaxCost` always holds), padded with kMaxCost to whole vectors.
class PaddedCosts {
 public:
  explicit PaddedCosts(int nd)
      : nd_(nd), buf_((nd + kLanes - 1) / kLanes * kLanes + kLanes + 2, CostVolume::kMaxCost) {}

  /// Copies the costs in; returns their minimum.
  int load(const std::uint8_t* c) {
    std::memcpy(buf_.data() + 1, c, static_cast<std::size_t>(nd_));
    v32b m = loadBytes(buf_.data() + 1);
    for (int d = kLanes; d < nd_; d += kLanes) {
      const v32b v = loadBytes(buf_.data() + 1 + d);
      m = m < v ? m : v;
    }
    // The smallest lane by halving (the lane-by-lane loop was a fifth of the stage).
    auto vmin = [](v32b a, v32b b) { return a < b ? a : b; };
    m = vmin(
        m, __builtin_shufflevector(m, m, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,
                                   31, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
    m = vmin(m,
             __builtin_shufflevector(m, m, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7, 24,
                                     25, 26, 27, 28, 29, 30, 31, 16, 17, 18, 19, 20, 21, 22, 23));
    m = vmin(m,
             __builtin_shufflevector(m, m, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11, 20,
                                     21, 22, 23, 16, 17, 18, 19, 28, 29, 30, 31, 24, 25, 26, 27));
    m = vmin(m,
             __builtin_shufflevector(m, m, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13, 18,
                                     19, 16, 17, 22, 23, 20, 21, 26, 27, 24, 25, 30, 31, 28, 29));
    m = vmin(m,
             __builtin_shufflevector(m, m, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14, 17,
                                     16, 19, 18, 21, 20, 23, 22, 25, 24, 27, 26, 29, 28, 31, 30));
    return m[0];
  }

  /// The `keep` lowest (cost, d) pairs, ascending, of the local minima (no neighbour lower) with
  /// a cost <= limit, into `minima` (cleared first). Kept sorted while scanning: a plateau of equal
  /// costs makes every one of its disparities a local minimum, and sorting them all afterwards
  /// took most of the stage.
  void lowestLocalMinima(int limit, int keep, std::vector<std::pair<int, int>>& minima) const {
    minima.clear();
    const std::uint8_t* c = buf_.data() + 1;
    const v32b lim = v32b{} + static_cast<std::uint8_t>(std::min(limit, 255));
    for (int d = 0; d < nd_; d += kLanes) {
      const v32b v = loadBytes(c + d), l = loadBytes(c + d - 1), r = loadBytes(c + d + 1);
      const v32b hit = (v <= lim) & (v <= l) & (v <= r);
      // Lane i is byte i of the words (little-endian: x86, aarch64 Linux).
      static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "lane order of the hit words");
      std::uint64_t words[kLanes / 8];
      std::memcpy(words, &hit, sizeof words);
      for (int w = 0; w < kLanes / 8; ++w) {
        for (std::uint64_t bits = words[w]; bits != 0;) {
          const int byte = __builtin_ctzll(bits) / 8;
          bits &= ~(std::uint64_t{0xFF} << (byte * 8));
          const int i = d + w * 8 + byte;
          if (i >= nd_) return;
          // d grows during the scan, so the new pair goes after the kept ones of equal cost,
          // and is not kept if the list is full and none costs more.
          const int v = c[i];
          if (static_cast<int>(minima.size()) == keep) {
            if (v >= minima.back().first) continue;
            minima.pop_back();
          }
          const auto at = std::upper_bound(
              minima.begin(), minima.end(), v,
              [](int cost, const std::pair<int, int>& m) { return cost < m.first; });
          minima.insert(at, {v, i});
        }
      }
    }
  }

 private:
  int nd_;
  std::vector<std::uint8_t> buf_;
};

// A pixel's best cost and its kept minima (cost, d), the lowest (cost, d) pairs first.
struct PixelMinima {
  static constexpr int kKept = 4;  // max_minima_per_pixel up to this uses the records
  std::uint8_t best, n;
  std::uint8_t cost[kKept];
  std::uint16_t d[kKept];
};

// Step 1 of the stage for one pixel: its best cost (kMaxCost: no disparity inside the NIR image,
// minima left empty) and its local minima within `tolerance` of it, at most max_minima of them.
int pixelMinima(const std::uint8_t* c, int tolerance, int max_minima, PaddedCosts& padded,
                std::vector<std::pair<int, int>>& minima) {
  minima.clear();
  const int best = padded.load(c);
  if (best >= CostVolume::kMaxCost) return best;
  padded.lowestLocalMinima(best + tolerance, max_minima, minima);
  return best;
}

}  // namespace

SuperpixelDisparity superpixelDisparity(const CostVolume& costs, const Superpixels& superpixels,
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

  // The pixels' minima first, in raster order: one streaming pass over the volume. Read in the
  // superpixels' order instead, each row of a superpixel is another part of the 131 MB volume,
  // and the cache misses took most of the stage. The sums below are of integers, so the order
  // in which the pixels reach them changes nothing.
  const bool records = max_minima <= PixelMinima::kKept;
  std::vector<PixelMinima> pixel_minima;
  if (records) {
    pixel_minima.resize(static_cast<std::size_t>(costs.width) * costs.height);
    cv::parallel_for_(cv::Range(0, costs.height), [&](const cv::Range& rows) {
      std::vector<std::pair<int, int>> minima;
      PaddedCosts padded(nd);
      for (int y = rows.start; y < rows.end; ++y)
        for (int x = 0; x < costs.width; ++x) {
          PixelMinima& r = pixel_minima[static_cast<std::size_t>(y) * costs.width + x];
          r.best = static_cast<std::uint8_t>(
              pixelMinima(costs.at(x, y), minima_tol, max_minima, padded, minima));
          r.n = static_cast<std::uint8_t>(minima.size());
          for (int j = 0; j < r.n; ++j) {
            r.cost[j] = static_cast<std::uint8_t>(minima[j].first);
            r.d[j] = static_cast<std::uint16_t>(minima[j].second);
          }
        }
    });
  }

  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    std::vector<int> count(nd);
    std::vector<double> cost_sum(nd);
    std::vector<std::pair<int, int>> minima;  // (cost, d)
    PaddedCosts padded(nd);
    for (int k = range.start; k < range.end; ++k) {
      const int b = start[k], e = start[k + 1];
      if (b == e) continue;
      std::fill(count.begin(), count.end(), 0);
      std::fill(cost_sum.begin(), cost_sum.end(), 0.0);
      double best_sum = 0;
      int voters = 0;
      for (int i = b; i < e; ++i) {
        const int p = order[i];
        int best;
        if (records) {
          const PixelMinima& r = pixel_minima[p];
          best = r.best;
          for (int j = 0; j < r.n; ++j) {
            ++count[r.d[j]];
            cost_sum[r.d[j]] += r.cost[j];
          }
        } else {
          best = pixelMinima(costs.at(p % costs.width, p / costs.width), minima_tol, max_minima,
                             padded, minima);
          for (const auto& m : minima) {
            ++count[m.second];
            cost_sum[m.second] += m.first;
          }
        }
        if (best >= CostVolume::kMaxCost) continue;  // no disparity lands inside the NIR image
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

cv::Mat paintSuperpixelDisparity(const SuperpixelDisparity& sp, const Superpixels& superpixels,
                                 const cv::Mat& invalid_mask) {
  cv::Mat out(superpixels.labels.size(), CV_32FC1);
  for (int y = 0; y < out.rows; ++y) {
    const int* l = superpixels.labels.ptr<int>(y);
    const std::uint8_t* inv = invalid_mask.empty() ? nullptr : invalid_mask.ptr<std::uint8_t>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x)
      o[x] = (inv && inv[x]) ? std::numeric_limits<float>::quiet_NaN() : sp.disparity[l[x]];
  }
  return out;
}

}  // namespace msstereo
