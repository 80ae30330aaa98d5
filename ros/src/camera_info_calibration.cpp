// Stereo calibration <-> ROS camera_info messages (raw and rectified cameras).
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <string>

#include "msstereo_ros/messages.hpp"

namespace msstereo_ros {
namespace {

using msstereo::InputError;

// One camera of a camera_info message, checked; `where` names the topic in every message.
struct InfoCamera {
  cv::Mat K, D, R, P;
  cv::Size size;
  bool fisheye = false;
};

InfoCamera readInfo(const sensor_msgs::CameraInfo& info, const std::string& where) {
  InfoCamera c;
  const std::string prefix = "camera_info on '" + where + "': ";
  if (info.width == 0 || info.height == 0) throw InputError(prefix + "width or height is 0");
  c.size = cv::Size(static_cast<int>(info.width), static_cast<int>(info.height));
  c.K = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.K.data())).clone();
  c.R = cv::Mat(3, 3, CV_64F, const_cast<double*>(info.R.data())).clone();
  c.P = cv::Mat(3, 4, CV_64F, const_cast<double*>(info.P.data())).clone();
  if (!(c.K.at<double>(0, 0) > 0) || !(c.K.at<double>(1, 1) > 0))
    throw InputError(prefix + "K has a non-positive focal length (uncalibrated camera?)");
  if (!(c.P.at<double>(0, 0) > 0)) throw InputError(prefix + "P has a non-positive focal length");
  std::size_t expected = 0;
  if (info.distortion_model == "plumb_bob") {
    expected = 5;
  } else if (info.distortion_model == "rational_polynomial") {
    expected = 8;
  } else if (info.distortion_model == "equidistant") {
    expected = 4;
    c.fisheye = true;
  } else {
    throw InputError(prefix + "distortion_model is '" + info.distortion_model +
                     "', expected plumb_bob, rational_polynomial or equidistant");
  }
  if (info.D.size() != expected)
    throw InputError(prefix + "D has " + std::to_string(info.D.size()) + " values; " +
                     info.distortion_model + " needs " + std::to_string(expected));
  c.D = cv::Mat(info.D, true).reshape(1, 1);
  const double orth = cv::norm(c.R.t() * c.R - cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
  if (orth > 1e-6 || cv::determinant(c.R) <= 0)
    throw InputError(prefix + "R is not a rotation matrix");
  if (!cv::checkRange(c.K) || !cv::checkRange(c.D) || !cv::checkRange(c.P))
    throw InputError(prefix + "has non-finite values");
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
  const InfoCamera l = readInfo(left, left_name), r = readInfo(right, right_name);
  const std::string both = "camera_infos on '" + left_name + "' and '" + right_name + "'";
  if (l.size != r.size)
    throw InputError(both + " have different image sizes (" + std::to_string(l.size.width) + "x" +
                     std::to_string(l.size.height) + " and " + std::to_string(r.size.width) + "x" +
                     std::to_string(r.size.height) + ")");
  if (l.fisheye != r.fisheye || l.D.total() != r.D.total())
    throw InputError(both + " have different distortion models");
  // As loadRosCameraInfoPair: the right camera in the left one's rectified frame is
  // P2 = K' [I | t_rect]; undoing both rectification rotations gives the extrinsics.
  const cv::Mat t_rect = (cv::Mat_<double>(3, 1) << r.P.at<double>(0, 3) / r.P.at<double>(0, 0),
                          r.P.at<double>(1, 3) / r.P.at<double>(1, 1), 0.0);
  if (cv::norm(t_rect) == 0.0)
    throw InputError("camera_info on '" + right_name +
                     "': P has no baseline (P[3] = P[7] = 0), so it is not the right camera of a "
                     "calibrated stereo pair; check rgb_side or give a 'calib' parameter");
  msstereo::StereoCalibration c;
  c.M1 = l.K;
  c.D1 = l.D;
  c.M2 = r.K;
  c.D2 = r.D;
  c.R = r.R.t() * l.R;
  c.T = r.R.t() * t_rect;
  c.image_size = l.size;
  c.fisheye = l.fisheye;
  return c;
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
