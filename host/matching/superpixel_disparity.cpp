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
    int best = m[0];
    for (int i = 1; i < kLanes; ++i) best = std::min<int>(best, m[i]);
    return best;
  }

  /// Appends (cost, d) of every local minimum (no neighbour lower) with a cost <= limit, in
  /// increasing d.
  void localMinima(int limit, std::vector<std::pair<int, int>>& minima) const {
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
          minima.emplace_back(c[i], i);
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
  padded.localMinima(best + tolerance, minima);
  if (static_cast<int>(minima.size()) > max_minima) {
    std::partial_sort(minima.begin(), minima.begin() + max_minima, minima.end());
    minima.resize(max_minima);
  }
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
