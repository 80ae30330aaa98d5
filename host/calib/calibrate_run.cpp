// `msstereo calibrate` as a function: detection, all models, reference, and the calibration
// folder written all-or-nothing.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calib/calibrate.hpp"
#include "msstereo/io.hpp"

namespace msstereo::calib {
namespace {

namespace fs = std::filesystem;

// Files are written under temporary names first and renamed together at the end, so a failure
// while writing any of them leaves none of them (a calibration folder with a stereo.yaml but an
// outdated left.yaml would silently disagree with itself).
class StagedFiles {
 public:
  ~StagedFiles() {
    std::error_code ec;
    for (const auto& f : staged_) fs::remove(f.first, ec);
  }

  void text(const std::string& final_path, const std::string& content) {
    const std::string tmp = temporaryPathFor(final_path);
    staged_.emplace_back(tmp, final_path);
    writeTextAtomic(tmp, content);
  }

  void image(const std::string& final_path, const cv::Mat& img) {
    const std::string tmp = temporaryPathFor(final_path);
    staged_.emplace_back(tmp, final_path);
    writeImageAtomic(tmp, img);
  }

  std::vector<std::string> commitAll() {
    std::vector<std::string> done;
    try {
      for (const auto& [tmp, final_path] : staged_) {
        commitFile(tmp, final_path);
        done.push_back(final_path);
      }
    } catch (...) {
      // A rename failing half-way (the folder vanished, a read-only mount) must not leave a
      // mixed set behind either.
      std::error_code ec;
      for (const std::string& f : done) fs::remove(f, ec);
      throw;
    }
    staged_.clear();
    return done;
  }

