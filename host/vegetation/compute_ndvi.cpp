// generateImageNDVI of Algorithm 2: the matcher tells which NIR pixel belongs to each RED pixel.
// The NIR value is interpolated linearly between the two pixels around the subpixel position.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <limits>

#include "msstereo/vegetation.hpp"

namespace msstereo {

cv::Mat computeNdvi(const cv::Mat& disparity, const cv::Mat& red01, const cv::Mat& nir01,
                    bool rgb_is_left, double min_signal) {
  CV_Assert(disparity.type() == CV_32FC1 && red01.type() == CV_32FC1 && nir01.type() == CV_32FC1);
  CV_Assert(disparity.size() == red01.size() && disparity.size() == nir01.size());
  cv::Mat ndvi(disparity.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = disparity.cols;
  const float sign = rgb_is_left ? -1.f : 1.f;
  const float floor_signal = static_cast<float>(min_signal);
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* d = disparity.ptr<float>(y);
      const float* red = red01.ptr<float>(y);
      const float* nir = nir01.ptr<float>(y);
      float* o = ndvi.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        o[x] = nan;
        if (std::isnan(d[x])) continue;
        const float xn = static_cast<float>(x) + sign * d[x];
        if (xn < 0.f || xn > static_cast<float>(w - 1)) continue;
        const int x0 = static_cast<int>(std::floor(xn));
        const int x1 = std::min(x0 + 1, w - 1);
        const float t = xn - static_cast<float>(x0);
        const float n = (1.f - t) * nir[x0] + t * nir[x1];
        const float sum = n + red[x];
        if (sum < floor_signal) continue;
        o[x] = (n - red[x]) / sum;
      }
    }
  });
  return ndvi;
}

}  // namespace msstereo
