// ROS camera_info YAML (the files the ROS camera_calibration tool writes): writer, pair loader,
// and the `--calib FILE|DIR` dispatch of `msstereo process`.
#include <yaml-cpp/yaml.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "calib/calibrate.hpp"
#include "io/yaml_file.hpp"
#include "msstereo/calibration.hpp"

namespace msstereo {
namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string rosMatrix(const std::string& name, const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  std::ostringstream s;
  s << name << ":\n  rows: " << d.rows << "\n  cols: " << d.cols << "\n  data: [";
  for (int i = 0; i < static_cast<int>(d.total()); ++i) {
    s << (i ? ", " : "") << number(d.at<double>(i / d.cols, i % d.cols));
  }
  s << "]\n";
  return s.str();
}

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

class RosFile {
 public:
  explicit RosFile(const std::string& path) : path_(path) {
    root_ = detail::loadYamlFile(path, "camera_info file");
    if (!root_.IsMap()) throw InputError(where() + " is empty or not a YAML map");
  }

  std::string where() const { return "camera_info file " + quoted(path_); }
  std::string where(const std::string& key) const { return where() + ": entry " + quoted(key); }

  YAML::Node require(const std::string& key) const {
    const YAML::Node n = root_[key];
    if (!n) throw InputError(where(key) + " is missing");
    return n;
  }

  int positiveInt(const std::string& key) const {
    try {
      const int v = require(key).as<int>();
      if (v > 0 && v <= 1000000) return v;
    } catch (const YAML::Exception&) {
    }
    throw InputError(where(key) + " must be a positive integer");
  }

  std::string text(const std::string& key) const {
    try {
      return require(key).as<std::string>();
    } catch (const YAML::Exception&) {
      throw InputError(where(key) + " must be a string");
    }
  }

  // rows/cols/data as ROS writes it; `rows`/`cols` 0 accept any shape (distortion vectors).
  cv::Mat matrix(const std::string& key, int rows, int cols) const {
    const YAML::Node n = require(key);
    cv::Mat m;
    try {
      const int r = n["rows"].as<int>(), c = n["cols"].as<int>();
      const std::vector<double> data = n["data"].as<std::vector<double>>();
      if (r < 0 || c < 0 ||
          static_cast<std::size_t>(r) * static_cast<std::size_t>(c) != data.size()) {
        throw InputError(where(key) + " has rows x cols " + std::to_string(r) + "x" +
                         std::to_string(c) + " but " + std::to_string(data.size()) + " values");
      }
      m = cv::Mat(data, true).reshape(1, r);
    } catch (const YAML::Exception&) {
      throw InputError(where(key) + " must have integer 'rows', 'cols' and a numeric 'data' list");
    }
    if (rows > 0 && (m.rows != rows || m.cols != cols)) {
      throw InputError(where(key) + " is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                       ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
    }
    if (!cv::checkRange(m, true)) throw InputError(where(key) + " has non-finite values");
    return m;
  }

 private:
  std::string path_;
  YAML::Node root_;
};

// The camera of one file; its checks beyond the shapes are calibrationFromCameraInfoPair's.
CameraInfoCamera readRosCamera(const RosFile& f) {
  CameraInfoCamera c;
  c.source = f.where();
  c.k_name = "entry 'camera_matrix'";
  c.d_name = "entry 'distortion_coefficients'";
  c.r_name = "entry 'rectification_matrix'";
  c.p_name = "entry 'projection_matrix'";
  c.model_name = "entry 'distortion_model'";
  c.size = cv::Size(f.positiveInt("image_width"), f.positiveInt("image_height"));
  c.K = f.matrix("camera_matrix", 3, 3);
  c.distortion_model = f.text("distortion_model");
  c.D = f.matrix("distortion_coefficients", 0, 0).reshape(1, 1);
  c.R = f.matrix("rectification_matrix", 3, 3);
  c.P = f.matrix("projection_matrix", 3, 4);
  return c;
}

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// Checks one camera of a pair; returns whether it is a fisheye (equidistant) camera.
bool checkCameraInfoCamera(const CameraInfoCamera& c) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(c.source + ": " + field + " " + what);
  };
  if (c.size.width <= 0 || c.size.height <= 0) fail("image size", "is " + sizeText(c.size));
  if (c.K.size() != cv::Size(3, 3) || c.R.size() != cv::Size(3, 3) ||
      c.P.size() != cv::Size(4, 3) || c.D.rows != 1)
    throw InputError(c.source + ": K, R must be 3x3, P 3x4 and D one row");
  if (!cv::checkRange(c.K)) fail(c.k_name, "has non-finite values");
  if (!cv::checkRange(c.D)) fail(c.d_name, "has non-finite values");
  if (!cv::checkRange(c.R)) fail(c.r_name, "has non-finite values");
  if (!cv::checkRange(c.P)) fail(c.p_name, "has non-finite values");
  if (!(c.K.at<double>(0, 0) > 0) || !(c.K.at<double>(1, 1) > 0))
    fail(c.k_name, "has a non-positive focal length (uncalibrated camera?)");
  const std::string& model = c.distortion_model;
  const std::size_t expected = model == "plumb_bob"             ? 5
                               : model == "rational_polynomial" ? 8
                               : model == "equidistant"         ? 4
                                                                : 0;
  if (expected == 0)
    fail(c.model_name,
         "is '" + model + "', expected plumb_bob, rational_polynomial or equidistant");
  if (c.D.total() != expected)
    fail(c.d_name, "has " + std::to_string(c.D.total()) + " values; " + model + " needs " +
                       std::to_string(expected));
  const double orth = cv::norm(c.R.t() * c.R - cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
  if (orth > 1e-6 || cv::determinant(c.R) <= 0) fail(c.r_name, "is not a rotation matrix");
  if (!(c.P.at<double>(0, 0) > 0)) fail(c.p_name, "has a non-positive focal length");
  return model == "equidistant";
}

}  // namespace

