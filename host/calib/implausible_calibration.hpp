// The values no real stereo rig has, shared by the OpenCV stereo YAML loader and the camera_info
// pair (files or ROS messages), so both refuse the same calibrations. Internal to msstereo_calib.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace msstereo::calib {

/// Why camera matrix `K` fits no camera of an image of `size`, as the rest of a sentence after
/// the entry's name (" has focal lengths ..."); "" when plausible: focal lengths 0.1 .. 100 times
/// the image side and within 4x of each other, the principal point inside the image.
std::string implausibleCameraMatrix(const cv::Mat& K, cv::Size size);

/// The same for distortion coefficients `D`: no lens model has one of magnitude above 1000.
std::string implausibleDistortion(const cv::Mat& D);

/// The same for the rotation `R` between the cameras: overlapping views turn by at most 45
/// degrees.
std::string implausibleRotation(const cv::Mat& R);

/// The same for the translation `T` (metres) between the cameras: a baseline of 1 mm .. 100 m.
std::string implausibleBaseline(const cv::Mat& T);

}  // namespace msstereo::calib
