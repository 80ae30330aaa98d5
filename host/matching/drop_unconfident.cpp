// The last step of the disparity: a pixel below the confidence the caller asked for has no
// disparity, and a disparity without a confidence gets the lowest one (DESIGN.md: confidence is
// NaN exactly where there is no disparity). Parallel over rows, without branches in the loop so
// that it vectorises.
#include <opencv2/core/utility.hpp>

#include <cfloat>
#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace msstereo {

void dropUnconfident(cv::Mat& disparity, cv::Mat& confidence, float min_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            disparity.size() == confidence.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = disparity.cols;
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const float conf = c[x] == c[x] ? c[x] : 0.f;  // NaN (a subpixel value without one): 0
        // Not finite: NaN fails the comparison, +-inf exceed FLT_MAX.
        const bool drop = !(std::fabs(d[x]) <= FLT_MAX) || conf < min_confidence;
        d[x] = drop ? nan : d[x];
        c[x] = drop ? nan : conf;
      }
    }
  });
}

}  // namespace msstereo
