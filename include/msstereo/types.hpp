// Shared value types of msstereo. Conventions (see README "Conventions"):
//  - the RGB image is the reference view; disparity d at RGB pixel (x, y) means the matching
//    NIR pixel is at (x - d, y) when RGB is the left camera and (x + d, y) when it is the right;
//  - disparity maps are CV_32FC1 with NaN for "no estimate" (0 is a real disparity at infinity);
//  - NDVI maps are CV_32FC1 in [-1, 1], NaN where there is no value;
//  - point clouds are in metres, camera frame x right, y down, z forward.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace msstereo {

/// Per-pixel class labels (CV_8UC1 images), as written to classes.png.
enum PixelClass : std::uint8_t {
  kClassUnknown = 0,        ///< no disparity or no NDVI value
  kClassVegetation = 1,     ///< NDVI above the threshold
  kClassNonVegetation = 2,  ///< NDVI at or below the threshold
  kClassSky = 3,            ///< inside the sky mask: no disparity, no points
};

/// Reprojection of the rectified reference (RGB) view: pinhole focal length in pixels, principal
/// point in pixels and stereo baseline in metres. z = focal * baseline / d.
struct StereoGeometry {
  double focal_px = 1100.0;
  double baseline_m = 0.048;
  double cx = -1.0;  ///< principal point x; negative = image centre
  double cy = -1.0;  ///< principal point y; negative = image centre
  bool rgb_is_left = true;

  /// Principal point with the "negative means centre" default resolved for an image size.
  double principalX(int width) const { return cx < 0 ? (width - 1) * 0.5 : cx; }
  double principalY(int height) const { return cy < 0 ? (height - 1) * 0.5 : cy; }
};

/// Error for bad user input (files, parameters). The CLI maps it to exit code 2; its message
/// names the file or parameter and says what is wrong.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace msstereo
