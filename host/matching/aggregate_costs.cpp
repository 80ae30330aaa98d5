// Box aggregation of the pre-match costs (our addition; see AggregationConfig). Sliding sums over
// columns then rows keep it O(1) per cost element whatever the radius.
//
// In place (out is the input) the volume is not copied: each band of rows writes a finished row
// back only once no row of the band still needs the row's original costs (r rows later), and the
// r rows on either side of a band, which the neighbouring bands overwrite, are saved before any
// band starts. That saves one 132 MB volume at 1280x1024 x 101 for a few rows of scratch.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstring>

#include "matching/row_bands.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// floor(acc / n) of one pixel's window sums, as a float multiply by `inv` (exact: acc < 2^16 and
// inv is nudged up by less than the gap to the next integer, 1/n). A function of its own with
// restrict pointers: inline in the loop below, the byte stores could alias everything the loop
// read through references (nd, the sums' pointer), so the compiler reloaded them at every
// element and left the loop scalar: two thirds of the box filter's time.
inline void storeWindowMeans(const std::uint16_t* __restrict acc, int nd, float inv,
                             std::uint8_t* __restrict out) {
  for (int d = 0; d < nd; ++d) out[d] = static_cast<std::uint8_t>(static_cast<float>(acc[d]) * inv);
}

}  // namespace

void aggregateCosts(const CostVolume& costs, int radius, CostVolume& out) {
  if (radius <= 0) {
    if (&out != &costs) out = costs;
    return;
  }
  if (radius > 7) throw std::invalid_argument("aggregateCosts: radius must be 0..7");
  const bool in_place = &out == &costs;
  out.width = costs.width;
  out.height = costs.height;
  out.disparities = costs.disparities;
  out.cost.resize(costs.cost.size());
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  if (h == 0 || w == 0 || nd == 0) return;
  const std::size_t row_len = static_cast<std::size_t>(w) * nd;
  std::uint8_t* const volume = out.cost.data();  // == costs.cost.data() in place

  // The result does not depend on the split: every band starts its sums from the original costs.
  RowBands row_bands(h);
  if (in_place) row_bands.saveHalos(volume, row_len, radius);

  cv::parallel_for_(cv::Range(0, row_bands.count), [&](const cv::Range& range) {
    std::vector<std::uint16_t> col(row_len, 0);  // <= 15 rows x 255: fits 16 bits
    std::vector<std::uint16_t> acc(nd);          // <= 225 x 255: fits 16 bits
    // In place: finished rows wait here (row y in slot y % (r + 1)) until their input is dead.
    std::vector<std::uint8_t> pending(in_place ? (radius + 1) * row_len : 0);
    for (int b = range.start; b < range.end; ++b) {
      const int first = row_bands.start(b), end = row_bands.start(b + 1);
      // The original costs of row y (first - r <= y < end + r).
      auto source = [&](int y) { return row_bands.original(b, y, costs.cost.data(), row_len); };
      auto target = [&](int y) -> std::uint8_t* {
        if (!in_place) return volume + static_cast<std::size_t>(y) * row_len;
        return pending.data() + (y % (radius + 1)) * row_len;
      };
      auto flush = [&](int y) {
        if (in_place && y >= first)
          std::memcpy(volume + static_cast<std::size_t>(y) * row_len, target(y), row_len);
      };
      auto addRow = [&](int y, int sign) {
        const std::uint8_t* src = source(y);
        if (sign > 0)
          for (std::size_t i = 0; i < row_len; ++i)
            col[i] = static_cast<std::uint16_t>(col[i] + src[i]);
        else
          for (std::size_t i = 0; i < row_len; ++i)
            col[i] = static_cast<std::uint16_t>(col[i] - src[i]);
      };
      std::fill(col.begin(), col.end(), std::uint16_t{0});
      int top = std::max(0, first - radius), bottom = std::min(h - 1, first + radius);
      for (int y = top; y <= bottom; ++y) addRow(y, +1);
      for (int y = first; y < end; ++y) {
        const int ny = bottom - top + 1;
        std::uint8_t* dst = target(y);
        std::fill(acc.begin(), acc.end(), std::uint16_t{0});
        int left = 0, right = std::min(w - 1, radius);
        for (int x = left; x <= right; ++x)
          for (int d = 0; d < nd; ++d)
            acc[d] = static_cast<std::uint16_t>(acc[d] + col[static_cast<std::size_t>(x) * nd + d]);
        for (int x = 0; x < w; ++x) {
          const int nx = right - left + 1;
          const float inv = 1.0f / static_cast<float>(nx * ny) * (1.0f + 1e-6f);
          storeWindowMeans(acc.data(), nd, inv, dst + static_cast<std::size_t>(x) * nd);
          // Slide the window one column to the right.
          if (x + radius + 1 < w) {
            ++right;
            const std::uint16_t* c = col.data() + static_cast<std::size_t>(right) * nd;
            for (int d = 0; d < nd; ++d) acc[d] = static_cast<std::uint16_t>(acc[d] + c[d]);
          }
          if (x - radius >= 0) {
            const std::uint16_t* c = col.data() + static_cast<std::size_t>(left) * nd;
            for (int d = 0; d < nd; ++d) acc[d] = static_cast<std::uint16_t>(acc[d] - c[d]);
            ++left;
          }
        }
        // Slide the column sums one row down; row y - r's original is then no longer needed.
        if (y + 1 < end) {
          if (y + radius + 1 < h) addRow(++bottom, +1);
          if (y - radius >= 0) {
            addRow(top, -1);
            ++top;
          }
          flush(y - radius);
        }
      }
      for (int y = std::max(first, end - 1 - radius); y < end; ++y) flush(y);
    }
  });
}

}  // namespace msstereo
