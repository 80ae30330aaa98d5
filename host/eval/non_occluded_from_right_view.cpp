// Occlusion from two ground truths: a left pixel is visible in the right view exactly when the
// right view's ground truth at its match agrees with it (the classic left-right check, applied to
// the truth instead of an estimate).
#include <cmath>

#include "msstereo/evaluate.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

cv::Mat nonOccludedFromRightView(const cv::Mat& gt_left, const cv::Mat& gt_right,
                                 double tolerance) {
  if (gt_left.type() != CV_32FC1 || gt_right.type() != CV_32FC1 ||
      gt_left.size() != gt_right.size())
    throw InputError("left and right ground truth must be CV_32FC1 images of the same size");
  cv::Mat visible(gt_left.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < gt_left.rows; ++y) {
    const float* l = gt_left.ptr<float>(y);
    const float* r = gt_right.ptr<float>(y);
    std::uint8_t* v = visible.ptr<std::uint8_t>(y);
    for (int x = 0; x < gt_left.cols; ++x) {
      if (!std::isfinite(l[x])) continue;
      const long xr = std::lround(x - double(l[x]));
      if (xr < 0 || xr >= gt_left.cols || !std::isfinite(r[xr])) continue;
      if (std::fabs(double(r[xr]) - l[x]) <= tolerance) v[x] = 255;
    }
  }
  return visible;
}

}  // namespace msstereo
