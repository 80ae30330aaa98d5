// Gray-card gains: per-channel factors that bring the card to its known values.
#include <algorithm>
#include <cmath>

#include "msstereo/gray_card.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

cv::Rect grayCardRect(const GrayCardConfig& config, cv::Size size) {
  const cv::Rect wanted(
      int(std::lround(config.x * size.width)), int(std::lround(config.y * size.height)),
      int(std::lround(config.width * size.width)), int(std::lround(config.height * size.height)));
  const cv::Rect rect = wanted & cv::Rect(0, 0, size.width, size.height);
  if (rect.area() == 0)
    throw InputError("gray_card region (x " + std::to_string(config.x) + ", y " +
                     std::to_string(config.y) + ", width " + std::to_string(config.width) +
                     ", height " + std::to_string(config.height) + ") is empty in a " +
                     std::to_string(size.width) + "x" + std::to_string(size.height) + " image");
  return rect;
}

std::vector<double> grayCardGains(const cv::Mat& image, const cv::Rect& card,
                                  const std::vector<double>& reference) {
  CV_Assert(image.depth() == CV_8U || image.depth() == CV_16U);
  if (int(reference.size()) != image.channels())
    throw InputError("gray card reference has " + std::to_string(reference.size()) +
                     " values for an image of " + std::to_string(image.channels()) + " channels");
  const double full = image.depth() == CV_8U ? 255.0 : 65535.0;
  std::vector<cv::Mat> channels;
  cv::split(image(card), channels);
  // A pixel saturated in any channel says nothing about that channel's gain.
  cv::Mat unsaturated(card.size(), CV_8UC1, cv::Scalar(255));
  for (const auto& ch : channels) unsaturated &= ch < full;
  if (cv::countNonZero(unsaturated) == 0)
    throw InputError("gray card region is saturated throughout: the exposure is too long");
  std::vector<double> gains;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const double mean = cv::mean(channels[i], unsaturated)[0] / full;
    if (mean < 0.01)
      throw InputError("gray card region is too dark in channel " + std::to_string(i) + " (mean " +
                       std::to_string(mean * 100) + " % of full scale)");
    gains.push_back(reference[i] / mean);
  }
  return gains;
}

cv::Mat applyChannelGains(const cv::Mat& image, const std::vector<double>& gains) {
  CV_Assert(int(gains.size()) == image.channels());
  std::vector<cv::Mat> channels;
  cv::split(image, channels);
  for (std::size_t i = 0; i < channels.size(); ++i)
    channels[i].convertTo(channels[i], channels[i].depth(), gains[i]);  // saturating
  cv::Mat out;
  cv::merge(channels, out);
  return out;
}

}  // namespace msstereo
