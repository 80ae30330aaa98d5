// Stereo calibration from target images (`msstereo calibrate`): target detection, per-camera and
// pair calibration, evaluation and the calibration folder. Internal to the library and its tests;
// the public side is the loaders in msstereo/calibration.hpp, which read what is written here.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"

namespace msstereo::calib {

enum class TargetKind { kAsymmetricCircles, kChessboard };

/// One calibration target. `grid` follows OpenCV's patternSize: width = points per row (circles,
/// or inner corners for a chessboard), height = number of rows. `spacing_m` is OpenCV's
/// "square size": the chessboard square side, or for the asymmetric circle grid the distance
/// between neighbouring rows (point (i, j) of row i lies at ((2 j + i mod 2) s, i s), so circles
/// in one row are 2 s apart).
struct TargetSpec {
  TargetKind kind = TargetKind::kAsymmetricCircles;
  cv::Size grid;
  double spacing_m = 0;

  /// "acircles:4x11:0.02" (KIND:COLSxROWS:SPACING), the form `--target` takes.
  std::string text() const;
};

/// Parses KIND:COLSxROWS:SPACING (KIND acircles or chessboard); InputError naming `what`.
TargetSpec parseTargetSpec(const std::string& text, const std::string& what);
/// Checks a spec built from --pattern/--rows/--cols/--spacing; InputError naming the option.
void validateTargetSpec(const TargetSpec& spec, const std::string& what);
/// Target points in metres on the z = 0 plane, in the order the detector returns them.
std::vector<cv::Point3f> targetObjectPoints(const TargetSpec& spec);

/// 8-bit single-channel view of any 1/3/4-channel, 8/16-bit image (NIR frames are often 16-bit).
cv::Mat toGray8(const cv::Mat& image);

struct Detection {
  bool found = false;
  std::vector<cv::Point2f> points;
  std::string method;  ///< which preprocessing found it ("plain", "clahe", "inverted", ...)
};

/// Finds `spec` in an 8-bit gray image, trying the plain image first and then the contrast
/// enhancements a NIR view may need (CLAHE; inverted, for targets printed with ink that is bright
/// in NIR). Circles: cv::findCirclesGrid with a blob detector sized for the image; chessboards:
/// cv::findChessboardCornersSB.
Detection detectTarget(const cv::Mat& gray, const TargetSpec& spec);

/// Files a glob matches, in natural order (image_2 before image_10). InputError naming the option
/// and the pattern when nothing matches.
std::vector<std::string> expandGlob(const std::string& pattern, const std::string& option);

struct PairObservation {
  std::string left_file, right_file;
  int target = 0;  ///< index into the target list
  std::vector<cv::Point2f> left, right;
  std::string left_method, right_method;
};

struct Rejection {
  std::string left_file, right_file;
  std::string reason;
};

struct DetectionSet {
  cv::Size image_size;
  std::vector<PairObservation> pairs;  ///< usable pairs, in input order
  std::vector<Rejection> rejected;
};

/// Reads every pair (i-th left with i-th right) and detects the first target of `targets` found
/// in both views. InputError for differing counts, an unreadable image or one whose size differs
/// from the first image's (naming the files). Pairs without a target in both views are rejected,
/// not errors.
DetectionSet detectPairs(const std::vector<std::string>& left_files,
                         const std::vector<std::string>& right_files,
                         const std::vector<TargetSpec>& targets);

/// kAuto (the default) is no model of its own: each of the three is fitted and the one chosen
/// whose rectified views are mostly valid and whose epipolar error on held-out pairs is lowest.
enum class DistortionModel { kPinhole, kRational, kFisheye, kAuto };
std::string modelName(DistortionModel model);  ///< "pinhole", "rational", "fisheye", "auto"
DistortionModel parseModel(const std::string& name, const std::string& what);

/// The default: choose by measurement on the user's own images (chooseModel). A fixed default
/// (fisheye, best on the wide-angle acircles set) wrote a calibration with entirely black
/// rectified views for ordinary pinhole cameras (OpenCV's own chessboard sample).
constexpr DistortionModel kDefaultModel = DistortionModel::kAuto;

/// Fewer usable pairs than this is an error: with 8 distortion coefficients plus intrinsics and a
/// pose per view, fewer views leave the fit under-determined in practice.
constexpr int kMinUsablePairs = 4;

/// Reprojection and epipolar figures of one stereo calibration on a detection set.
struct Evaluation {
  double left_rms = 0, right_rms = 0;  ///< px, all points of all usable views
  std::vector<double> left_per_view, right_per_view;
  double pair_rms = 0;  ///< px, both views with camera 2 placed by R, T
  std::vector<double> pair_per_view;
  double epipolar_rms = 0;  ///< px, RMS of y_left - y_right of rectified points
  std::vector<double> epipolar_per_view;
};

/// Evaluates `calib` on `set`: each view's pose is fitted to that camera (solvePnP with the
/// calibration's intrinsics), the pair error places camera 2 at R, T from camera 1's pose, the
/// epipolar error rectifies the points with the maps' model (Rectifier::create).
Evaluation evaluateCalibration(const StereoCalibration& calib, const DetectionSet& set,
                               const std::vector<TargetSpec>& targets);

struct StereoFit {
  DistortionModel model = kDefaultModel;
  StereoCalibration calib;
  double left_rms = 0, right_rms = 0;  ///< per-camera calibration RMS (px)
  double stereo_rms = 0;               ///< RMS of the pair optimisation (px)
  Evaluation eval;
  /// Filled by chooseModel: the smaller share (0..1) of the two rectified views that shows the
  /// camera image, and the epipolar RMS on pairs left out of the fit (2-fold; NaN with fewer
  /// than 2 * kMinUsablePairs pairs, then the in-sample figure decides).
  double valid_share = 0;
  double held_out_epipolar_rms = 0;
};

/// Picks the model of `fits` to write: only fits whose rectified views both show the camera
/// image in at least kMinRectifiedValidShare of their pixels (a broken model maps most of a view
/// outside the image, and its epipolar error on the few valid points can read 0), then the
/// lowest held-out epipolar error. Fills valid_share and held_out_epipolar_rms of every fit.
/// InputError when no fit qualifies.
StereoFit chooseModel(std::vector<StereoFit>& fits, const DetectionSet& set,
                      const std::vector<TargetSpec>& targets);

/// Calibrates each camera, then refines both and R, T jointly on the pairs; T in metres.
StereoFit calibrateStereo(const DetectionSet& set, const std::vector<TargetSpec>& targets,
                          DistortionModel model);

struct CalibrateRequest {
  std::vector<TargetSpec> targets;
  std::string left_glob, right_glob, out_dir;
  bool rgb_is_left = true;
  DistortionModel model = kDefaultModel;
  std::string reference_intrinsics, reference_extrinsics;  ///< both or neither
  bool quiet = false;
};

struct CalibrateOutcome {
  DetectionSet detections;
  StereoFit fit;                      ///< the model that is written
  std::vector<StereoFit> all_models;  ///< pinhole, rational, fisheye (for the report)
  bool has_reference = false;
  StereoCalibration reference;
  Evaluation reference_eval;
  std::vector<std::string> written;                        ///< final paths
  std::vector<std::pair<std::string, double>> timings_ms;  ///< per step, for the report
};

/// The whole command: globs, detection, calibration of all models, and the calibration folder
/// (stereo.yaml, left.yaml, right.yaml, report.json, report.md, rectified_pair.png). Every file is
/// first written under a temporary name; they are renamed into place only when all are written,
/// so on any error no calibration file is left in `out_dir`.
CalibrateOutcome runCalibrate(const CalibrateRequest& request);

/// ROS camera_info YAML (as the ROS camera_calibration tool writes it) for one camera of a
/// rectified pair: `R` and `P` are that camera's stereoRectify outputs, P in metres.
std::string rosCameraInfoYaml(const std::string& camera_name, cv::Size size, const cv::Mat& K,
                              const cv::Mat& D, bool fisheye, const cv::Mat& R, const cv::Mat& P);

/// OpenCV stereo YAML text that loadStereoCalibration reads (with distortion_model, T_units: m,
/// and the rectification R1 R2 P1 P2 Q for other tools).
std::string opencvStereoYaml(const StereoCalibration& calib, const Rectifier& rect,
                             bool rgb_is_left, const std::string& comment);

}  // namespace msstereo::calib
