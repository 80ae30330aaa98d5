// Cross-shaped support windows for the cost volume (our addition; see aggregateCrossSupport in
// matching.hpp): a square box of radius 3-5 lowers bad-2 nearly everywhere but widens every object
// by its radius, and a 3-7 px rod loses its own depth to the hedge behind it (README, "Where the
// errors are"). A window that stops at colour borders can be wide on a plain surface and still
// never mix a rod with its background.
//
// Separable, O(1) per cost element whatever the arms: per row, the mean over every pixel's
// horizontal arm from 16-bit prefix sums; then per column, the mean of those row means over the
// pixel's vertical arm, from running column sums. Both in one pass over each band of rows. Sums
// wrap modulo 2^16 and only differences of at most (2r+1) x 255 are used, so the wrap cancels.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>

#include "matching/disparity_blocks.hpp"
#include "matching/row_bands.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// floor((hi - lo) / n) per disparity, as the high half of a 16 x 16-bit product with
// m = ceil(2^16 / n): exact, since the sums are at most 15 x 255 = 3825, so the product's error,
// below 3825 / 2^16 = 0.058, stays under the 1/n >= 1/15 gap to the next integer. One multiply
// per lane (no float conversion); restrict pointers keep the loop vectorised. n = 1 copies.
template <typename Count>
inline void storeArmMeans(const std::uint16_t* __restrict hi, const std::uint16_t* __restrict lo,
                          Count nd, std::uint16_t m, std::uint8_t* __restrict out) {
  if (m == 0) {
    for (int d = 0; d < nd; ++d) out[d] = static_cast<std::uint8_t>(hi[d] - lo[d]);
    return;
  }
  for (int d = 0; d < nd; ++d) {
    const auto sum = static_cast<std::uint16_t>(hi[d] - lo[d]);
    out[d] = static_cast<std::uint8_t>((static_cast<std::uint32_t>(sum) * m) >> 16);
  }
}

template <typename Count>
inline void addRow(const std::uint16_t* __restrict prev, const std::uint8_t* __restrict row,
                   Count n, std::uint16_t* __restrict sum) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    sum[i] = static_cast<std::uint16_t>(prev[i] + row[i]);
}

// ceil(2^16 / n) for 2 <= n <= 15; 0 marks n = 1 (a plain copy).
std::array<std::uint16_t, 16> reciprocals() {
  std::array<std::uint16_t, 16> m{};
  for (std::uint32_t n = 2; n < 16; ++n) m[n] = static_cast<std::uint16_t>((65536u + n - 1) / n);
  return m;
}

}  // namespace

void aggregateCrossSupport(const CostVolume& costs, const CrossArms& arms, CostVolume& out) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  if (arms.width != w || arms.height != h)
    throw std::invalid_argument("aggregateCrossSupport: arms must be the size of the cost volume");
  if (arms.radius < 0 || arms.radius > 7)
    throw std::invalid_argument("aggregateCrossSupport: radius must be 0..7");
  const bool in_place = &out == &costs;
  if (!in_place) {
    out.width = w;
    out.height = h;
    out.disparities = nd;
    out.cost.resize(costs.cost.size());
  }
  if (h == 0 || w == 0 || nd == 0) return;
  const int r = arms.radius;
  const std::size_t row_len = static_cast<std::size_t>(w) * nd;
  std::uint8_t* const volume = out.cost.data();
  static const std::array<std::uint16_t, 16> inv = reciprocals();

  // Fixed bands of rows, one pass each: row y + r's row means go into running column sums (a
  // ring of 2r+2 rows) before row y is written, so within a band no row is read after it was
  // written. The r original rows on either side of a band, which the neighbouring bands
  // overwrite, are saved before any band starts.
  RowBands row_bands(h);
  if (in_place) row_bands.saveHalos(volume, row_len, r);
  cv::parallel_for_(cv::Range(0, row_bands.count), [&](const cv::Range& range) {
    const int slots = 2 * r + 2;
    std::vector<std::uint16_t> ring(static_cast<std::size_t>(slots) * row_len);
    std::vector<std::uint16_t> prefix(row_len + nd, 0);  // prefix[x] = sum of columns < x
    std::vector<std::uint8_t> means(row_len);
    const std::vector<std::uint16_t> zero(row_len, 0);
    for (int b = range.start; b < range.end; ++b) {
      const int first = row_bands.start(b), end = row_bands.start(b + 1);
      const int start = std::max(0, first - r), last = std::min(h - 1, end - 1 + r);
      // The original costs of row y (start <= y <= last).
      auto source = [&](int y) { return row_bands.original(b, y, costs.cost.data(), row_len); };
      // Row y's means over each pixel's horizontal arm.
      auto rowMeans = [&](int y) {
        const std::uint8_t* src = source(y);
        for (int x = 0; x < w; ++x) {
          const std::uint16_t* before = prefix.data() + static_cast<std::size_t>(x) * nd;
          const std::uint8_t* costs_x = src + static_cast<std::size_t>(x) * nd;
          std::uint16_t* after = prefix.data() + static_cast<std::size_t>(x + 1) * nd;
          inDisparityBlocks(nd,
                            [&](int d, auto n) { addRow(before + d, costs_x + d, n, after + d); });
        }
        const std::size_t a = static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x) {
          const int lo = x - arms.left[a + x], hi = x + arms.right[a + x] + 1;
          const std::uint16_t* p_hi = prefix.data() + static_cast<std::size_t>(hi) * nd;
          const std::uint16_t* p_lo = prefix.data() + static_cast<std::size_t>(lo) * nd;
          std::uint8_t* o = means.data() + static_cast<std::size_t>(x) * nd;
          const std::uint16_t m = inv[hi - lo];
          inDisparityBlocks(nd,
                            [&](int d, auto n) { storeArmMeans(p_hi + d, p_lo + d, n, m, o + d); });
        }
      };
      // sums(y): the row means of rows start..y summed, for start - 1 <= y <= last.
      auto sums = [&](int y) -> const std::uint16_t* {
        if (y < start) return zero.data();
        return ring.data() + static_cast<std::size_t>((y - start) % slots) * row_len;
      };
      int summed = start - 1;
      for (int y = first; y < end; ++y) {
        for (; summed < std::min(last, y + r); ++summed) {
          rowMeans(summed + 1);
          addRow(sums(summed), means.data(), row_len,
                 ring.data() + static_cast<std::size_t>((summed + 1 - start) % slots) * row_len);
        }
        std::uint8_t* dst = volume + static_cast<std::size_t>(y) * row_len;
        const std::size_t a = static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x) {
          const int lo = y - arms.up[a + x] - 1, hi = y + arms.down[a + x];
          const std::size_t off = static_cast<std::size_t>(x) * nd;
          const std::uint16_t *s_hi = sums(hi) + off, *s_lo = sums(lo) + off;
          const std::uint16_t m = inv[hi - lo];
          inDisparityBlocks(
              nd, [&](int d, auto n) { storeArmMeans(s_hi + d, s_lo + d, n, m, dst + off + d); });
        }
      }
    }
  });
}

}  // namespace msstereo
