// Scene scores (see scene_scores.hpp). The disparity parts reuse scoreDisparity with masks, so
// "bad" means the same thing everywhere in the project.
#include <opencv2/core.hpp>

#include "msstereo/scene_scores.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

double iou(const cv::Mat& pred, const cv::Mat& truth, PixelClass c) {
  long inter = 0, uni = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const auto* p = pred.ptr<std::uint8_t>(y);
    const auto* t = truth.ptr<std::uint8_t>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (t[x] == kClassUnknown) continue;
      const bool in_p = p[x] == c, in_t = t[x] == c;
      inter += in_p && in_t;
      uni += in_p || in_t;
    }
  }
  return uni ? 100.0 * inter / uni : 0.0;
}

}  // namespace

SceneScores scoreScene(const cv::Mat& disparity, const cv::Mat& classes,
                       const cv::Mat& gt_disparity, const cv::Mat& gt_classes,
                       const cv::Mat& thin_mask, const cv::Mat& occlusion) {
  const cv::Size size = gt_disparity.size();
  for (const cv::Mat* m : {&disparity, &classes, &gt_classes, &thin_mask}) {
    if (m->size() != size) throw InputError("scoreScene: image sizes differ from the ground truth");
  }
  if (!occlusion.empty() && occlusion.size() != size) {
    throw InputError("scoreScene: occlusion mask size differs from the ground truth");
  }
  if (classes.type() != CV_8UC1 || gt_classes.type() != CV_8UC1 || thin_mask.type() != CV_8UC1) {
    throw InputError("scoreScene: class images and the thin mask must be 8-bit, one channel");
  }
  SceneScores s;
  cv::Mat visible;
  if (occlusion.empty()) {
    visible = cv::Mat(size, CV_8UC1, cv::Scalar(255));
  } else {
    cv::compare(occlusion, 0, visible, cv::CMP_EQ);
  }
  s.disparity = scoreDisparity(disparity, gt_disparity, visible);
  if (cv::countNonZero(thin_mask) > 0) {
    const DisparityScores thin = scoreDisparity(disparity, gt_disparity, thin_mask);
    s.thin_pixels = thin.known;
    s.thin_recall = thin.known ? 100.0 - thin.bad2 : 0.0;
  }
  s.iou_vegetation = iou(classes, gt_classes, kClassVegetation);
  s.iou_non_vegetation = iou(classes, gt_classes, kClassNonVegetation);
  s.iou_sky = iou(classes, gt_classes, kClassSky);
  return s;
}

}  // namespace msstereo
