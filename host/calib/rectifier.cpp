// Rectification maps and rectified geometry from a stereo calibration.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "msstereo/calibration.hpp"

namespace msstereo {
namespace {

void requireMatrix(const cv::Mat& m, const char* name, int rows, int cols) {
  if (m.empty() || (rows > 0 && (m.rows != rows || m.cols != cols))) {
    throw InputError(std::string("stereo calibration: ") + name + " is missing or has shape " +
                     std::to_string(m.rows) + "x" + std::to_string(m.cols));
  }
}

// Share of the rectified image whose source pixel lies inside the camera image: a wrong
// distortion model or a broken calibration maps most of the view outside (a black image).
double insideShare(const cv::Mat& map_x, const cv::Mat& map_y, cv::Size size) {
  long inside = 0;
  for (int y = 0; y < map_x.rows; ++y) {
    const float* mx = map_x.ptr<float>(y);
    const float* my = map_y.ptr<float>(y);
    for (int x = 0; x < map_x.cols; ++x)
      inside += mx[x] >= 0 && my[x] >= 0 && mx[x] <= size.width - 1 && my[x] <= size.height - 1;
  }
  return map_x.total() ? static_cast<double>(inside) / map_x.total() : 0.0;
}

}  // namespace

Rectifier Rectifier::create(const StereoCalibration& calib, bool rgb_is_left) {
  requireMatrix(calib.M1, "M1", 3, 3);
  requireMatrix(calib.M2, "M2", 3, 3);
  requireMatrix(calib.D1, "D1", 0, 0);
  requireMatrix(calib.D2, "D2", 0, 0);
  requireMatrix(calib.R, "R", 0, 0);
  requireMatrix(calib.T, "T", 0, 0);
  if (calib.image_size.width <= 0 || calib.image_size.height <= 0) {
    throw InputError("stereo calibration: image size " + std::to_string(calib.image_size.width) +
                     "x" + std::to_string(calib.image_size.height) + " is not positive");
  }

  Rectifier r;
  r.image_size = calib.image_size;
  if (calib.fisheye && (calib.D1.total() != 4 || calib.D2.total() != 4)) {
    throw InputError("stereo calibration: fisheye distortion needs 4 coefficients in D1 and D2");
  }
  if (calib.fisheye) {
    cv::fisheye::stereoRectify(calib.M1, calib.D1, calib.M2, calib.D2, calib.image_size, calib.R,
                               calib.T, r.R1, r.R2, r.P1, r.P2, r.Q, cv::CALIB_ZERO_DISPARITY,
                               calib.image_size, 0.0, 1.0);
  } else {
    cv::stereoRectify(calib.M1, calib.D1, calib.M2, calib.D2, calib.image_size, calib.R, calib.T,
                      r.R1, r.R2, r.P1, r.P2, r.Q, cv::CALIB_ZERO_DISPARITY, 0.0, calib.image_size);
  }

  // stereoRectify puts the baseline in P2(1,3) for a vertical rig; the matcher only searches
  // along rows, so such a rig cannot be used.
  if (std::abs(r.P2.at<double>(1, 3)) > std::abs(r.P2.at<double>(0, 3))) {
    throw InputError(
        "stereo calibration: the cameras are displaced vertically (|T_y| > |T_x|); a side-by-side "
        "rig is required");
  }

  if (calib.fisheye) {
    cv::fisheye::initUndistortRectifyMap(calib.M1, calib.D1, r.R1, r.P1, calib.image_size, CV_32FC1,
                                         r.map1x, r.map1y);
    cv::fisheye::initUndistortRectifyMap(calib.M2, calib.D2, r.R2, r.P2, calib.image_size, CV_32FC1,
                                         r.map2x, r.map2y);
  } else {
    cv::initUndistortRectifyMap(calib.M1, calib.D1, r.R1, r.P1, calib.image_size, CV_32FC1, r.map1x,
                                r.map1y);
    cv::initUndistortRectifyMap(calib.M2, calib.D2, r.R2, r.P2, calib.image_size, CV_32FC1, r.map2x,
                                r.map2y);
  }

  r.valid_share_left = insideShare(r.map1x, r.map1y, calib.image_size);
  r.valid_share_right = insideShare(r.map2x, r.map2y, calib.image_size);

  r.geometry.focal_px = r.P1.at<double>(0, 0);
  r.geometry.cx = r.P1.at<double>(0, 2);
  r.geometry.cy = r.P1.at<double>(1, 2);
  r.geometry.baseline_m = std::abs(r.P2.at<double>(0, 3) / r.P2.at<double>(0, 0));
  r.geometry.rgb_is_left = rgb_is_left;
  return r;
}

void Rectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                        cv::Mat& right_out) const {
  if (map1x.empty()) throw InputError("rectify: the rectifier has no maps (use Rectifier::create)");
  auto check = [&](const cv::Mat& img, const char* which) {
    if (img.size() != image_size) {
      throw InputError(std::string("rectify: ") + which + " image is " + std::to_string(img.cols) +
                       "x" + std::to_string(img.rows) + " but the calibration is for " +
                       std::to_string(image_size.width) + "x" + std::to_string(image_size.height));
    }
  };
  check(left, "left");
  check(right, "right");
  // cv::remap cannot work in place, and callers may pass the same Mat as input and output.
  cv::Mat l, rr;
  cv::remap(left, l, map1x, map1y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right, rr, map2x, map2y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  left_out = l;
  right_out = rr;
}

}  // namespace msstereo
