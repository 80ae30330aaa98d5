// Winner-takes-all of the aggregated costs in both views, and the left-right check between them
// (matcher v2). The other view's costs are the same volume read along the diagonal d -> x + d, so
// the check costs one extra pass over the volume and no second volume (131 MB at 1280x1024x100).
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {

PixelWinners pixelWinners(const CostVolume& costs, bool rgb_is_left) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  PixelWinners out;
  out.disparity.create(h, w, CV_16SC1);
  out.margin.create(h, w, CV_32FC1);
  out.other_disparity.create(h, w, CV_16SC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<int> row_best;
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
      // Other view: pixel xo sees reference pixel xo + d (RGB left) or xo - d. Scattered from
      // the reference pixels in memory order (one sequential pass over the row's costs); the
      // first of equal costs in d wins, as in the reference view: with RGB left a given xo
      // meets its candidates in increasing d (strict <), with RGB right in decreasing d (<=).
      short* doth = out.other_disparity.ptr<short>(y);
      std::vector<int>& best_cost = row_best;
      best_cost.assign(w, CostVolume::kMaxCost);
      std::fill(doth, doth + w, static_cast<short>(-1));
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        for (int d = 0; d < nd; ++d) {
          const int xo = rgb_is_left ? x - d : x + d;
          if (xo < 0 || xo >= w) break;
          const int v = c[d];
          if (v < best_cost[xo] || (!rgb_is_left && v == best_cost[xo] && doth[xo] >= 0)) {
            best_cost[xo] = v;
            doth[xo] = static_cast<short>(d);
          }
        }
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

cv::Mat occludedInOtherView(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out = cv::Mat::zeros(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const short* d = winners.disparity.ptr<short>(y);
    const short* o = winners.other_disparity.ptr<short>(y);
    std::uint8_t* m = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (d[x] < 0) continue;
      const int xo = rgb_is_left ? x - d[x] : x + d[x];
      if (xo >= 0 && xo < w && o[xo] > d[x] + tolerance) m[x] = 255;
    }
  }
  return out;
}

}  // namespace msstereo
