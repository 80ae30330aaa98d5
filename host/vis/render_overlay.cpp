#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/traversability.hpp"
#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"

namespace msstereo {

namespace {

// Strong enough to read the classes at a glance, weak enough to still see the scene (paper Fig. 5).
constexpr double kAlpha = 0.45;

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

cv::Mat renderOverlay(const cv::Mat& rgb8, const cv::Mat& classes) {
  if (rgb8.empty() || rgb8.type() != CV_8UC3) {
    throw InputError("renderOverlay: image must be a non-empty CV_8UC3 (BGR) image");
  }
  if (classes.type() != CV_8UC1 || classes.size() != rgb8.size()) {
    throw InputError("renderOverlay: class map must be CV_8UC1 of the image's size " +
                     sizeText(rgb8) + ", got " + sizeText(classes));
  }
  const cv::Vec3d vegetation(255, 0, 0);      // blue (BGR)
  const cv::Vec3d non_vegetation(0, 0, 255);  // red (BGR)
  cv::Mat out = rgb8.clone();
  for (int y = 0; y < out.rows; ++y) {
    const uchar* c = classes.ptr<uchar>(y);
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      const cv::Vec3d* tint = c[x] == kClassVegetation      ? &vegetation
                              : c[x] == kClassNonVegetation ? &non_vegetation
                                                            : nullptr;
      if (tint == nullptr) continue;
      for (int k = 0; k < 3; ++k) {
        px[x][k] = cv::saturate_cast<uchar>((1.0 - kAlpha) * px[x][k] + kAlpha * (*tint)[k]);
      }
    }
  }
  return out;
}

}  // namespace msstereo

namespace msstereo {

cv::Mat markObstacles(const cv::Mat& overlay, const cv::Mat& obstacle_pixels) {
  if (overlay.type() != CV_8UC3 || obstacle_pixels.type() != CV_8UC1 ||
      overlay.size() != obstacle_pixels.size())
    throw InputError("markObstacles: need a CV_8UC3 picture and a CV_8UC1 mask of one size, got " +
                     sizeText(overlay) + " and " + sizeText(obstacle_pixels));
  cv::Mat out = overlay.clone();
  if (cv::countNonZero(obstacle_pixels) == 0) return out;
  // Yellow stands apart from the overlay's blue and red. Blended where the mask is set only (a
  // blend of the whole picture was most of this function's 21-27 ms at 1280x1024), by tables
  // that addWeighted itself fills: every channel value, blended with yellow's 0 and 255.
  cv::Mat ramp(1, 256, CV_8UC3), yellow(1, 256, CV_8UC3, cv::Scalar(0, 255, 255)), table;
  for (int v = 0; v < 256; ++v) ramp.at<cv::Vec3b>(0, v) = cv::Vec3b::all(static_cast<uchar>(v));
  cv::addWeighted(ramp, 0.35, yellow, 0.65, 0, table);
  const cv::Vec3b* blend = table.ptr<cv::Vec3b>(0);
  for (int y = 0; y < out.rows; ++y) {
    const uchar* m = obstacle_pixels.ptr<uchar>(y);
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x)
      if (m[x])
        for (int k = 0; k < 3; ++k) px[x][k] = blend[px[x][k]][k];
  }
  cv::Mat grown;
  cv::dilate(obstacle_pixels, grown, cv::Mat(), cv::Point(-1, -1), 3);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(grown, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), 2);
  return out;
}

}  // namespace msstereo
