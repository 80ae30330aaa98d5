// Box aggregation of the pre-match costs (our addition; see AggregationConfig). Sliding sums over
// columns then rows keep it O(1) per cost element whatever the radius.
#include <opencv2/core/utility.hpp>

#include "msstereo/matching.hpp"

namespace msstereo {

void aggregateCosts(const CostVolume& costs, int radius, CostVolume& out) {
  if (radius <= 0) {
    out = costs;
    return;
  }
  if (radius > 7) throw std::invalid_argument("aggregateCosts: radius must be 0..7");
  out.width = costs.width;
  out.height = costs.height;
  out.disparities = costs.disparities;
  out.cost.resize(costs.cost.size());
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  const std::size_t row_len = static_cast<std::size_t>(w) * nd;

  // Each worker owns a band of output rows and its own running column sums.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<std::uint16_t> col(row_len, 0);  // <= 15 rows x 255: fits 16 bits
    std::vector<std::uint16_t> acc(nd);          // <= 225 x 255: fits 16 bits
    auto addRow = [&](int y, int sign) {
      const std::uint8_t* src = costs.cost.data() + static_cast<std::size_t>(y) * row_len;
      if (sign > 0)
        for (std::size_t i = 0; i < row_len; ++i)
          col[i] = static_cast<std::uint16_t>(col[i] + src[i]);
      else
        for (std::size_t i = 0; i < row_len; ++i)
          col[i] = static_cast<std::uint16_t>(col[i] - src[i]);
    };
    int top = std::max(0, rows.start - radius), bottom = std::min(h - 1, rows.start + radius);
    for (int y = top; y <= bottom; ++y) addRow(y, +1);
    for (int y = rows.start; y < rows.end; ++y) {
      const int ny = bottom - top + 1;
      std::uint8_t* dst = out.cost.data() + static_cast<std::size_t>(y) * row_len;
      std::fill(acc.begin(), acc.end(), std::uint16_t{0});
      int left = 0, right = std::min(w - 1, radius);
      for (int x = left; x <= right; ++x)
        for (int d = 0; d < nd; ++d)
          acc[d] = static_cast<std::uint16_t>(acc[d] + col[static_cast<std::size_t>(x) * nd + d]);
      for (int x = 0; x < w; ++x) {
        const int nx = right - left + 1;
        // floor(acc / n) as a float multiply (vectorises; exact: acc < 2^16 and the product is
        // nudged up by less than the gap to the next integer, 1/n).
        const float inv = 1.0f / static_cast<float>(nx * ny) * (1.0f + 1e-6f);
        std::uint8_t* o = dst + static_cast<std::size_t>(x) * nd;
        for (int d = 0; d < nd; ++d)
          o[d] = static_cast<std::uint8_t>(static_cast<float>(acc[d]) * inv);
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
      // Slide the column sums one row down.
      if (y + 1 < rows.end) {
        if (y + radius + 1 < h) addRow(++bottom, +1);
        if (y - radius >= 0) {
          addRow(top, -1);
          ++top;
        }
      }
    }
  });
}

}  // namespace msstereo