StereoCalibration calibrationFromCameraInfoPair(const CameraInfoCamera& l,
                                                const CameraInfoCamera& r) {
  const bool fisheye = checkCameraInfoCamera(l);
  const bool right_fisheye = checkCameraInfoCamera(r);
  const std::string both = l.source + " and " + r.source;
  if (l.size != r.size)
    throw InputError(both + " have different image sizes (" + sizeText(l.size) + " and " +
                     sizeText(r.size) + ")");
  if (fisheye != right_fisheye || l.D.total() != r.D.total())
    throw InputError(both + " have different distortion models");
  // Right camera in the rectified frame of the left one: P2 = K' [I | t_rect] with t_rect =
  // (P2[0,3] / fx', P2[1,3] / fy', 0). Undoing the rectification rotations recovers the
  // extrinsics: x2 = R2^T (R1 x1 + t_rect), so R = R2^T R1 and T = R2^T t_rect.
  const cv::Mat t_rect = (cv::Mat_<double>(3, 1) << r.P.at<double>(0, 3) / r.P.at<double>(0, 0),
                          r.P.at<double>(1, 3) / r.P.at<double>(1, 1), 0.0);
  if (cv::norm(t_rect) == 0.0)
    throw InputError(r.source + ": " + r.p_name +
                     " has no baseline (P[0,3] = P[1,3] = 0), so it is not the right camera of a "
                     "calibrated stereo pair (is the RGB camera on the side given?)");
  StereoCalibration c;
  c.M1 = l.K.clone();
  c.D1 = l.D.clone();
  c.M2 = r.K.clone();
  c.D2 = r.D.clone();
  c.R = r.R.t() * l.R;
  c.T = r.R.t() * t_rect;
  c.image_size = l.size;
  c.fisheye = fisheye;
  return c;
}

StereoCalibration loadRosCameraInfoPair(const std::string& left_path,
                                        const std::string& right_path) {
  const RosFile lf(left_path), rf(right_path);
  // In order, so that the left file's error comes first (arguments have no evaluation order).
  const CameraInfoCamera left = readRosCamera(lf);
  return calibrationFromCameraInfoPair(left, readRosCamera(rf));
}

StereoCalibration loadCalibrationPath(const std::string& path, cv::Size fallback_size) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return loadStereoCalibration(path, fallback_size);
  const fs::path dir(path);
  if (fs::exists(dir / "stereo.yaml", ec)) {
    return loadStereoCalibration((dir / "stereo.yaml").string(), fallback_size);
  }
  if (fs::exists(dir / "left.yaml", ec) && fs::exists(dir / "right.yaml", ec)) {
    return loadRosCameraInfoPair((dir / "left.yaml").string(), (dir / "right.yaml").string());
  }
  throw InputError("calibration folder " + quoted(path) +
                   " has neither stereo.yaml nor left.yaml + right.yaml (as msstereo calibrate "
                   "writes them)");
}

namespace calib {

std::string rosCameraInfoYaml(const std::string& camera_name, cv::Size size, const cv::Mat& K,
                              const cv::Mat& D, bool fisheye, const cv::Mat& R, const cv::Mat& P) {
  const std::size_t n = D.total();
  const std::string model = fisheye ? "equidistant" : n == 8 ? "rational_polynomial" : "plumb_bob";
  std::ostringstream s;
  s << "image_width: " << size.width << "\n"
    << "image_height: " << size.height << "\n"
    << "camera_name: " << camera_name << "\n"
    << rosMatrix("camera_matrix", K) << "distortion_model: " << model << "\n"
    << rosMatrix("distortion_coefficients", cv::Mat(D).reshape(1, 1))
    << rosMatrix("rectification_matrix", R) << rosMatrix("projection_matrix", P);
  return s.str();
}

}  // namespace calib
}  // namespace msstereo
