// Automatic exposure of Algorithm 1: a weighted mean luminance of the frame (LUV, grid of cells,
// sky excluded) driven to a target by one PID controller per camera.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "msstereo/config.hpp"

namespace msstereo {

struct ExposureConfig {
  bool enabled = true;
  double target_l = 50.0;  ///< target weighted L* (LUV lightness, 0..100)
  int grid_rows = 5;       ///< the frame is split into grid_rows x grid_cols cells
  int grid_cols = 5;
  /// Weight per cell, row-major (grid_rows * grid_cols values); empty = the default with the
  /// largest weight at the low centre (the ground in front of the robot) and 1 at the rim.
  std::vector<double> weights;
  /// PID gains on the error (target - measured, in L* units); the controller output is the
  /// exposure in stops (log2) relative to the exposure at start.
  double kp = 0.015;
  double ki = 0.015;
  double kd = 0.0;
  double integral_limit = 400.0;  ///< |integral of the error| never exceeds this (anti-windup)
};

/// The cell weights actually used: `config.weights` when given (checked: count and >= 0, at least
/// one > 0; InputError otherwise), else the default pyramid. Row-major, grid_rows * grid_cols.
std::vector<double> exposureWeights(const ExposureConfig& config);

/// Weighted mean L* of an 8-bit image (BGR or gray), pixels where `sky` (CV_8UC1, 255 = sky,
/// same size, may be empty) is set left out. Each cell's mean L* counts with its weight; a cell
/// that is all sky drops out and the other weights are renormalised. When every pixel is sky the
/// whole frame is used (there is nothing else to expose for).
double weightedLuminance(const cv::Mat& image8, const cv::Mat& sky, const ExposureConfig& config);

/// The sky mask the exposure loop leaves out: the pipeline's computeSkyMask without its edge test
/// (sky.edge_max), which keeps obstacle tops out of the sky for matching but would let the bright
/// band along the horizon into the exposure measure.
cv::Mat exposureSkyMask(const cv::Mat& rgb8, const SkyConfig& sky);

/// Discrete PID on log2(exposure) with conditional integration (the integral only grows while
/// the output is not held at a limit, or when the error pulls it back inside) and the output
/// clamped to the camera's exposure range.
class PidController {
 public:
  /// `initial_us`: exposure at start; `min_us`/`max_us`: the camera's range (microseconds).
  PidController(const ExposureConfig& config, double initial_us, double min_us, double max_us);

  /// One frame: `measured_l` is the weighted luminance of the frame taken with the current
  /// exposure. Returns the exposure for the next frame (microseconds, within the range).
  double update(double measured_l);

  double exposure() const { return exposure_us_; }

 private:
  ExposureConfig config_;
  double base_log2_, min_log2_, max_log2_;
  double integral_ = 0, previous_error_ = 0;
  bool first_ = true;
  double exposure_us_;
};

}  // namespace msstereo
