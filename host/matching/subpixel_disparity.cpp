// generateSubpixelDisparityMap of Algorithm 2: around each pixel's approximate (superpixel)
// disparity, the pre-match costs are searched and a parabola through the minimum and its two
// neighbours gives the subpixel position. The search radius lets a pixel deviate from its
// superpixel's single value (slanted surfaces), which the paper implies by searching per pixel.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <limits>

#include "matching/round_half_away.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {

float parabolaOffset(float c_minus, float c0, float c_plus) {
  const float denom = c_minus - 2.f * c0 + c_plus;
  if (denom <= 0.f) return 0.f;  // flat or not a minimum: keep the integer position
  const float off = 0.5f * (c_minus - c_plus) / denom;
  return std::max(-0.5f, std::min(0.5f, off));
}

// How far ahead parabolaInputs asks for the costs: about the latency of a memory read in pixels.
constexpr int kPrefetchPixels = 16;

void parabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius,
                    cv::Mat& out) {
  CV_Assert(coarse_disparity.type() == CV_32FC1 && coarse_disparity.cols == costs.width &&
            coarse_disparity.rows == costs.height && radius >= 0);
  out.create(coarse_disparity.size(), CV_16SC4);
  const int nd = costs.disparities;
  const float limit = static_cast<float>(nd) + 1.f;  // beyond it, clamping gives nd - 1 anyway
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* in = coarse_disparity.ptr<float>(y);
      cv::Vec4s* o = out.ptr<cv::Vec4s>(y);
      for (int x = 0; x < out.cols; ++x) {
        // The costs read depend on the coarse value, an access pattern the hardware prefetchers
        // do not follow: the line of a pixel kPrefetchPixels ahead is requested now (measured:
        // 10.2 -> 7.8 ms at 1280x1024 x 100; its exact line or both of its lines: no better).
        if (x + kPrefetchPixels < out.cols)
          __builtin_prefetch(costs.at(x + kPrefetchPixels, y) + nd / 2);
        if (!std::isfinite(in[x])) {
          o[x] = cv::Vec4s(-1, CostVolume::kMaxCost, CostVolume::kMaxCost, CostVolume::kMaxCost);
          continue;
        }
        const std::uint8_t* c = costs.at(x, y);
        // Clamped so a coarse value outside 0..max still searches inside this pixel's costs.
        const int r = roundHalfAway(std::max(-1.f, std::min(limit, in[x])));
        const int d0 = std::min(nd - 1, std::max(0, r));
        const int lo = std::max(0, d0 - radius), hi = std::min(nd - 1, d0 + radius);
        int best = lo;
        for (int d = lo + 1; d <= hi; ++d)
          if (c[d] < c[best]) best = d;
        o[x] = cv::Vec4s(static_cast<short>(best), best > 0 ? c[best - 1] : CostVolume::kMaxCost,
                         c[best], best < nd - 1 ? c[best + 1] : CostVolume::kMaxCost);
      }
    }
  });
}

cv::Mat subpixelFromParabola(const cv::Mat& parabola_inputs, int disparities) {
  CV_Assert(parabola_inputs.type() == CV_16SC4);
  cv::Mat out(parabola_inputs.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const cv::Vec4s* in = parabola_inputs.ptr<cv::Vec4s>(y);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < out.cols; ++x) {
        const int best = in[x][0];
        if (best < 0 || in[x][2] >= CostVolume::kMaxCost) {
          o[x] = nan;
          continue;
        }
        float off = 0.f;
        if (best > 0 && best < disparities - 1) off = parabolaOffset(in[x][1], in[x][2], in[x][3]);
        o[x] = static_cast<float>(best) + off;
      }
    }
  });
  return out;
}

cv::Mat subpixelDisparity(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius) {
  cv::Mat inputs;
  parabolaInputs(coarse_disparity, costs, radius, inputs);
  return subpixelFromParabola(inputs, costs.disparities);
}

}  // namespace msstereo
