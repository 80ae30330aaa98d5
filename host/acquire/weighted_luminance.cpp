// Weighted mean L* over a grid of cells, sky left out (the exposure measure of Algorithm 1).
#include <opencv2/imgproc.hpp>

#include "msstereo/exposure_control.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

std::vector<double> exposureWeights(const ExposureConfig& config) {
  const int rows = config.grid_rows, cols = config.grid_cols;
  if (rows < 1 || cols < 1)
    throw InputError("exposure grid must have at least 1x1 cells, not " + std::to_string(rows) +
                     "x" + std::to_string(cols));
  if (!config.weights.empty()) {
    if (config.weights.size() != std::size_t(rows) * cols)
      throw InputError("exposure.weights needs " + std::to_string(rows * cols) +
                       " values (grid_rows x grid_cols), not " +
                       std::to_string(config.weights.size()));
    double sum = 0;
    for (const double w : config.weights) {
      if (!(w >= 0)) throw InputError("exposure.weights must not be negative");
      sum += w;
    }
    if (sum <= 0) throw InputError("exposure.weights must have a positive value");
    return config.weights;
  }
  // The ground just in front of the robot matters most: weight grows towards the bottom row and
  // the centre column (1 at the top rim, rows + cols/2 at the low centre).
  std::vector<double> w(std::size_t(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double centre = (cols - 1) * 0.5 - std::abs(c - (cols - 1) * 0.5);
      w[std::size_t(r) * cols + c] = 1.0 + r * (1.0 + centre) / std::max(1.0, (cols - 1) * 0.5);
    }
  return w;
}

double weightedLuminance(const cv::Mat& image8, const cv::Mat& sky, const ExposureConfig& config) {
  CV_Assert(image8.depth() == CV_8U && (image8.channels() == 1 || image8.channels() == 3));
  CV_Assert(sky.empty() || (sky.type() == CV_8UC1 && sky.size() == image8.size()));
  const std::vector<double> weights = exposureWeights(config);
  cv::Mat bgr, luv;
  if (image8.channels() == 1)
    cv::cvtColor(image8, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = image8;
  cv::cvtColor(bgr, luv, cv::COLOR_BGR2Luv);  // 8-bit L is L* * 255 / 100
  cv::Mat l;
  cv::extractChannel(luv, l, 0);
  cv::Mat ground;
  if (!sky.empty()) cv::bitwise_not(sky, ground);
  const int rows = config.grid_rows, cols = config.grid_cols;
  double sum = 0, weight_sum = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const cv::Rect cell(c * l.cols / cols, r * l.rows / rows,
                          (c + 1) * l.cols / cols - c * l.cols / cols,
                          (r + 1) * l.rows / rows - r * l.rows / rows);
      if (cell.area() == 0) continue;
      const double w = weights[std::size_t(r) * cols + c];
      if (ground.empty()) {
        sum += w * cv::mean(l(cell))[0];
        weight_sum += w;
      } else if (cv::countNonZero(ground(cell)) > 0) {
        sum += w * cv::mean(l(cell), ground(cell))[0];
        weight_sum += w;
      }
    }
  if (weight_sum <= 0) return sky.empty() ? 0.0 : weightedLuminance(image8, cv::Mat(), config);
  return sum / weight_sum * 100.0 / 255.0;
}

}  // namespace msstereo
