// generateSubpixelDisparityMap of Algorithm 2: around each pixel's approximate (superpixel)
// disparity, the pre-match costs are searched and a parabola through the minimum and its two
// neighbours gives the subpixel position. The search radius lets a pixel deviate from its
// superpixel's single value (slanted surfaces), which the paper implies by searching per pixel.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace msstereo {

float parabolaOffset(float c_minus, float c0, float c_plus) {
  const float denom = c_minus - 2.f * c0 + c_plus;
  if (denom <= 0.f) return 0.f;  // flat or not a minimum: keep the integer position
  const float off = 0.5f * (c_minus - c_plus) / denom;
  return std::max(-0.5f, std::min(0.5f, off));
}

cv::Mat subpixelDisparity(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius) {
  CV_Assert(coarse_disparity.type() == CV_32FC1 && coarse_disparity.cols == costs.width &&
            coarse_disparity.rows == costs.height);
  cv::Mat out(coarse_disparity.size(), CV_32FC1);
  const int nd = costs.disparities;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* in = coarse_disparity.ptr<float>(y);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < out.cols; ++x) {
        if (std::isnan(in[x])) {
          o[x] = nan;
          continue;
        }
        const std::uint8_t* c = costs.at(x, y);
        if (!std::isfinite(in[x])) {
          o[x] = nan;
          continue;
        }
        // Clamped so a coarse value outside 0..max still searches inside this pixel's costs.
        const int d0 = std::min(nd - 1, std::max(0, static_cast<int>(std::lround(in[x]))));
        const int lo = std::max(0, d0 - radius), hi = std::min(nd - 1, d0 + radius);
        int best = lo;
        for (int d = lo + 1; d <= hi; ++d)
          if (c[d] < c[best]) best = d;
        if (c[best] >= CostVolume::kMaxCost) {
          o[x] = nan;  // the match would lie outside the NIR image
          continue;
        }
        float off = 0.f;
        if (best > 0 && best < nd - 1) off = parabolaOffset(c[best - 1], c[best], c[best + 1]);
        o[x] = static_cast<float>(best) + off;
      }
    }
  });
  return out;
}

}  // namespace msstereo
