// Middlebury-style disparity scores: a missing estimate counts as bad, so density cannot be
// traded for accuracy unnoticed.
#include <cmath>

#include "msstereo/evaluate.hpp"

namespace msstereo {

DisparityScores scoreDisparity(const cv::Mat& estimate, const cv::Mat& ground_truth,
                               const cv::Mat& mask) {
  CV_Assert(estimate.type() == CV_32FC1 && ground_truth.type() == CV_32FC1);
  CV_Assert(estimate.size() == ground_truth.size());
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == estimate.size()));
  DisparityScores s;
  long b05 = 0, b1 = 0, b2 = 0, b4 = 0;
  double sum = 0, sum_sq = 0;
  for (int y = 0; y < estimate.rows; ++y) {
    const float* e = estimate.ptr<float>(y);
    const float* g = ground_truth.ptr<float>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < estimate.cols; ++x) {
      if (!std::isfinite(g[x]) || (m && !m[x])) continue;
      ++s.known;
      if (!std::isfinite(e[x])) {
        ++b05, ++b1, ++b2, ++b4;
        continue;
      }
      ++s.estimated;
      const double err = std::fabs(double(e[x]) - g[x]);
      sum += err;
      sum_sq += err * err;
      b05 += err > 0.5, b1 += err > 1.0, b2 += err > 2.0, b4 += err > 4.0;
    }
  }
  if (s.known > 0) {
    const double k = 100.0 / s.known;
    s.bad05 = b05 * k, s.bad1 = b1 * k, s.bad2 = b2 * k, s.bad4 = b4 * k;
    s.density = s.estimated * k;
  }
  if (s.estimated > 0) {
    s.mean_error = sum / s.estimated;
    s.rms_error = std::sqrt(sum_sq / s.estimated);
  }
  return s;
}

}  // namespace msstereo
