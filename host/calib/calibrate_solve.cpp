// Per-camera and pair calibration, and the evaluation every model (and a reference calibration)
// is scored with, for `msstereo calibrate`.
//
// Model choice (kDefaultModel in calibrate.hpp), measured on the wide-angle acircles-stereo set
// (11 pairs, 960x1080; table in the README, "Calibration"). Every model reprojects each camera's
// own views to 0.66-0.72 px, so that figure does not separate them (the 5- and 8-coefficient
// models buy their slightly lower value with more coefficients). What the matcher needs is that
// rectified rows agree, and there the 4-coefficient equidistant fisheye model is best: 0.33 px RMS
// (worst pair 0.65) against 0.41 (0.72) for the plain pinhole model and 0.38 (0.67) for the
// rational one. It is also the more robust fit: with the single-camera intrinsics held fixed in
// the pair step, pinhole rows degrade to 0.96 px and rational to 1.5 px (its 8 coefficients are
// not pinned down by 11 views of 44 points), fisheye only to 0.46 px. Hence fisheye is the
// default; it is also the model the data set's author chose.
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "calib/calibrate.hpp"

namespace msstereo::calib {
namespace {

using Points2 = std::vector<cv::Point2f>;
using Points3 = std::vector<cv::Point3f>;

struct Views {
  std::vector<Points3> object;
  std::vector<Points2> left, right;
};

Views viewsOf(const DetectionSet& set, const std::vector<TargetSpec>& targets) {
  Views v;
  for (const PairObservation& p : set.pairs) {
    v.object.push_back(targetObjectPoints(targets.at(static_cast<std::size_t>(p.target))));
    v.left.push_back(p.left);
    v.right.push_back(p.right);
  }
  return v;
}

Points2 project(const Points3& obj, const cv::Vec3d& rvec, const cv::Vec3d& tvec, const cv::Mat& K,
                const cv::Mat& D, bool fisheye) {
  Points2 out;
  if (fisheye) {
    cv::fisheye::projectPoints(obj, out, rvec, tvec, K, D);
  } else {
    cv::projectPoints(obj, rvec, tvec, K, D, out);
  }
  return out;
}

double sumSquared(const Points2& a, const Points2& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const cv::Point2f d = a[i] - b[i];
    s += static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y;
  }
  return s;
}

// Pose of the target in one camera with the intrinsics fixed, minimising the pixel error. For the
// fisheye model solvePnP works on normalised (undistorted) points, which is not the pixel error,
// so a few Gauss-Newton steps on fisheye::projectPoints' pose Jacobian follow.
void fitPose(const Points3& obj, const Points2& img, const cv::Mat& K, const cv::Mat& D,
             bool fisheye, cv::Vec3d& rvec, cv::Vec3d& tvec) {
  if (!fisheye) {
    cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
    return;
  }
  Points2 normalised;
  cv::fisheye::undistortPoints(
      img, normalised, K, D, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  cv::solvePnP(obj, normalised, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false,
               cv::SOLVEPNP_ITERATIVE);
  for (int iter = 0; iter < 10; ++iter) {
    Points2 proj;
    cv::Mat jac;
    cv::fisheye::projectPoints(obj, proj, rvec, tvec, K, D, 0.0, jac);
    // Jacobian columns: f(2) c(2) k(4) om(3) T(3) alpha(1); the pose is columns 8..13.
    const cv::Mat J = jac.colRange(8, 14);
    cv::Mat r(static_cast<int>(2 * proj.size()), 1, CV_64F);
    for (std::size_t i = 0; i < proj.size(); ++i) {
      r.at<double>(static_cast<int>(2 * i)) = img[i].x - proj[i].x;
      r.at<double>(static_cast<int>(2 * i + 1)) = img[i].y - proj[i].y;
    }
    cv::Mat step;
    if (!cv::solve(J.t() * J, J.t() * r, step, cv::DECOMP_CHOLESKY)) break;
    const cv::Vec3d dr(step.at<double>(0), step.at<double>(1), step.at<double>(2));
    const cv::Vec3d dt(step.at<double>(3), step.at<double>(4), step.at<double>(5));
    rvec += dr;
    tvec += dt;
    if (cv::norm(step) < 1e-12) break;
  }
}

double rmsOf(double sum_squared, std::size_t count) {
  return count ? std::sqrt(sum_squared / static_cast<double>(count)) : 0.0;
}

}  // namespace

std::string modelName(DistortionModel model) {
  switch (model) {
    case DistortionModel::kPinhole:
      return "pinhole";
    case DistortionModel::kRational:
      return "rational";
    case DistortionModel::kFisheye:
      return "fisheye";
    case DistortionModel::kAuto:
      return "auto";
  }
  return "?";
}

DistortionModel parseModel(const std::string& name, const std::string& what) {
  if (name == "pinhole") return DistortionModel::kPinhole;
  if (name == "rational") return DistortionModel::kRational;
  if (name == "fisheye") return DistortionModel::kFisheye;
  if (name == "auto") return DistortionModel::kAuto;
  throw InputError(what + " must be auto, pinhole, rational or fisheye, got '" + name + "'");
}

Evaluation evaluateCalibration(const StereoCalibration& calib, const DetectionSet& set,
                               const std::vector<TargetSpec>& targets) {
  const Views v = viewsOf(set, targets);
  const Rectifier rect = Rectifier::create(calib, true);
  const cv::TermCriteria undistort_criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100,
                                            1e-10);
  Evaluation e;
  double sl = 0, sr = 0, sp = 0, se = 0;
  std::size_t n_points = 0;
  cv::Matx33d R;
  calib.R.copyTo(R);
  const cv::Vec3d T(calib.T.at<double>(0), calib.T.at<double>(1), calib.T.at<double>(2));
  for (std::size_t i = 0; i < v.object.size(); ++i) {
    const std::size_t n = v.object[i].size();
    cv::Vec3d r1, t1, r2, t2;
    fitPose(v.object[i], v.left[i], calib.M1, calib.D1, calib.fisheye, r1, t1);
    fitPose(v.object[i], v.right[i], calib.M2, calib.D2, calib.fisheye, r2, t2);
    const double el =
        sumSquared(project(v.object[i], r1, t1, calib.M1, calib.D1, calib.fisheye), v.left[i]);
    const double er =
        sumSquared(project(v.object[i], r2, t2, calib.M2, calib.D2, calib.fisheye), v.right[i]);
    // Camera 2 placed by the extrinsics from camera 1's pose: how well R, T explain the pair.
    cv::Matx33d R1w;
    cv::Rodrigues(r1, R1w);
    cv::Vec3d r2_from_pair;
    cv::Rodrigues(R * R1w, r2_from_pair);
    const cv::Vec3d t2_from_pair = R * t1 + T;
    const double ep = el + sumSquared(project(v.object[i], r2_from_pair, t2_from_pair, calib.M2,
                                              calib.D2, calib.fisheye),
                                      v.right[i]);

    Points2 rl, rr;
    if (calib.fisheye) {
      cv::fisheye::undistortPoints(v.left[i], rl, calib.M1, calib.D1, rect.R1, rect.P1,
                                   undistort_criteria);
      cv::fisheye::undistortPoints(v.right[i], rr, calib.M2, calib.D2, rect.R2, rect.P2,
                                   undistort_criteria);
    } else {
      cv::undistortPoints(v.left[i], rl, calib.M1, calib.D1, rect.R1, rect.P1, undistort_criteria);
      cv::undistortPoints(v.right[i], rr, calib.M2, calib.D2, rect.R2, rect.P2, undistort_criteria);
    }
    double ey = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = static_cast<double>(rl[k].y) - rr[k].y;
      ey += d * d;
    }
    e.left_per_view.push_back(rmsOf(el, n));
    e.right_per_view.push_back(rmsOf(er, n));
    e.pair_per_view.push_back(rmsOf(ep, 2 * n));
    e.epipolar_per_view.push_back(rmsOf(ey, n));
    sl += el, sr += er, sp += ep, se += ey;
    n_points += n;
  }
  e.left_rms = rmsOf(sl, n_points);
  e.right_rms = rmsOf(sr, n_points);
  e.pair_rms = rmsOf(sp, 2 * n_points);
  e.epipolar_rms = rmsOf(se, n_points);
  return e;
}

