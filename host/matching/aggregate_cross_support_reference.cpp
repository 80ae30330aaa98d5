// aggregateCrossSupport from its definition (matching.hpp), one pixel and disparity at a time.
// Slow; kept so that tests hold the banded, in-place version bit-exact with it.
#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

void aggregateCrossSupportReference(const CostVolume& costs, const CrossArms& arms,
                                    CostVolume& out) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  if (arms.width != w || arms.height != h)
    throw std::invalid_argument("aggregateCrossSupportReference: arms do not fit the volume");
  CostVolume rows = costs;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int x0 = x - arms.left[i], x1 = x + arms.right[i];
      for (int d = 0; d < nd; ++d) {
        int sum = 0;
        for (int q = x0; q <= x1; ++q) sum += costs.at(q, y)[d];
        rows.at(x, y)[d] = static_cast<std::uint8_t>(sum / (x1 - x0 + 1));
      }
    }
  CostVolume result = rows;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int y0 = y - arms.up[i], y1 = y + arms.down[i];
      for (int d = 0; d < nd; ++d) {
        int sum = 0;
        for (int q = y0; q <= y1; ++q) sum += rows.at(x, q)[d];
        result.at(x, y)[d] = static_cast<std::uint8_t>(sum / (y1 - y0 + 1));
      }
    }
  out = std::move(result);
}

}  // namespace msstereo
