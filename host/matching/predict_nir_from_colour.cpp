// The NIR image the colour model predicts, for the RGB view's second-cost descriptors: an image
// whose brightness relates to the NIR view's as a same-band image does (up to the model's error),
// so that a self-similarity pattern of both views describes the same structure.
#include <opencv2/core/utility.hpp>

#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

cv::Mat predictNirFromColour(const cv::Mat& rgb8, const ColourToNirModel& model) {
  if (rgb8.type() != CV_8UC3)
    throw std::invalid_argument("predictNirFromColour: rgb8 must be 8UC3");
  cv::Mat out(rgb8.size(), CV_8UC1);
  // In float and scaled by 255 once: the weights' magnitudes stay within float's precision for
  // any plausible fit, and the result is rounded to 8 bits.
  std::array<float, ColourToNirModel::kTerms> w;
  for (int k = 0; k < ColourToNirModel::kTerms; ++k)
    w[k] = static_cast<float>(model.weights[k] * 255.0);
  constexpr float kScale = 1.0f / 255.0f;
  cv::parallel_for_(cv::Range(0, rgb8.rows), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const cv::Vec3b* in = rgb8.ptr<cv::Vec3b>(y);
      std::uint8_t* o = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < rgb8.cols; ++x) {
        const float b = in[x][0] * kScale, g = in[x][1] * kScale, r = in[x][2] * kScale;
        float v = w[0] + w[1] * r + w[2] * g + w[3] * b + w[4] * r * r + w[5] * g * g +
                  w[6] * b * b + w[7] * r * g + w[8] * r * b + w[9] * g * b;
        v = v > 0.0f ? (v < 255.0f ? v : 255.0f) : 0.0f;  // NaN too goes to 0
        o[x] = static_cast<std::uint8_t>(v + 0.5f);
      }
    }
  });
  return out;
}

}  // namespace msstereo
