// Scores of a pipeline result on a simulated scene: disparity (bad-2, density) over the pixels the
// right camera also sees, the thin-object score, and per-class IoU of the NDVI classification.
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/evaluate.hpp"

namespace msstereo {

struct SceneScores {
  DisparityScores disparity;  ///< over known, non-occluded ground truth; missing = bad
  long thin_pixels = 0;       ///< thin-object pixels with known ground truth
  /// Thin-object score: percent of thin pixels whose estimate is within 2 px (missing = miss),
  /// i.e. 100 - bad-2 over the thin mask. 0 when the scene has no thin object.
  double thin_recall = 0;
  /// Intersection over union, in percent, of predicted and true class per class, over the pixels
  /// whose true class is known; a pixel the pipeline left unknown counts against every class.
  double iou_vegetation = 0, iou_non_vegetation = 0, iou_sky = 0;
};

/// `disparity` CV_32FC1 (NaN = none) and `classes` CV_8UC1 PixelClass from the pipeline;
/// `gt_disparity` (NaN = unknown), `gt_classes`, `thin_mask` and `occlusion` (255 = hidden in the
/// right view; may be empty) from the renderer. Throws InputError when the sizes differ.
SceneScores scoreScene(const cv::Mat& disparity, const cv::Mat& classes,
                       const cv::Mat& gt_disparity, const cv::Mat& gt_classes,
                       const cv::Mat& thin_mask, const cv::Mat& occlusion = cv::Mat());

}  // namespace msstereo
