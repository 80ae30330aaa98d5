// Stereo calibration <-> ROS camera_info messages (raw and rectified cameras).
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <string>

#include "msstereo_ros/messages.hpp"

namespace msstereo_ros {
namespace {

using msstereo::InputError;

// One camera of a camera_info message; `where` names the topic in every message.
msstereo::CameraInfoCamera cameraOf(const sensor_msgs::CameraInfo& info, const std::string& where) {
  msstereo::CameraInfoCamera c;
  c.source = "camera_info on '" + where + "'";
  c.size = cv::Size(static_cast<int>(info.width), static_cast<int>(info.height));
  c.K = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.K.data())).clone();
  c.R = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.R.data())).clone();
  c.P = cv::Mat(3, 4, CV_64F, const_cast<double*>(info.P.data())).clone();
  c.D = info.D.empty() ? cv::Mat(1, 0, CV_64F) : cv::Mat(info.D, true).reshape(1, 1);
  c.distortion_model = info.distortion_model;
  return c;
}

void fillInfo(sensor_msgs::CameraInfo& info, cv::Size size, const cv::Mat& K, const cv::Mat& D,
              bool fisheye, const cv::Mat& R, const cv::Mat& P) {
  info.width = static_cast<std::uint32_t>(size.width);
  info.height = static_cast<std::uint32_t>(size.height);
  cv::Mat d;
  D.convertTo(d, CV_64F);
  d = d.reshape(1, 1);
  if (fisheye) {
    info.distortion_model = "equidistant";
  } else if (d.total() == 8) {
    info.distortion_model = "rational_polynomial";
  } else if (d.total() <= 5) {
    info.distortion_model = "plumb_bob";
    cv::Mat padded = cv::Mat::zeros(1, 5, CV_64F);
    d.copyTo(padded.colRange(0, static_cast<int>(d.total())));
    d = padded;
  } else {
    throw InputError("camera_info: " + std::to_string(d.total()) +
                     " distortion coefficients cannot be carried by a ROS camera_info (5 or 8)");
  }
  info.D.assign(d.ptr<double>(), d.ptr<double>() + d.total());
  for (int i = 0; i < 9; ++i) info.K[i] = K.at<double>(i / 3, i % 3);
  for (int i = 0; i < 9; ++i) info.R[i] = R.at<double>(i / 3, i % 3);
  for (int i = 0; i < 12; ++i) info.P[i] = P.at<double>(i / 4, i % 4);
}

}  // namespace

msstereo::StereoCalibration calibrationFromCameraInfos(const sensor_msgs::CameraInfo& left,
                                                       const sensor_msgs::CameraInfo& right,
                                                       const std::string& left_name,
                                                       const std::string& right_name) {
  const msstereo::CameraInfoCamera l = cameraOf(left, left_name);
  return msstereo::calibrationFromCameraInfoPair(l, cameraOf(right, right_name));
}

void rawCameraInfos(const msstereo::StereoCalibration& calib, const msstereo::Rectifier& rect,
                    sensor_msgs::CameraInfo& left, sensor_msgs::CameraInfo& right) {
  fillInfo(left, calib.image_size, calib.M1, calib.D1, calib.fisheye, rect.R1, rect.P1);
  fillInfo(right, calib.image_size, calib.M2, calib.D2, calib.fisheye, rect.R2, rect.P2);
}

void rectifiedCameraInfos(const msstereo::StereoGeometry& g, cv::Size size,
                          sensor_msgs::CameraInfo& left, sensor_msgs::CameraInfo& right) {
  const double f = g.focal_px, cx = g.principalX(size.width), cy = g.principalY(size.height);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << f, 0, cx, 0, f, cy, 0, 0, 1);
  const cv::Mat P1 = (cv::Mat_<double>(3, 4) << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
  cv::Mat P2 = P1.clone();
  P2.at<double>(0, 3) = -f * g.baseline_m;
  const cv::Mat none = cv::Mat::zeros(1, 5, CV_64F), I = cv::Mat::eye(3, 3, CV_64F);
  fillInfo(left, size, K, none, false, I, P1);
  fillInfo(right, size, K, none, false, I, P2);
}

}  // namespace msstereo_ros
