// Semi-global aggregation of the pre-match costs (our addition, beyond the paper): four scan
// lines (left, right, down, up) with the usual small (P1) and large (P2) penalties for disparity
// changes between neighbours. Measured on xspectral-middlebury it roughly halves the share of
// wrong superpixel minima compared with per-pixel costs, because single binary-descriptor costs
// across bands are too noisy for a winner-takes-all (see README, "Accuracy").
//
// Costs stay 16-bit while aggregating; the result is the mean over the paths, saturated to
// kMaxCost - 1 so that kMaxCost keeps meaning "outside the NIR image".
#include <opencv2/core/utility.hpp>

#include <algorithm>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// Sentinel for the disparities beyond both ends: large, but far from overflowing when P1 is added.
constexpr std::uint16_t kFar = 0x3FFF;

// One step along a path: next[d] = C[d] + min(prev[d], prev[d+-1] + P1, min(prev) + P2) - min(prev).
// prev and next have one sentinel slot at each end (index 0 and nd+1).
inline std::uint16_t pathStep(const std::uint8_t* c, const std::uint16_t* prev, std::uint16_t* next,
                              int nd, std::uint16_t prev_min, std::uint16_t p1, std::uint16_t p2) {
  const std::uint16_t jump = static_cast<std::uint16_t>(prev_min + p2);
  std::uint16_t m = 0xFFFF;
  for (int d = 0; d < nd; ++d) {
    std::uint16_t v = prev[d + 1];
    v = std::min<std::uint16_t>(v, static_cast<std::uint16_t>(prev[d] + p1));
    v = std::min<std::uint16_t>(v, static_cast<std::uint16_t>(prev[d + 2] + p1));
    v = std::min<std::uint16_t>(v, jump);
    const std::uint16_t out = static_cast<std::uint16_t>(c[d] + v - prev_min);
    next[d + 1] = out;
    m = std::min(m, out);
  }
  return m;
}

inline std::uint16_t pathStart(const std::uint8_t* c, std::uint16_t* next, int nd) {
  std::uint16_t m = 0xFFFF;
  for (int d = 0; d < nd; ++d) {
    next[d + 1] = c[d];
    m = std::min<std::uint16_t>(m, c[d]);
  }
  return m;
}

}  // namespace

void aggregateSemiGlobal(const CostVolume& costs, int p1, int p2, CostVolume& out,
                         LargeBuffer<std::uint16_t>& sum) {
  if (p1 < 0 || p2 < p1 || p2 > 4096)
    throw std::invalid_argument("aggregateSemiGlobal: need 0 <= P1 <= P2 <= 4096");
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  const std::size_t n = costs.cost.size();
  const auto P1 = static_cast<std::uint16_t>(p1), P2 = static_cast<std::uint16_t>(p2);
  sum.resize(n);
  // The first vertical path writes the sums, the others add (saves clearing 2 bytes per cost).

  // Vertical paths: columns are independent, so workers take bands of columns.
  cv::parallel_for_(cv::Range(0, w), [&](const cv::Range& cols) {
    const int bw = cols.end - cols.start;
    std::vector<std::uint16_t> a(static_cast<std::size_t>(bw) * (nd + 2), kFar), b(a);
    std::vector<std::uint16_t> amin(bw), bmin(bw);
    for (int dir = 0; dir < 2; ++dir) {
      for (int i = 0; i < h; ++i) {
        const int y = dir == 0 ? i : h - 1 - i;
        for (int k = 0; k < bw; ++k) {
          const int x = cols.start + k;
          std::uint16_t* prev = a.data() + static_cast<std::size_t>(k) * (nd + 2);
          std::uint16_t* next = b.data() + static_cast<std::size_t>(k) * (nd + 2);
          const std::uint8_t* c = costs.at(x, y);
          bmin[k] = i == 0 ? pathStart(c, next, nd) : pathStep(c, prev, next, nd, amin[k], P1, P2);
          std::uint16_t* s = sum.data() + (static_cast<std::size_t>(y) * w + x) * nd;
          if (dir == 0)
            for (int d = 0; d < nd; ++d) s[d] = next[d + 1];
          else
            for (int d = 0; d < nd; ++d) s[d] = static_cast<std::uint16_t>(s[d] + next[d + 1]);
        }
        a.swap(b);
        amin.swap(bmin);
      }
    }
  });

  out.width = w;
  out.height = h;
  out.disparities = nd;
  out.cost.resize(n);
  // Horizontal paths per row, then the mean of the four paths into 8 bits.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<std::uint16_t> a(nd + 2, kFar), b(nd + 2, kFar);
    std::vector<std::uint16_t> row(static_cast<std::size_t>(w) * nd);
    for (int y = rows.start; y < rows.end; ++y) {
      std::uint16_t* s = sum.data() + static_cast<std::size_t>(y) * w * nd;
      for (int dir = 0; dir < 2; ++dir) {
        std::uint16_t prev_min = 0;
        for (int i = 0; i < w; ++i) {
          const int x = dir == 0 ? i : w - 1 - i;
          const std::uint8_t* c = costs.at(x, y);
          prev_min = i == 0 ? pathStart(c, b.data(), nd)
                            : pathStep(c, a.data(), b.data(), nd, prev_min, P1, P2);
          std::uint16_t* sp = s + static_cast<std::size_t>(x) * nd;
          for (int d = 0; d < nd; ++d) sp[d] = static_cast<std::uint16_t>(sp[d] + b[d + 1]);
          a.swap(b);
        }
      }
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        const std::uint16_t* sp = s + static_cast<std::size_t>(x) * nd;
        std::uint8_t* o = out.at(x, y);
        for (int d = 0; d < nd; ++d) {
          const int mean = sp[d] >> 2;
          o[d] = c[d] >= CostVolume::kMaxCost
                     ? static_cast<std::uint8_t>(CostVolume::kMaxCost)
                     : static_cast<std::uint8_t>(std::min(mean, CostVolume::kMaxCost - 1));
        }
      }
    }
  });
}

}  // namespace msstereo
