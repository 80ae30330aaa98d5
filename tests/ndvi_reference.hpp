// The NDVI tests' reference input: an 8- or 16-bit channel as the unit floats computeNdvi takes,
// by the obvious division (the library's table-based path must give the same numbers).
#pragma once

#include <opencv2/core.hpp>

namespace msstereo::test {

inline cv::Mat unitScaled(const cv::Mat& channel) {
  cv::Mat out;
  channel.convertTo(out, CV_32F);
  const float full = channel.depth() == CV_16U ? 65535.f : 255.f;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) out.at<float>(y, x) /= full;
  return out;
}

}  // namespace msstereo::test
