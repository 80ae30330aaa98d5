// Sky mask of Algorithm 1. The paper leaves the colour ranges and the "lower part" open; our
// choices are in SkyConfig. We also keep only regions touching the top of the allowed band, since
// an isolated bright blue-grey patch inside the scene (a car, a wall) is not sky.
#include <opencv2/imgproc.hpp>

#include "msstereo/preprocess.hpp"

namespace msstereo {

cv::Mat computeSkyMask(const cv::Mat& rgb8, const SkyConfig& config, int first_row) {
  CV_Assert(rgb8.type() == CV_8UC3);
  cv::Mat mask_full = cv::Mat::zeros(rgb8.size(), CV_8UC1);
  if (!config.enabled) return mask_full;

  const int factor = std::max(1, config.downscale);
  cv::Mat small;
  cv::resize(rgb8, small,
             cv::Size(std::max(1, rgb8.cols / factor), std::max(1, rgb8.rows / factor)), 0, 0,
             cv::INTER_AREA);
  if (config.blur_sigma > 0) cv::GaussianBlur(small, small, cv::Size(0, 0), config.blur_sigma);
  cv::Mat hsv;
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);

  cv::Mat sky = cv::Mat::zeros(small.size(), CV_8UC1);
  const int last_row = static_cast<int>(small.rows * config.never_sky_below);
  for (int y = 0; y < std::min(last_row, small.rows); ++y) {
    const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(y);
    std::uint8_t* out = sky.ptr<std::uint8_t>(y);
    for (int x = 0; x < small.cols; ++x) {
      const int h = row[x][0], s = row[x][1], v = row[x][2];
      if (v < config.value_min) continue;
      const bool bluish =
          h >= config.blue_hue_min && h <= config.blue_hue_max && s <= config.blue_saturation_max;
      const bool greyish = s <= config.grey_saturation_max;
      if (bluish || greyish) out[x] = 255;
    }
  }

  first_row = std::max(0, std::min(first_row, rgb8.rows));
  if (config.connected_to_top) {
    // Flood from every sky pixel of the first row that sees the scene (the first whole small row
    // below a gray card); whatever is not reached is dropped. A card that hides the top rows
    // would otherwise leave no sky to start from.
    const int seed_row = std::min(sky.rows - 1, (first_row + factor - 1) / factor);
    cv::Mat reached = cv::Mat::zeros(sky.rows + 2, sky.cols + 2, CV_8UC1);
    for (int x = 0; x < sky.cols; ++x) {
      if (sky.at<std::uint8_t>(seed_row, x) && !reached.at<std::uint8_t>(seed_row + 1, x + 1)) {
        cv::floodFill(sky, reached, cv::Point(x, seed_row), 255, nullptr, 0, 0,
                      4 | cv::FLOODFILL_MASK_ONLY | (1 << 8));
      }
    }
    sky = reached(cv::Rect(1, 1, sky.cols, sky.rows)).clone();
    sky.setTo(255, sky);
  }

  cv::resize(sky, mask_full, rgb8.size(), 0, 0, cv::INTER_NEAREST);
  // Re-apply the lower limit at full resolution so rounding of the small image cannot leak.
  const int full_last = static_cast<int>(rgb8.rows * config.never_sky_below);
  if (full_last < rgb8.rows) mask_full.rowRange(std::max(0, full_last), rgb8.rows).setTo(0);
  mask_full.rowRange(0, first_row).setTo(0);  // the card, not the sky
  if (config.edge_max > 0) {
    // The mask is found at 1/downscale, where a rod or a thin post against the sky vanishes into
    // it. Sky has no sharp edges: pixels within two pixels of a full-resolution edge are not sky,
    // which carves such obstacles back out.
    cv::Mat gray, grad;
    cv::cvtColor(rgb8, gray, cv::COLOR_BGR2GRAY);
    cv::morphologyEx(gray, grad, cv::MORPH_GRADIENT, cv::Mat());
    cv::Mat edges = grad > config.edge_max;
    cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
    mask_full.setTo(0, edges);
  }
  return mask_full;
}

}  // namespace msstereo
