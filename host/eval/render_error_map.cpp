// Error map whose colour bands are the bad-N thresholds, so a picture can be read against the
// table: every red pixel is in bad-4, every magenta one is a missing estimate.
#include <cmath>

#include "msstereo/evaluate.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

cv::Mat renderErrorMap(const cv::Mat& estimate, const cv::Mat& ground_truth, const cv::Mat& mask) {
  if (estimate.type() != CV_32FC1 || ground_truth.type() != CV_32FC1 ||
      estimate.size() != ground_truth.size() ||
      (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != estimate.size())))
    throw InputError(
        "renderErrorMap: estimate, ground truth (CV_32FC1) and mask (CV_8UC1) must "
        "have the same size");
  // BGR: dark green, green, yellow, orange, red.
  const cv::Vec3b band[] = {{0, 110, 0}, {0, 210, 0}, {0, 230, 230}, {0, 140, 255}, {0, 0, 230}};
  const double limit[] = {0.5, 1.0, 2.0, 4.0};
  cv::Mat out(estimate.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < estimate.rows; ++y) {
    const float* e = estimate.ptr<float>(y);
    const float* g = ground_truth.ptr<float>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < estimate.cols; ++x) {
      if (!std::isfinite(g[x]) || (m && !m[x])) continue;
      if (!std::isfinite(e[x])) {
        o[x] = {255, 0, 255};
        continue;
      }
      const double err = std::fabs(double(e[x]) - g[x]);
      int b = 0;
      while (b < 4 && err > limit[b]) ++b;
      o[x] = band[b];
    }
  }
  return out;
}

}  // namespace msstereo
