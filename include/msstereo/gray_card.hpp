// Gray-card colour correction: a card of known reflectance in a fixed part of the view (the paper
// mounts it at the top, on the lens hood) gives per-channel gains that bring it to its known
// values; the same gains then correct the whole frame used for NDVI.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace msstereo {

struct GrayCardConfig {
  bool enabled = false;  ///< off unless a card is mounted
  /// Card region as fractions of the image size: x, y, width, height (default: a strip at the
  /// top centre).
  double x = 0.35, y = 0.0, width = 0.3, height = 0.06;
  /// Known card values on a 0..1 scale of the full range: BGR for the colour camera.
  std::vector<double> rgb_reference = {0.5, 0.5, 0.5};
  double nir_reference = 0.5;  ///< the card's known value in the NIR camera
};

/// The card region in pixels for an image of `size` (clipped to the image; InputError when it is
/// empty).
cv::Rect grayCardRect(const GrayCardConfig& config, cv::Size size);

/// Per-channel gains (one per channel of `image`, 8 or 16 bit) that bring the mean of the card
/// region to `reference` (one value per channel, 0..1 of full scale). Saturated pixels are left
/// out of the means. InputError when the region is dark (mean below 1 % of full scale) or
/// saturated throughout.
std::vector<double> grayCardGains(const cv::Mat& image, const cv::Rect& card,
                                  const std::vector<double>& reference);

/// `image` with each channel multiplied by its gain (same type, saturating).
cv::Mat applyChannelGains(const cv::Mat& image, const std::vector<double>& gains);

}  // namespace msstereo
