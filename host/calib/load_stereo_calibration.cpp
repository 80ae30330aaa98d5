// Reading an OpenCV stereo calibration (M1 D1 M2 D2 R T + image size) with strict validation.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "calib/implausible_calibration.hpp"
#include "calib/opencv_safe_text.hpp"
#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"

namespace msstereo {
namespace {

// Calibration tools disagree on units; a real stereo rig wider than 5 m is implausible, while a
// millimetre baseline below 5 mm is too, so 5 separates the two well.
constexpr double kMillimetreGuessThreshold = 5.0;

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

std::string shapeOf(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

// The calibration entries may be spread over several files; errors must name the file the entry
// came from (or all files, when it is missing everywhere).
class CalibrationSource {
 public:
  struct Entry {
    cv::FileNode node;
    std::string path;
  };

  explicit CalibrationSource(const std::vector<std::string>& paths) : paths_(paths) {
    for (const std::string& path : paths_) files_.push_back(open(path));
  }

  std::optional<Entry> find(const std::string& name) const {
    for (size_t i = 0; i < files_.size(); ++i) {
      cv::FileNode node = (*files_[i])[name];
      if (!node.empty()) return Entry{node, paths_[i]};
    }
    return std::nullopt;
  }

  Entry require(const std::string& name) const {
    std::optional<Entry> entry = find(name);
    if (!entry) throw InputError(describeAll() + ": entry " + quoted(name) + " is missing");
    return *entry;
  }

  std::string describeAll() const {
    if (paths_.size() == 1) return "calibration file " + quoted(paths_[0]);
    std::string s = "calibration files ";
    for (size_t i = 0; i < paths_.size(); ++i) {
      if (i > 0) s += i + 1 == paths_.size() ? " and " : ", ";
      s += quoted(paths_[i]);
    }
    return s;
  }

 private:
  static std::unique_ptr<cv::FileStorage> open(const std::string& path) {
    const std::string where = "calibration file " + quoted(path);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw InputError(where + " does not exist or is not a regular file");
    }
    if (std::filesystem::file_size(path, ec) == 0) throw InputError(where + " is empty");
    // Some texts end or hang OpenCV's parser (found by fuzzing); they are refused first.
    calib::refuseTextOpenCvMishandles(readRegularFile(path, "calibration file", 16u << 20), where);
    auto fs = std::make_unique<cv::FileStorage>();
    try {
      if (!fs->open(path, cv::FileStorage::READ)) {
        throw InputError(where + " could not be opened as OpenCV YAML/XML/JSON");
      }
    } catch (const cv::Exception& e) {
      throw InputError(where + " is not parseable OpenCV YAML/XML/JSON: " + e.err);
    }
    cv::FileNode root = fs->root();
    if (root.empty() || !root.isMap() || root.size() == 0) {
      throw InputError(where + " is empty or has no top-level entries");
    }
    return fs;
  }

  std::vector<std::string> paths_;
  std::vector<std::unique_ptr<cv::FileStorage>> files_;
};

std::string where(const CalibrationSource::Entry& e, const std::string& name) {
  return "calibration file " + quoted(e.path) + ": entry " + quoted(name);
}

// Accepts an !!opencv-matrix or a flat sequence of numbers (read as 1xN), as hand-written files
// often store vectors as plain YAML lists.
cv::Mat readMatrix(const CalibrationSource::Entry& e, const std::string& name) {
  cv::Mat m;
  if (e.node.isSeq()) {
    // An empty list (found by fuzzing) would make reshape throw from inside OpenCV.
    if (e.node.size() == 0) throw InputError(where(e, name) + " is an empty sequence");
    std::vector<double> values;
    for (const cv::FileNode& item : e.node) {
      if (!item.isInt() && !item.isReal()) {
        throw InputError(where(e, name) + " is a sequence with a non-numeric element");
      }
      values.push_back(static_cast<double>(item));
    }
    m = cv::Mat(values, true).reshape(1, 1);
  } else if (e.node.isMap()) {
    // OpenCV allocates rows x cols before it reads the data: a header asking for millions of
    // entries (found by fuzzing) would take seconds and gigabytes. Ours hold at most 14 numbers.
    const cv::FileNode rows = e.node["rows"], cols = e.node["cols"], data = e.node["data"];
    if (!rows.isInt() || !cols.isInt() || int(rows) < 1 || int(cols) < 1 || int(rows) > 16 ||
        int(cols) > 16 || !data.isSeq() || data.size() != std::size_t(int(rows) * int(cols)))
      throw InputError(where(e, name) +
                       " is not a small !!opencv-matrix (rows and cols 1..16, as many data "
                       "values as rows x cols)");
    try {
      e.node >> m;
    } catch (const cv::Exception& ex) {
      throw InputError(where(e, name) + " is not a valid !!opencv-matrix: " + ex.err);
    }
  }
  if (m.empty()) throw InputError(where(e, name) + " is not a matrix or is empty");
  if (m.channels() != 1) {
    throw InputError(where(e, name) + " has " + std::to_string(m.channels()) +
                     " channels, expected 1");
  }
  m.convertTo(m, CV_64F);
  if (!cv::checkRange(m, true)) throw InputError(where(e, name) + " has non-finite values");
  return m;
}

cv::Mat readCameraMatrix(const CalibrationSource& src, const std::string& name) {
  const CalibrationSource::Entry e = src.require(name);
  cv::Mat m = readMatrix(e, name);
  if (m.rows != 3 || m.cols != 3) {
    throw InputError(where(e, name) + " is " + shapeOf(m) + ", expected 3x3");
  }
  if (!(m.at<double>(0, 0) > 0.0) || !(m.at<double>(1, 1) > 0.0)) {
    throw InputError(where(e, name) + " has a non-positive focal length");
  }
  if (m.at<double>(2, 0) != 0.0 || m.at<double>(2, 1) != 0.0 ||
      std::abs(m.at<double>(2, 2) - 1.0) > 1e-9) {
    throw InputError(where(e, name) + " has a last row other than [0, 0, 1]");
  }
  return m;
}

cv::Mat readDistortion(const CalibrationSource& src, const std::string& name) {
  const CalibrationSource::Entry e = src.require(name);
  cv::Mat m = readMatrix(e, name);
  const int n = static_cast<int>(m.total());
  const bool vector = m.rows == 1 || m.cols == 1;
  if (!vector || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    throw InputError(where(e, name) + " is " + shapeOf(m) +
                     ", expected 1xN or Nx1 with N in {4, 5, 8, 12, 14}");
  }
  return m.reshape(1, 1).clone();
}

cv::Mat readRotation(const CalibrationSource& src) {
  const CalibrationSource::Entry e = src.require("R");
  cv::Mat m = readMatrix(e, "R");
  if (m.total() == 3 && (m.rows == 1 || m.cols == 1)) {
    cv::Mat r;
    cv::Rodrigues(m.reshape(1, 3), r);
    return r;
  }
  if (m.rows != 3 || m.cols != 3) {
    throw InputError(where(e, "R") + " is " + shapeOf(m) +
                     ", expected 3x3 or a 3x1 / 1x3 Rodrigues vector");
  }
  // stereoRectify silently produces nonsense maps from a non-rotation, so catch it here.
  const double orth = cv::norm(m.t() * m - cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
  if (orth > 1e-3 || cv::determinant(m) <= 0.0) {
    throw InputError(where(e, "R") + " is not a rotation matrix (R^T R differs from I by " +
                     std::to_string(orth) + " or det(R) <= 0)");
  }
  return m;
}

cv::Mat readTranslation(const CalibrationSource& src) {
  const CalibrationSource::Entry e = src.require("T");
  cv::Mat t = readMatrix(e, "T");
  if (t.total() != 3 || (t.rows != 1 && t.cols != 1)) {
    throw InputError(where(e, "T") + " is " + shapeOf(t) + ", expected 3x1 or 1x3");
  }
  t = t.reshape(1, 3).clone();

  const double length = cv::norm(t);
  if (std::optional<CalibrationSource::Entry> units = src.find("T_units")) {
    if (!units->node.isString()) {
      throw InputError(where(*units, "T_units") + " must be the string \"m\" or \"mm\"");
    }
    const std::string u = static_cast<std::string>(units->node);
    if (u == "mm") {
      t *= 1e-3;
    } else if (u != "m") {
      throw InputError(where(*units, "T_units") + " is \"" + u + "\", expected \"m\" or \"mm\"");
    }
  } else if (length > kMillimetreGuessThreshold) {
    std::ostringstream notice;
    notice << "msstereo: " << where(e, "T") << " has length " << length
           << " and there is no T_units entry; assuming millimetres and converting to metres\n";
    std::cerr << notice.str();
    t *= 1e-3;
  }
  if (length == 0.0) {
    throw InputError(where(e, "T") + " is zero: both cameras would share one centre");
  }
  const std::string problem = calib::implausibleBaseline(t);
  if (!problem.empty()) throw InputError(where(e, "T") + problem);
  return t;
}

int readPositiveInt(const CalibrationSource::Entry& e, const std::string& name) {
  if (!e.node.isInt() && !e.node.isReal()) {
    throw InputError(where(e, name) + " is not a number");
  }
  const double v = static_cast<double>(e.node);
  if (!std::isfinite(v) || v != std::floor(v)) {
    throw InputError(where(e, name) + " is not an integer");
  }
  if (v <= 0.0 || v > 1e6) {
    throw InputError(where(e, name) + " must be a positive image dimension, got " +
                     std::to_string(static_cast<long long>(v)));
  }
  return static_cast<int>(v);
}

std::optional<cv::Size> readImageSize(const CalibrationSource& src) {
  for (const auto& [wname, hname] :
       {std::pair<const char*, const char*>{"width", "height"}, {"image_width", "image_height"}}) {
    std::optional<CalibrationSource::Entry> w = src.find(wname);
    std::optional<CalibrationSource::Entry> h = src.find(hname);
    if (!w && !h) continue;
    if (!w) src.require(wname);
    if (!h) src.require(hname);
    return cv::Size(readPositiveInt(*w, wname), readPositiveInt(*h, hname));
  }
  if (std::optional<CalibrationSource::Entry> e = src.find("imageSize")) {
    const cv::Mat m = readMatrix(*e, "imageSize");
    if (m.total() != 2 || (m.rows != 1 && m.cols != 1)) {
      throw InputError(where(*e, "imageSize") + " is " + shapeOf(m) +
                       ", expected 2 elements [width, height]");
    }
    const double w = m.at<double>(0), h = m.at<double>(1);
    if (w != std::floor(w) || h != std::floor(h) || w <= 0 || h <= 0 || w > 1e6 || h > 1e6) {
      throw InputError(where(*e, "imageSize") + " must hold two positive integers");
    }
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
  }
  return std::nullopt;
}

// Decides between the pinhole and the fisheye model, see the header.
bool readFisheye(const CalibrationSource& src, const StereoCalibration& calib) {
  if (std::optional<CalibrationSource::Entry> model = src.find("distortion_model")) {
    const std::string m = model->node.isString() ? static_cast<std::string>(model->node) : "";
    if (m != "pinhole" && m != "fisheye") {
      throw InputError(where(*model, "distortion_model") +
                       " must be the string \"pinhole\" or \"fisheye\"");
    }
    if (m == "pinhole") return false;
    for (const auto& [name, d] :
         {std::pair<const char*, const cv::Mat*>{"D1", &calib.D1}, {"D2", &calib.D2}}) {
      if (d->total() != 4) {
        throw InputError(where(src.require(name), name) + " has " + std::to_string(d->total()) +
                         " coefficients; the fisheye model needs 4");
      }
    }
    return true;
  }
  if (calib.D1.total() != 4 || calib.D2.total() != 4) return false;
  auto implausible = [](const cv::Mat& d) {
    return std::abs(d.at<double>(2)) > 0.1 || std::abs(d.at<double>(3)) > 0.1;
  };
  if (!implausible(calib.D1) && !implausible(calib.D2)) return false;
  std::cerr << "msstereo: " + src.describeAll() +
                   ": D1/D2 have tangential terms above 0.1 and there is no distortion_model "
                   "entry; assuming cv::fisheye coefficients\n";
  return true;
}

// Values no real rig has, checked once the image size is known, so they fail here naming the
// entry instead of giving 99 % bad pixels, empty clouds or an error after the whole pipeline.
void checkPlausible(const CalibrationSource& src, const StereoCalibration& c) {
  const auto check = [&](const char* name, const std::string& problem) {
    if (!problem.empty()) throw InputError(where(src.require(name), name) + problem);
  };
  check("M1", calib::implausibleCameraMatrix(c.M1, c.image_size));
  check("M2", calib::implausibleCameraMatrix(c.M2, c.image_size));
  check("D1", calib::implausibleDistortion(c.D1));
  check("D2", calib::implausibleDistortion(c.D2));
  check("R", calib::implausibleRotation(c.R));
}

StereoCalibration load(const std::vector<std::string>& paths, std::optional<cv::Size> fallback) {
  const CalibrationSource src(paths);
  StereoCalibration calib;
  calib.M1 = readCameraMatrix(src, "M1");
  calib.D1 = readDistortion(src, "D1");
  calib.M2 = readCameraMatrix(src, "M2");
  calib.D2 = readDistortion(src, "D2");
  calib.R = readRotation(src);
  calib.T = readTranslation(src);
  calib.fisheye = readFisheye(src, calib);

  if (std::optional<cv::Size> size = readImageSize(src)) {
    calib.image_size = *size;
  } else if (fallback && fallback->width > 0 && fallback->height > 0) {
    calib.image_size = *fallback;
  } else if (fallback) {
    throw InputError(src.describeAll() +
                     ": entry 'width'/'height' (or 'image_width'/'image_height', 'imageSize') is "
                     "missing and the fallback image size " +
                     std::to_string(fallback->width) + "x" + std::to_string(fallback->height) +
                     " is not positive");
  } else {
    throw InputError(src.describeAll() +
                     ": entry 'width'/'height' (or 'image_width'/'image_height', 'imageSize') is "
                     "missing: the file has no image size; pass the input image size as fallback");
  }
  checkPlausible(src, calib);
  if (std::optional<CalibrationSource::Entry> card = src.find("gray_card_rows")) {
    const double rows = card->node.isInt() || card->node.isReal() ? double(card->node) : -1;
    if (!(rows >= 0 && rows < calib.image_size.height) || rows != std::floor(rows))
      throw InputError(where(*card, "gray_card_rows") + " must be a row count 0 .. " +
                       std::to_string(calib.image_size.height - 1));
    calib.gray_card_rows = static_cast<int>(rows);
  }
  return calib;
}

}  // namespace

StereoCalibration loadStereoCalibration(const std::string& path) {
  return load({path}, {});
}

StereoCalibration loadStereoCalibration(const std::string& path, cv::Size fallback_size) {
  return load({path}, fallback_size);
}

StereoCalibration loadStereoCalibrationFiles(const std::string& intrinsics_path,
                                             const std::string& extrinsics_path,
                                             cv::Size fallback_size) {
  std::optional<cv::Size> fallback;
  if (!fallback_size.empty()) fallback = fallback_size;
  return load({intrinsics_path, extrinsics_path}, fallback);
}

}  // namespace msstereo
