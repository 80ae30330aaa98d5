// Disparity scores in the Middlebury style, used by the demo, the tests and the benchmarks.
#pragma once

#include <opencv2/core.hpp>

namespace msstereo {

struct DisparityScores {
  long known = 0;      ///< ground-truth pixels considered (finite GT, mask set if given)
  long estimated = 0;  ///< of those, pixels with an estimate
  double bad05 = 0, bad1 = 0, bad2 = 0, bad4 = 0;  ///< percent of known pixels; missing = bad
  double mean_error = 0;                           ///< mean |d - gt| over estimated known pixels
  double rms_error = 0;
  double density = 0;  ///< percent of known pixels with an estimate
};

/// Scores a CV_32FC1 estimate (NaN = none) against a CV_32FC1 ground truth (NaN/inf = unknown).
/// `mask` (optional CV_8UC1): only pixels where it is non-zero count.
DisparityScores scoreDisparity(const cv::Mat& estimate, const cv::Mat& ground_truth,
                               const cv::Mat& mask = cv::Mat());

}  // namespace msstereo