StereoFit calibrateStereo(const DetectionSet& set, const std::vector<TargetSpec>& targets,
                          DistortionModel model) {
  const Views v = viewsOf(set, targets);
  StereoFit fit;
  fit.model = model;
  StereoCalibration& c = fit.calib;
  c.image_size = set.image_size;
  c.fisheye = model == DistortionModel::kFisheye;
  // Each camera alone first (a good start), then one joint refinement of both cameras and R, T:
  // on the acircles set the joint step lowers the rectified-row error of every model (pinhole
  // 0.96 -> 0.41 px, rational 1.5 -> 0.38, fisheye 0.46 -> 0.33) against fixing the single-camera
  // intrinsics, for a per-camera RMS change below 0.03 px.
  try {
    if (c.fisheye) {
      // Skew is fixed because no modern sensor has it and it trades off against cx on few views.
      const int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW;
      const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-8);
      std::vector<cv::Vec3d> rvecs, tvecs;
      fit.left_rms = cv::fisheye::calibrate(v.object, v.left, c.image_size, c.M1, c.D1, rvecs,
                                            tvecs, flags, crit);
      fit.right_rms = cv::fisheye::calibrate(v.object, v.right, c.image_size, c.M2, c.D2, rvecs,
                                             tvecs, flags, crit);
      fit.stereo_rms = cv::fisheye::stereoCalibrate(
          v.object, v.left, v.right, c.M1, c.D1, c.M2, c.D2, c.image_size, c.R, c.T,
          cv::fisheye::CALIB_USE_INTRINSIC_GUESS | cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC |
              cv::fisheye::CALIB_FIX_SKEW,
          crit);
    } else {
      const int flags = model == DistortionModel::kRational ? cv::CALIB_RATIONAL_MODEL : 0;
      const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-8);
      std::vector<cv::Mat> rvecs, tvecs;
      // Sized up front: calibrateCamera returns 14 coefficients for an empty output.
      const int n_coeffs = model == DistortionModel::kRational ? 8 : 5;
      c.D1 = cv::Mat::zeros(1, n_coeffs, CV_64F);
      c.D2 = cv::Mat::zeros(1, n_coeffs, CV_64F);
      fit.left_rms = cv::calibrateCamera(v.object, v.left, c.image_size, c.M1, c.D1, rvecs, tvecs,
                                         flags, crit);
      fit.right_rms = cv::calibrateCamera(v.object, v.right, c.image_size, c.M2, c.D2, rvecs, tvecs,
                                          flags, crit);
      cv::Mat E, F;
      fit.stereo_rms =
          cv::stereoCalibrate(v.object, v.left, v.right, c.M1, c.D1, c.M2, c.D2, c.image_size, c.R,
                              c.T, E, F, flags | cv::CALIB_USE_INTRINSIC_GUESS, crit);
      // OpenCV widens D to 14 entries; the ones past the model's stay zero.
      c.D1 = c.D1.reshape(1, 1).colRange(0, n_coeffs).clone();
      c.D2 = c.D2.reshape(1, 1).colRange(0, n_coeffs).clone();
    }
  } catch (const cv::Exception& e) {
    throw InputError("calibration with the " + modelName(model) + " model failed on " +
                     std::to_string(set.pairs.size()) + " usable pairs (OpenCV: " + e.err +
                     "); more views with the target tilted and near the image corners help");
  }
  c.M1.convertTo(c.M1, CV_64F);
  c.M2.convertTo(c.M2, CV_64F);
  c.D1 = cv::Mat(c.D1).reshape(1, 1);
  c.D2 = cv::Mat(c.D2).reshape(1, 1);
  c.D1.convertTo(c.D1, CV_64F);
  c.D2.convertTo(c.D2, CV_64F);
  c.R.convertTo(c.R, CV_64F);
  c.T = cv::Mat(c.T).reshape(1, 3);
  c.T.convertTo(c.T, CV_64F);
  if (c.R.total() == 3) cv::Rodrigues(c.R.clone(), c.R);
  fit.eval = evaluateCalibration(c, set, targets);
  return fit;
}