 private:
  std::vector<std::pair<std::string, std::string>> staged_;
};

nlohmann::json matJson(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  std::vector<double> v(d.begin<double>(), d.end<double>());
  return v;
}

double rotationDegrees(const cv::Mat& R) {
  cv::Mat r;
  cv::Rodrigues(R, r);
  return cv::norm(r) * 180.0 / CV_PI;
}

// Angle between two rotations, degrees.
double rotationDifferenceDegrees(const cv::Mat& a, const cv::Mat& b) {
  return rotationDegrees(a.t() * b);
}

nlohmann::json evalJson(const Evaluation& e) {
  return {{"left_rms_px", e.left_rms},
          {"right_rms_px", e.right_rms},
          {"pair_rms_px", e.pair_rms},
          {"epipolar_rms_px", e.epipolar_rms}};
}

nlohmann::json calibJson(const StereoCalibration& c) {
  const Rectifier r = Rectifier::create(c, true);
  return {{"M1", matJson(c.M1)},
          {"D1", matJson(c.D1)},
          {"M2", matJson(c.M2)},
          {"D2", matJson(c.D2)},
          {"T_m", matJson(c.T)},
          {"baseline_m", cv::norm(c.T)},
          {"rotation_deg", rotationDegrees(c.R)},
          {"rectified_focal_px", r.geometry.focal_px},
          {"distortion_model", c.fisheye ? "fisheye" : "pinhole"}};
}

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double worst(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

std::string buildReportJson(const CalibrateRequest& req, const CalibrateOutcome& out) {
  const DetectionSet& set = out.detections;
  const StereoFit& fit = out.fit;
  nlohmann::json j;
  j["msstereo_version"] = MSSTEREO_VERSION;
  j["image"] = {{"width", set.image_size.width}, {"height", set.image_size.height}};
  nlohmann::json targets = nlohmann::json::array();
  for (const TargetSpec& t : req.targets) targets.push_back(t.text());
  j["targets"] = targets;
  j["left_glob"] = req.left_glob;
  j["right_glob"] = req.right_glob;
  j["rgb_side"] = req.rgb_is_left ? "left" : "right";
  j["model"] = modelName(fit.model);
  j["usable_pairs"] = set.pairs.size();
  j["cameras"] = {{"left",
                   {{"role", req.rgb_is_left ? "rgb" : "nir"},
                    {"rms_px", fit.eval.left_rms},
                    {"calibration_rms_px", fit.left_rms},
                    {"M", matJson(fit.calib.M1)},
                    {"D", matJson(fit.calib.D1)}}},
                  {"right",
                   {{"role", req.rgb_is_left ? "nir" : "rgb"},
                    {"rms_px", fit.eval.right_rms},
                    {"calibration_rms_px", fit.right_rms},
                    {"M", matJson(fit.calib.M2)},
                    {"D", matJson(fit.calib.D2)}}}};
  const Rectifier rect = Rectifier::create(fit.calib, req.rgb_is_left);
  j["pair"] = {
      {"rms_px", fit.eval.pair_rms},         {"stereo_calibration_rms_px", fit.stereo_rms},
      {"R", matJson(fit.calib.R)},           {"T_m", matJson(fit.calib.T)},
      {"baseline_m", cv::norm(fit.calib.T)}, {"rotation_deg", rotationDegrees(fit.calib.R)}};
  j["rectified"] = {{"focal_px", rect.geometry.focal_px},
                    {"cx", rect.geometry.cx},
                    {"cy", rect.geometry.cy},
                    {"baseline_m", rect.geometry.baseline_m},
                    {"epipolar_rms_px", fit.eval.epipolar_rms}};
  nlohmann::json images = nlohmann::json::array();
  for (std::size_t i = 0; i < set.pairs.size(); ++i) {
    const PairObservation& p = set.pairs[i];
    images.push_back({{"left", p.left_file},
                      {"right", p.right_file},
                      {"target", req.targets[static_cast<std::size_t>(p.target)].text()},
                      {"left_detection", p.left_method},
                      {"right_detection", p.right_method},
                      {"left_rms_px", fit.eval.left_per_view[i]},
                      {"right_rms_px", fit.eval.right_per_view[i]},
                      {"pair_rms_px", fit.eval.pair_per_view[i]},
                      {"epipolar_rms_px", fit.eval.epipolar_per_view[i]}});
  }
  j["images"] = images;
  nlohmann::json rejected = nlohmann::json::array();
  for (const Rejection& r : set.rejected) {
    rejected.push_back({{"left", r.left_file}, {"right", r.right_file}, {"reason", r.reason}});
  }
  j["rejected"] = rejected;
  nlohmann::json models = nlohmann::json::array();
  for (const StereoFit& m : out.all_models) {
    nlohmann::json e = evalJson(m.eval);
    e["model"] = modelName(m.model);
    e["distortion_coefficients"] = m.calib.D1.total();
    e["baseline_m"] = cv::norm(m.calib.T);
    e["worst_pair_epipolar_px"] = worst(m.eval.epipolar_per_view);
    models.push_back(e);
  }
  j["models"] = models;
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [name, ms] : out.timings_ms) timings[name] = ms;
  j["timings_ms"] = timings;
  if (out.has_reference) {
    nlohmann::json r = calibJson(out.reference);
    r["intrinsics"] = req.reference_intrinsics;
    r["extrinsics"] = req.reference_extrinsics;
    r["evaluation"] = evalJson(out.reference_eval);
    r["rotation_difference_deg"] = rotationDifferenceDegrees(out.reference.R, fit.calib.R);
    j["reference"] = r;
  }
  return j.dump(2) + "\n";
}

std::string buildReportMarkdown(const CalibrateRequest& req, const CalibrateOutcome& out) {
  const DetectionSet& set = out.detections;
  const StereoFit& fit = out.fit;
  std::ostringstream s;
  s << "# Stereo calibration report\n\n";
  s << "Images " << set.image_size.width << "x" << set.image_size.height << ", " << set.pairs.size()
    << " usable pairs of " << set.pairs.size() + set.rejected.size() << ", model **"
    << modelName(fit.model) << "**, RGB camera: " << (req.rgb_is_left ? "left" : "right")
    << ". Targets:";
  for (const TargetSpec& t : req.targets) s << " `" << t.text() << "`";
  s << ".\n\n";
  s << "| figure | value |\n|---|---|\n";
  s << "| left RMS reprojection error | " << fmt(fit.eval.left_rms, 3) << " px |\n";
  s << "| right RMS reprojection error | " << fmt(fit.eval.right_rms, 3) << " px |\n";
  s << "| pair RMS reprojection error (right placed by R, T) | " << fmt(fit.eval.pair_rms, 3)
    << " px |\n";
  s << "| rectified epipolar error (RMS of row differences) | " << fmt(fit.eval.epipolar_rms, 3)
    << " px |\n";
  s << "| baseline | " << fmt(cv::norm(fit.calib.T) * 1000.0, 2) << " mm |\n\n";

  s << "## Per image\n\n| left | right | target | left px | right px | pair px | epipolar px |\n"
       "|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < set.pairs.size(); ++i) {
    const PairObservation& p = set.pairs[i];
    s << "| " << fs::path(p.left_file).filename().string() << " | "
      << fs::path(p.right_file).filename().string() << " | "
      << req.targets[static_cast<std::size_t>(p.target)].text() << " | "
      << fmt(fit.eval.left_per_view[i], 3) << " | " << fmt(fit.eval.right_per_view[i], 3) << " | "
      << fmt(fit.eval.pair_per_view[i], 3) << " | " << fmt(fit.eval.epipolar_per_view[i], 3)
      << " |\n";
  }
  s << "\n## Rejected pairs\n\n";
  if (set.rejected.empty()) s << "None.\n";
  for (const Rejection& r : set.rejected) {
    s << "- `" << r.left_file << "` / `" << r.right_file << "`: " << r.reason << "\n";
  }
  s << "\n## Distortion models on these images\n\n"
       "| model | coefficients | left px | right px | pair px | epipolar px | worst pair epipolar "
       "px | "
       "baseline mm |\n|---|---|---|---|---|---|---|---|\n";
  for (const StereoFit& m : out.all_models) {
    s << "| " << modelName(m.model) << (m.model == fit.model ? " (written)" : "") << " | "
      << m.calib.D1.total() << " | " << fmt(m.eval.left_rms, 3) << " | " << fmt(m.eval.right_rms, 3)
      << " | " << fmt(m.eval.pair_rms, 3) << " | " << fmt(m.eval.epipolar_rms, 3) << " | "
      << fmt(worst(m.eval.epipolar_per_view), 3) << " | " << fmt(cv::norm(m.calib.T) * 1000.0, 2)
      << " |\n";
  }
  if (out.has_reference) {
    const StereoCalibration& r = out.reference;
    const StereoCalibration& c = fit.calib;
    const Evaluation& re = out.reference_eval;
    s << "\n## This calibration vs the reference\n\nReference: `" << req.reference_intrinsics
      << "` + `" << req.reference_extrinsics << "` (" << (r.fisheye ? "fisheye" : "pinhole")
      << " model). Errors of both measured on the same detections, poses fitted per view.\n\n"
      << "| figure | msstereo | reference |\n|---|---|---|\n";
    auto row = [&](const std::string& name, double ours, double theirs, int decimals) {
      s << "| " << name << " | " << fmt(ours, decimals) << " | " << fmt(theirs, decimals) << " |\n";
    };
    row("left fx (px)", c.M1.at<double>(0, 0), r.M1.at<double>(0, 0), 2);
    row("left fy (px)", c.M1.at<double>(1, 1), r.M1.at<double>(1, 1), 2);
    row("left cx (px)", c.M1.at<double>(0, 2), r.M1.at<double>(0, 2), 2);
    row("left cy (px)", c.M1.at<double>(1, 2), r.M1.at<double>(1, 2), 2);
    row("right fx (px)", c.M2.at<double>(0, 0), r.M2.at<double>(0, 0), 2);
    row("right fy (px)", c.M2.at<double>(1, 1), r.M2.at<double>(1, 1), 2);
    row("right cx (px)", c.M2.at<double>(0, 2), r.M2.at<double>(0, 2), 2);
    row("right cy (px)", c.M2.at<double>(1, 2), r.M2.at<double>(1, 2), 2);
    row("baseline |T| (mm)", cv::norm(c.T) * 1000.0, cv::norm(r.T) * 1000.0, 2);
    row("rotation between cameras (deg)", rotationDegrees(c.R), rotationDegrees(r.R), 3);
    row("left RMS reprojection (px)", fit.eval.left_rms, re.left_rms, 3);
    row("right RMS reprojection (px)", fit.eval.right_rms, re.right_rms, 3);
    row("pair RMS reprojection (px)", fit.eval.pair_rms, re.pair_rms, 3);
    row("rectified epipolar RMS (px)", fit.eval.epipolar_rms, re.epipolar_rms, 3);
    s << "\nRotation difference between the two calibrations: "
      << fmt(rotationDifferenceDegrees(r.R, c.R), 3) << " deg.\n";
  }
  s << "\n![rectified pair](rectified_pair.png)\n";
  return s.str();
}

cv::Mat toBgr8(const cv::Mat& img) {
  cv::Mat g = img;
  if (g.depth() != CV_8U) g = toGray8(g);
  cv::Mat out;
  if (g.channels() == 1) {
    cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
  } else if (g.channels() == 4) {
    cv::cvtColor(g, out, cv::COLOR_BGRA2BGR);
  } else {
    out = g;
  }
  return out;
}

// The first usable pair, rectified, side by side, with horizontal lines: a target point must sit
// on the same line in both halves.
cv::Mat rectifiedPairPicture(const DetectionSet& set, const StereoCalibration& calib,
                             const Evaluation& eval) {
  const PairObservation& p = set.pairs.front();
  const cv::Mat l = toBgr8(readImageChecked(p.left_file, "left image"));
  const cv::Mat r = toBgr8(readImageChecked(p.right_file, "right image"));
  const Rectifier rect = Rectifier::create(calib, true);
  cv::Mat lr, rr, both;
  rect.rectify(l, r, lr, rr);
  cv::hconcat(lr, rr, both);
  const int step = std::max(16, both.rows / 30);
  for (int y = step / 2; y < both.rows; y += step) {
    cv::line(both, {0, y}, {both.cols - 1, y}, cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
  }
  const double scale = std::max(0.6, both.rows / 900.0);
  const std::string label = "rectified, epipolar RMS " + fmt(eval.epipolar_rms, 3) + " px  (" +
                            fs::path(p.left_file).filename().string() + " | " +
                            fs::path(p.right_file).filename().string() + ")";
  cv::putText(both, label, {10, static_cast<int>(30 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), static_cast<int>(4 * scale), cv::LINE_AA);
  cv::putText(both, label, {10, static_cast<int>(30 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(255, 255, 255), static_cast<int>(1.5 * scale), cv::LINE_AA);
  return both;
}

}  // namespace

std::string opencvStereoYaml(const StereoCalibration& calib, const Rectifier& rect,
                             bool rgb_is_left, const std::string& comment) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(comment);
  fs << "width" << calib.image_size.width << "height" << calib.image_size.height;
  fs.writeComment(calib.fisheye ? "cv::fisheye (equidistant) model, D = k1 k2 k3 k4"
                  : calib.D1.total() == 8
                      ? "pinhole with the rational model (CALIB_RATIONAL_MODEL), D = k1 k2 p1 p2 "
                        "k3 k4 k5 k6"
                      : "pinhole, D = k1 k2 p1 p2 k3");
  fs << "distortion_model" << (calib.fisheye ? "fisheye" : "pinhole");
  fs << "rgb_side" << (rgb_is_left ? "left" : "right");
  fs << "M1" << calib.M1 << "D1" << calib.D1 << "M2" << calib.M2 << "D2" << calib.D2;
  fs.writeComment("camera 1 (left) to camera 2 (right): x2 = R x1 + T");
  fs << "R" << calib.R << "T" << calib.T << "T_units"
     << "m";
  fs.writeComment("rectification (cv::stereoRectify, alpha 0; fisheye: balance 0), P2 and Q in m");
  fs << "R1" << rect.R1 << "R2" << rect.R2 << "P1" << rect.P1 << "P2" << rect.P2 << "Q" << rect.Q;
  return fs.releaseAndGetString();
}

CalibrateOutcome runCalibrate(const CalibrateRequest& req) {
  if (req.targets.empty()) throw InputError("calibrate: no target given");
  for (std::size_t a = 0; a < req.targets.size(); ++a) {
    for (std::size_t b = a + 1; b < req.targets.size(); ++b) {
      // Detection tells targets apart only by kind and grid size; two specs that differ in
      // spacing alone would be found interchangeably and give the wrong scale.
      if (req.targets[a].kind == req.targets[b].kind &&
          req.targets[a].grid == req.targets[b].grid) {
        throw InputError("--target '" + req.targets[a].text() + "' and '" + req.targets[b].text() +
                         "' have the same kind and grid size, so their images cannot be told "
                         "apart; targets of several scales need different grids");
      }
    }
  }
  if (req.reference_intrinsics.empty() != req.reference_extrinsics.empty()) {
    throw InputError("calibrate: give both --reference-intrinsics and --reference-extrinsics");
  }
  const std::vector<std::string> left = expandGlob(req.left_glob, "--left");
  const std::vector<std::string> right = expandGlob(req.right_glob, "--right");

  CalibrateOutcome out;
  auto clock_start = std::chrono::steady_clock::now();
  auto lap = [&](const std::string& name) {
    const auto now = std::chrono::steady_clock::now();
    out.timings_ms.emplace_back(
        name, std::chrono::duration<double, std::milli>(now - clock_start).count());
    clock_start = now;
  };
  out.detections = detectPairs(left, right, req.targets);
  lap("detection");
  const DetectionSet& set = out.detections;
  if (!req.quiet) {
    for (const Rejection& r : set.rejected) {
      std::cerr << "msstereo calibrate: skipping '" << r.left_file << "' / '" << r.right_file
                << "': " << r.reason << "\n";
    }
  }
  if (static_cast<int>(set.pairs.size()) < kMinUsablePairs) {
    std::string msg = "only " + std::to_string(set.pairs.size()) + " usable pairs, at least " +
                      std::to_string(kMinUsablePairs) + " are needed";
    if (!set.rejected.empty()) msg += "; rejected:";
    for (const Rejection& r : set.rejected) {
      msg += "\n  '" + r.left_file + "' / '" + r.right_file + "': " + r.reason;
    }
    throw InputError(msg);
  }
  if (!req.reference_intrinsics.empty()) {
    out.reference = loadStereoCalibrationFiles(req.reference_intrinsics, req.reference_extrinsics,
                                               set.image_size);
    if (out.reference.image_size != set.image_size) {
      throw InputError("reference calibration '" + req.reference_intrinsics + "' is for " +
                       std::to_string(out.reference.image_size.width) + "x" +
                       std::to_string(out.reference.image_size.height) + " images, these are " +
                       std::to_string(set.image_size.width) + "x" +
                       std::to_string(set.image_size.height));
    }
    out.has_reference = true;
    out.reference_eval = evaluateCalibration(out.reference, set, req.targets);
    lap("reference");
  }

  // Every model is fitted (a second each) so that the report shows what the choice is worth on
  // the user's own lenses; only a failure of the requested one is an error.
  for (DistortionModel m :
       {DistortionModel::kPinhole, DistortionModel::kRational, DistortionModel::kFisheye}) {
    try {
      out.all_models.push_back(calibrateStereo(set, req.targets, m));
      if (m == req.model) out.fit = out.all_models.back();
    } catch (const InputError& e) {
      if (m == req.model) throw;
      if (!req.quiet) std::cerr << "msstereo calibrate: note: " << e.what() << "\n";
    }
    lap("calibrate_" + modelName(m));
  }

  if (req.model == DistortionModel::kAuto) {
    out.fit = chooseModel(out.all_models, set, req.targets);
    lap("choose_model");
  }
  const StereoFit& fit = out.fit;
  // The same left and right images give T of about 1e-16, which passes a zero test: refuse to
  // write a calibration whose baseline no rig has (process would make every point the camera).
  if (!(cv::norm(fit.calib.T) >= kMinBaselineM)) {
    std::ostringstream text;
    text << "calibrate: the " << modelName(fit.model) << " fit gives a baseline of "
         << cv::norm(fit.calib.T) * 1000.0
         << " mm, below the 1 mm minimum: are --left and --right the same camera's images?";
    throw InputError(text.str());
  }
  const Rectifier rect = Rectifier::create(fit.calib, req.rgb_is_left);
  // A calibration whose rectified views are mostly black cannot be used (process refuses it too).
  for (const auto& [view, share] : {std::pair<const char*, double>{"left", rect.valid_share_left},
                                    {"right", rect.valid_share_right}})
    if (share < kMinRectifiedValidShare) {
      std::ostringstream text;
      text << "calibrate: with the " << modelName(fit.model) << " model the rectified " << view
           << " view shows the camera image in only " << static_cast<int>(100 * share)
           << " % of its pixels; nothing was written (try another --model)";
      throw InputError(text.str());
    }
  const cv::Mat picture = rectifiedPairPicture(set, fit.calib, fit.eval);
  const std::string left_name = req.rgb_is_left ? "rgb" : "nir";
  const std::string right_name = req.rgb_is_left ? "nir" : "rgb";
  const std::string yaml = opencvStereoYaml(
      fit.calib, rect, req.rgb_is_left,
      "msstereo calibrate: " + std::to_string(set.pairs.size()) + " pairs, model " +
          modelName(fit.model) + ", epipolar RMS " + fmt(fit.eval.epipolar_rms, 3) + " px");
  lap("picture");
  const std::string report_json = buildReportJson(req, out);
  const std::string report_md = buildReportMarkdown(req, out);

  std::error_code ec;
  const bool created = !fs::exists(req.out_dir, ec);
  fs::create_directories(req.out_dir, ec);
  if (!fs::is_directory(req.out_dir)) {
    throw InputError("--out '" + req.out_dir + "': cannot create the folder (" + ec.message() +
                     ")");
  }
  try {
    StagedFiles files;
    const fs::path dir(req.out_dir);
    files.text((dir / "stereo.yaml").string(), yaml);
    files.text((dir / "left.yaml").string(),
               rosCameraInfoYaml(left_name, fit.calib.image_size, fit.calib.M1, fit.calib.D1,
                                 fit.calib.fisheye, rect.R1, rect.P1));
    files.text((dir / "right.yaml").string(),
               rosCameraInfoYaml(right_name, fit.calib.image_size, fit.calib.M2, fit.calib.D2,
                                 fit.calib.fisheye, rect.R2, rect.P2));
    files.text((dir / "report.json").string(), report_json);
    files.text((dir / "report.md").string(), report_md);
    files.image((dir / "rectified_pair.png").string(), picture);
    out.written = files.commitAll();
  } catch (...) {
    if (created) fs::remove(req.out_dir, ec);  // only removes it when empty
    throw;
  }
  return out;
}

}  // namespace msstereo::calib
