// The scalar forms of matcher v2's per-pixel stages that the fast ones replaced, for the parity
// tests and the benchmarks' baseline (not installed; the library's own code never calls them).
// Each takes the arguments of the stage of the same name in msstereo/matching.hpp and gives the
// same result there, bit for bit.
#pragma once

#include "msstereo/matching.hpp"

namespace msstereo {

PixelWinners pixelWinnersReference(const CostVolume& costs, bool rgb_is_left);
cv::Mat leftRightConsistentReference(const PixelWinners& winners, bool rgb_is_left, int tolerance);
cv::Mat occludedInOtherViewReference(const PixelWinners& winners, bool rgb_is_left, int tolerance);
int removeSpecklesReference(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step);
void fillMissingDisparityReference(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                                   const cv::Mat& background, float max_confidence);
FusedDisparity fuseDisparityReference(const PixelWinners& winners, const cv::Mat& consistent,
                                      const Superpixels& superpixels,
                                      const SuperpixelDisparity& fallback,
                                      const cv::Mat& invalid_mask, const PixelMatchConfig& config);
/// The pipeline's last step (run_pipeline.cpp): confidence NaN -> 0, then disparity and
/// confidence NaN where the disparity is not finite or the confidence is below min_confidence.
void dropUnconfidentReference(cv::Mat& disparity, cv::Mat& confidence, float min_confidence);

}  // namespace msstereo
