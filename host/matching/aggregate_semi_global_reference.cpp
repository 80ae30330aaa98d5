// The obvious loops of the semi-global aggregation, one path at a time, straight from the
// definition in matching.hpp. Slow; kept so that tests hold the vectorised aggregateSemiGlobal
// bit-exact with it.
#include <algorithm>
#include <limits>

#include "matching/semi_global_penalties.hpp"

namespace msstereo {

void aggregateSemiGlobalReference(const CostVolume& costs, const SemiGlobalParams& params,
                                  const cv::Mat& guide, CostVolume& out) {
  const SemiGlobalPenalties pen(params, guide, costs.width, costs.height);
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  auto idx = [&](int x, int y, int d) { return (static_cast<std::size_t>(y) * w + x) * nd + d; };
  const int dirs[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  std::vector<long> sum(costs.cost.size(), 0), L(costs.cost.size());
  for (int r = 0; r < params.paths; ++r) {
    const int dx = dirs[r][0], dy = dirs[r][1];
    // Traversal order so that the previous pixel p - r is done before p.
    for (int iy = 0; iy < h; ++iy) {
      const int y = dy < 0 ? h - 1 - iy : iy;
      for (int ix = 0; ix < w; ++ix) {
        const int x = dx < 0 ? w - 1 - ix : ix;
        const int qx = x - dx, qy = y - dy;
        const bool first = qx < 0 || qx >= w || qy < 0 || qy >= h;
        long prev_min = 0;
        if (!first) {
          prev_min = std::numeric_limits<long>::max();
          for (int k = 0; k < nd; ++k) prev_min = std::min(prev_min, L[idx(qx, qy, k)]);
        }
        const long p2 = first ? 0 : pen.p2At(x, y, qx, qy);
        for (int d = 0; d < nd; ++d) {
          const long c = costs.at(x, y)[d];
          if (first) {
            L[idx(x, y, d)] = c;
            continue;
          }
          long m = L[idx(qx, qy, d)];
          if (d > 0) m = std::min(m, L[idx(qx, qy, d - 1)] + pen.p1);
          if (d + 1 < nd) m = std::min(m, L[idx(qx, qy, d + 1)] + pen.p1);
          m = std::min(m, prev_min + p2);
          L[idx(x, y, d)] = c + m - prev_min;
        }
      }
    }
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += L[i];
  }
  out.width = w;
  out.height = h;
  out.disparities = nd;
  out.cost.resize(costs.cost.size());
  const int shift = params.paths == 8 ? 3 : 2;
  for (std::size_t i = 0; i < sum.size(); ++i)
    out.cost[i] =
        costs.cost[i] >= CostVolume::kMaxCost
            ? static_cast<std::uint8_t>(CostVolume::kMaxCost)
            : static_cast<std::uint8_t>(std::min<long>(sum[i] >> shift, CostVolume::kMaxCost - 1));
}

}  // namespace msstereo
