// Plausibility of calibration entries (implausible_calibration.hpp): checked when a calibration
// is loaded, so a wrong file fails naming the entry instead of giving 99 % bad pixels, empty
// clouds or an error after the whole pipeline.
#include "calib/implausible_calibration.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <sstream>

#include "msstereo/calibration.hpp"

namespace msstereo::calib {

std::string implausibleCameraMatrix(const cv::Mat& K, cv::Size size) {
  const double w = size.width, h = size.height, side = std::max(w, h);
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
  const double cx = K.at<double>(0, 2), cy = K.at<double>(1, 2);
  std::ostringstream text;
  if (!(fx >= 0.1 * side && fy >= 0.1 * side && fx <= 100 * side && fy <= 100 * side))
    text << " has focal lengths " << fx << ", " << fy << " px, outside 0.1 .. 100 times the "
         << "image side " << side << " px";
  else if (fx > 4 * fy || fy > 4 * fx)
    text << " has focal lengths " << fx << " and " << fy << " px that differ by more than 4x";
  else if (!(cx >= 0 && cx <= w && cy >= 0 && cy <= h))
    text << " has its principal point (" << cx << ", " << cy << ") outside the " << w << "x" << h
         << " image";
  return text.str();
}

std::string implausibleDistortion(const cv::Mat& D) {
  const double largest = cv::norm(D, cv::NORM_INF);
  if (largest <= 1000) return "";
  std::ostringstream text;
  text << " has a distortion coefficient of magnitude " << largest
       << " (no lens model has one above 1000)";
  return text.str();
}

std::string implausibleRotation(const cv::Mat& R) {
  cv::Mat axis;
  cv::Rodrigues(R, axis);
  const double degrees = cv::norm(axis) * 180.0 / CV_PI;
  if (degrees <= 45.0) return "";
  std::ostringstream text;
  text << " rotates the second camera by " << degrees
       << " degrees; a stereo pair with overlapping views turns by far less (at most 45)";
  return text.str();
}

std::string implausibleBaseline(const cv::Mat& T) {
  // A baseline of 1e-16 passes a zero test but is one camera given twice (calibrate with the
  // same images as left and right); every depth from it would be nonsense.
  const double metres = cv::norm(T);
  if (metres >= kMinBaselineM && metres <= 100.0) return "";
  std::ostringstream text;
  text << " gives a baseline of " << metres
       << " m, outside the plausible 0.001 .. 100 m (the same camera twice, or wrong units?)";
  return text.str();
}

}  // namespace msstereo::calib