namespace {

DetectionSet subset(const DetectionSet& set, int parity) {
  DetectionSet part;
  part.image_size = set.image_size;
  for (std::size_t i = 0; i < set.pairs.size(); ++i)
    if (static_cast<int>(i % 2) == parity) part.pairs.push_back(set.pairs[i]);
  return part;
}

// Epipolar RMS of `model` fitted on one half of the pairs and measured on the other, both ways.
double heldOutEpipolar(const DetectionSet& set, const std::vector<TargetSpec>& targets,
                       DistortionModel model) {
  double sum = 0;
  std::size_t n = 0;
  for (int parity = 0; parity < 2; ++parity) {
    const DetectionSet train = subset(set, parity), test = subset(set, 1 - parity);
    const StereoFit fit = calibrateStereo(train, targets, model);
    const Evaluation e = evaluateCalibration(fit.calib, test, targets);
    std::size_t points = 0;
    for (const PairObservation& p : test.pairs)
      points += targetObjectPoints(targets[static_cast<std::size_t>(p.target)]).size();
    sum += e.epipolar_rms * e.epipolar_rms * points;
    n += points;
  }
  return std::sqrt(sum / std::max<std::size_t>(1, n));
}

}  // namespace

StereoFit chooseModel(std::vector<StereoFit>& fits, const DetectionSet& set,
                      const std::vector<TargetSpec>& targets) {
  const bool held_out = set.pairs.size() >= 2 * static_cast<std::size_t>(kMinUsablePairs);
  const StereoFit* best = nullptr;
  std::string refused;
  for (StereoFit& f : fits) {
    const Rectifier rect = Rectifier::create(f.calib, true);
    f.valid_share = std::min(rect.valid_share_left, rect.valid_share_right);
    f.held_out_epipolar_rms = std::numeric_limits<double>::quiet_NaN();
    if (f.valid_share < kMinRectifiedValidShare) {
      refused +=
          " " + modelName(f.model) + " (" + std::to_string(int(100 * f.valid_share)) + " % valid)";
      continue;
    }
    try {
      if (held_out) f.held_out_epipolar_rms = heldOutEpipolar(set, targets, f.model);
    } catch (const InputError&) {
      continue;  // the model cannot be fitted on half the pairs: not a safe choice
    }
    const auto score = [&](const StereoFit& x) {
      return held_out ? x.held_out_epipolar_rms : x.eval.epipolar_rms;
    };
    if (std::isfinite(score(f)) && (!best || score(f) < score(*best))) best = &f;
  }
  if (!best)
    throw InputError(
        "calibrate: no distortion model gives usable rectified views on these "
        "images; refused:" +
        refused);
  return *best;
}

}  // namespace msstereo::calib
