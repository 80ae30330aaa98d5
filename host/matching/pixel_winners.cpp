// Winner-takes-all of the aggregated costs in both views, and the left-right check between them
// (matcher v2). The other view's costs are the same volume read along the diagonal d -> x + d, so
// the check costs one extra pass over the volume and no second volume (131 MB at 1280x1024x100).
#include <opencv2/core/utility.hpp>

#include <algorithm>

#include "msstereo/matching.hpp"

namespace msstereo {

PixelWinners pixelWinners(const CostVolume& costs, bool rgb_is_left) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  PixelWinners out;
  out.disparity.create(h, w, CV_16SC1);
  out.margin.create(h, w, CV_32FC1);
  out.other_disparity.create(h, w, CV_16SC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      short* dref = out.disparity.ptr<short>(y);
      float* mref = out.margin.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        int best = 0;
        for (int d = 1; d < nd; ++d)
          if (c[d] < c[best]) best = d;
        if (c[best] >= CostVolume::kMaxCost) {
          dref[x] = -1;
          mref[x] = 0.f;
          continue;
        }
        // The second candidate must be a different match, not the winner's own slope.
        int second = CostVolume::kMaxCost;
        for (int d = 0; d < nd; ++d)
          if (d < best - 1 || d > best + 1) second = std::min<int>(second, c[d]);
        dref[x] = static_cast<short>(best);
        mref[x] = static_cast<float>(second - c[best]) / static_cast<float>(std::max(second, 1));
      }
      // Other view: pixel xo sees reference pixel xo + d (RGB left) or xo - d.
      short* doth = out.other_disparity.ptr<short>(y);
      for (int xo = 0; xo < w; ++xo) {
        int best = -1, best_cost = CostVolume::kMaxCost;
        for (int d = 0; d < nd; ++d) {
          const int xr = rgb_is_left ? xo + d : xo - d;
          if (xr < 0 || xr >= w) break;
          const int v = costs.at(xr, y)[d];
          if (v < best_cost) best_cost = v, best = d;
        }
        doth[xo] = static_cast<short>(best);
      }
    }
  });
  return out;
}

cv::Mat leftRightConsistent(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const short* d = winners.disparity.ptr<short>(y);
    const short* o = winners.other_disparity.ptr<short>(y);
    std::uint8_t* m = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      m[x] = 0;
      if (d[x] < 0) continue;
      const int xo = rgb_is_left ? x - d[x] : x + d[x];
      if (xo < 0 || xo >= w || o[xo] < 0) continue;
      if (std::abs(o[xo] - d[x]) <= tolerance) m[x] = 255;
    }
  }
  return out;
}

}  // namespace msstereo
