// Stereo calibration and rectification for the RGB/NIR pair.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// A calibrated stereo pair in OpenCV terms (camera 1 = left, camera 2 = right).
struct StereoCalibration {
  cv::Mat M1, D1, M2, D2;  ///< intrinsics and distortion of left / right camera (CV_64F)
  cv::Mat R, T;            ///< rotation and translation from camera 1 to camera 2 (T in metres)
  cv::Size image_size;
  bool fisheye = false;  ///< D1/D2 are cv::fisheye (equidistant k1..k4) coefficients
  /// Rows at the top of the (rectified) reference view covered by the rig's gray card, from the
  /// optional entry `gray_card_rows` (synth's calib.yaml writes it); -1 = not given. process
  /// --calib uses it when the config leaves exclusion.gray_card_rows at 0, so the rig's own
  /// images get their card excluded and the sky found below it with default settings.
  int gray_card_rows = -1;
};

/// Loads an OpenCV stereo YAML (M1 D1 M2 D2 R T and image size as `width`/`height`,
/// `image_width`/`image_height` or `imageSize`). Throws InputError naming the file and the
/// entry that is missing, of the wrong shape or not finite.
///
/// Shapes: M 3x3; D 1xN or Nx1 with N in {4, 5, 8, 12, 14} (returned as 1xN); R 3x3 or a 3-element
/// Rodrigues vector (returned as 3x3); T 3x1 or 1x3 (returned as 3x1). Units of T: an optional
/// string entry `T_units` ("m" or "mm"); without it a |T| above 5 is taken as millimetres,
/// converted to metres and reported with one notice line on stderr. Distortion model: an optional
/// string entry `distortion_model` ("pinhole" or "fisheye"); without it, 4-element D1/D2 whose
/// would-be tangential terms (|p1| or |p2|) exceed 0.1 are taken as fisheye coefficients (as
/// cv::fisheye::stereoCalibrate writes them; no real lens has such tangential distortion), again
/// with one notice line on stderr. A file without an image size
/// is an error here; see the overload below.
StereoCalibration loadStereoCalibration(const std::string& path);

/// As above, but a file that has no image size gets `fallback_size` (e.g. the input image size).
/// A size stored in the file wins over the fallback.
StereoCalibration loadStereoCalibration(const std::string& path, cv::Size fallback_size);

/// As above for a calibration split over two files in the layout of OpenCV's stereo_calib
/// sample: `intrinsics_path` holds M1 D1 M2 D2 (and usually the image size), `extrinsics_path`
/// holds R T (and `T_units` if any). Each entry may be in either file; the first file wins.
/// `fallback_size` is used when neither file has an image size (empty size: none, so that is an
/// error).
StereoCalibration loadStereoCalibrationFiles(const std::string& intrinsics_path,
                                             const std::string& extrinsics_path,
                                             cv::Size fallback_size = cv::Size());

/// Loads a stereo pair from two ROS camera_info YAML files (image_width, image_height,
/// camera_matrix, distortion_model, distortion_coefficients, rectification_matrix,
/// projection_matrix; as the ROS camera_calibration tool and `msstereo calibrate` write them).
/// distortion_model plumb_bob (5 coefficients), rational_polynomial (8) or equidistant (4, read as
/// fisheye). The extrinsics are recovered from the rectification: R = R2^T R1 and
/// T = R2^T (P2[0,3] / P2[0,0], P2[1,3] / P2[1,1], 0), in the units of P2 (metres in ROS).
/// Throws InputError naming the file and the entry that is missing or wrong, or both files when
/// they disagree (image size, distortion model).
StereoCalibration loadRosCameraInfoPair(const std::string& left_path,
                                        const std::string& right_path);

/// One camera as a ROS camera_info describes it, read from a YAML file (loadRosCameraInfoPair) or
/// from a sensor_msgs/CameraInfo message (ros/): image size, K (3x3), distortion_model and D (1xN),
/// R (3x3) and P (3x4) of the rectification, all CV_64F.
struct CameraInfoCamera {
  cv::Size size;
  cv::Mat K, D, R, P;
  std::string distortion_model;
  /// What errors name: the source ("camera_info file 'left.yaml'", "camera_info on '/rgb/info'")
  /// and each field as that source calls it (a file's "entry 'camera_matrix'", a message's "K").
  std::string source;
  std::string k_name = "K", d_name = "D", r_name = "R", p_name = "P",
              model_name = "distortion_model";
};

/// The stereo calibration of a left and a right camera_info, the one place where camera_infos
/// become extrinsics. Checks each camera (positive focal lengths in K and P, plumb_bob with 5,
/// rational_polynomial with 8 or equidistant with 4 coefficients, R a rotation, finite values)
/// and the pair (same size and distortion model, a baseline in the right camera's P), then undoes
/// the rectification: R = R2^T R1 and T = R2^T (P2[0,3] / P2[0,0], P2[1,3] / P2[1,1], 0), in the
/// units of P2 (metres in ROS). Throws InputError "<source>: <field> <what is wrong>".
StereoCalibration calibrationFromCameraInfoPair(const CameraInfoCamera& left,
                                                const CameraInfoCamera& right);

/// What `msstereo process --calib` accepts: an OpenCV stereo YAML file (loadStereoCalibration
/// with `fallback_size`), or a folder written by `msstereo calibrate`: its stereo.yaml, or, when
/// that is absent, its ROS pair left.yaml + right.yaml. Throws InputError naming the path.
StereoCalibration loadCalibrationPath(const std::string& path, cv::Size fallback_size);

/// The rig's gray card carried in a calibration: sets config.exclusion.gray_card_rows to
/// calibration.gray_card_rows when the calibration gives rows and the config leaves them at 0.
/// The one rule of `process --calib`, `capture --process --calib` and the ROS node.
void applyCalibrationGrayCard(const StereoCalibration& calibration, Config& config);

/// Least share of either rectified view that must see the scene (see Rectifier).
constexpr double kMinRectifiedValidShare = 0.5;

/// Least stereo baseline in metres (1 mm) a calibration may have: below it the same camera was
/// given twice (|T| ~ 1e-16 passes a zero test) and every depth would be meaningless.
constexpr double kMinBaselineM = 1e-3;

/// Precomputed rectification maps for both cameras and the geometry of the rectified pair.
struct Rectifier {
  cv::Mat map1x, map1y, map2x, map2y;  ///< left / right maps for cv::remap (CV_32FC1)
  cv::Mat R1, R2, P1, P2, Q;           ///< cv::stereoRectify outputs (CV_64F; P2 and Q in metres)
  StereoGeometry geometry;             ///< rectified focal, principal point, baseline
  cv::Size image_size;
  /// Share (0..1) of each rectified view whose pixels come from inside the camera image. A wrong
  /// distortion model gives a mostly black view; `process --calib` and `calibrate` refuse one
  /// below kMinRectifiedValidShare.
  double valid_share_left = 0, valid_share_right = 0;

  /// Builds maps with cv::stereoRectify (alpha = 0: only valid pixels; for a fisheye calibration
  /// cv::fisheye::stereoRectify with balance 0). `rgb_is_left` is stored
  /// in the geometry; the caller decides which image is camera 1. Throws InputError when the
  /// calibration is incomplete or the cameras are stacked vertically rather than side by side.
  static Rectifier create(const StereoCalibration& calib, bool rgb_is_left);

  /// Remaps the left and right images (linear interpolation). The outputs may be the inputs.
  /// Throws InputError when an image does not have the calibrated size.
  void rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
               cv::Mat& right_out) const;
};

}  // namespace msstereo
