// Gradient magnitude |d/dx| + |d/dy| (3x3 Sobel) of a gray image. Its sign-free value is the same
// whether an edge goes from dark to bright or bright to dark, so an edge keeps its place and
// strength ranking when the two bands invert their contrast (a leaf: dark in red, bright in NIR).
#include <opencv2/imgproc.hpp>

#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

cv::Mat gradientMagnitude(const cv::Mat& gray8) {
  if (gray8.type() != CV_8UC1) throw std::invalid_argument("gradientMagnitude: need CV_8UC1");
  cv::Mat gx, gy, out;
  cv::Sobel(gray8, gx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(gray8, gy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  out.create(gray8.size(), CV_16UC1);
  for (int y = 0; y < gray8.rows; ++y) {
    const short* a = gx.ptr<short>(y);
    const short* b = gy.ptr<short>(y);
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    // |Sobel| <= 1020 per direction: the sum fits 16 bits.
    for (int x = 0; x < gray8.cols; ++x)
      o[x] = static_cast<std::uint16_t>(std::abs(int(a[x])) + std::abs(int(b[x])));
  }
  return out;
}

}  // namespace msstereo
