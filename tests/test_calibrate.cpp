// `msstereo calibrate` on the real acircles-stereo set (11 pairs of a wide-angle RGB rig and the
// author's own OpenCV result), its two output formats, and its bad-input behaviour.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "calib/calibrate.hpp"
#include "msstereo/calibration.hpp"

namespace fs = std::filesystem;
using msstereo::calib::DistortionModel;

namespace {

const fs::path kSet = fs::path(MSSTEREO_DATA_DIR) / "calibration" / "acircles-stereo";
const fs::path kImages = kSet / "save_image";
const fs::path kParams = kSet / "save_param";
// The data set does not state its circle spacing; 14 mm reproduces the author's 52 mm baseline
// (a spacing only scales T, never a pixel error).
constexpr double kSpacing = 0.014;

// Skipped with a message naming the folder when the data is absent; in CI that is a failure.
bool haveSet() {
  std::error_code ec;
  if (fs::is_directory(kImages, ec)) return true;
  if (std::getenv("CI") != nullptr) {
    ADD_FAILURE() << "calibration data folder " << kImages << " is missing (CI is set)";
  } else {
    [] { GTEST_SKIP() << "calibration data folder missing: " << kImages.string(); }();
  }
  return false;
}

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("msstereo_calibrate_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One calibration of the whole set per test binary: every real-data test reads this.
struct Shared {
  fs::path dir;
  msstereo::calib::CalibrateOutcome out;
  std::string error;
  ~Shared() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir.parent_path(), ec);
  }
};

const Shared& shared() {
  static Shared s = [] {
    Shared r;
    r.dir = freshDir("shared") / "calib";
    msstereo::calib::CalibrateRequest req;
    req.targets.push_back(msstereo::calib::parseTargetSpec("acircles:4x11:0.014", "test"));
    req.left_glob = (kImages / "image_*_left.jpg").string();
    req.right_glob = (kImages / "image_*_right.jpg").string();
    req.out_dir = r.dir.string();
    req.reference_intrinsics = (kParams / "intrinsics.yml").string();
    req.reference_extrinsics = (kParams / "extrinsics.yml").string();
    req.quiet = true;
    try {
      testing::internal::CaptureStderr();  // the reference loader's unit notices
      r.out = msstereo::calib::runCalibrate(req);
      testing::internal::GetCapturedStderr();
    } catch (const std::exception& e) {
      testing::internal::GetCapturedStderr();
      r.error = e.what();
    }
    return r;
  }();
  return s;
}

#define REQUIRE_SHARED()      \
  if (!haveSet()) return;     \
  const Shared& s = shared(); \
  ASSERT_TRUE(s.error.empty()) << "calibrate failed: " << s.error

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

struct CliResult {
  int code = -1;
  std::string err;
};

CliResult runCli(const std::string& args, const fs::path& scratch) {
  const fs::path err = scratch / "cli_stderr.txt";
  const std::string cmd =
      std::string(MSSTEREO_CLI) + " " + args + " >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

// Copies the first `n` pairs of the real set into `dir` (names kept).
void copyPairs(const fs::path& dir, int n) {
  for (int i = 0; i < n; ++i) {
    for (const char* side : {"left", "right"}) {
      const std::string name = "image_" + std::to_string(i) + "_" + side + ".jpg";
      fs::copy_file(kImages / name, dir / name, fs::copy_options::overwrite_existing);
    }
  }
}

std::string calibrateArgs(const fs::path& in, const fs::path& out) {
  return "calibrate --pattern acircles --rows 11 --cols 4 --spacing 0.014 --left '" +
         (in / "*_left.jpg").string() + "' --right '" + (in / "*_right.jpg").string() +
         "' --out '" + out.string() + "' --quiet";
}

bool emptyOrAbsent(const fs::path& dir) {
  std::error_code ec;
  return !fs::exists(dir, ec) || fs::is_empty(dir, ec);
}

}  // namespace

TEST(CalibrateRealData, EveryPairUsableAndUnderOnePixelPerCamera) {
  REQUIRE_SHARED();
  EXPECT_EQ(s.out.detections.pairs.size(), 11u);
  EXPECT_TRUE(s.out.detections.rejected.empty());
  EXPECT_EQ(s.out.detections.image_size, cv::Size(960, 1080));
  EXPECT_NE(s.out.fit.model, msstereo::calib::DistortionModel::kAuto);  // a real model is written
  EXPECT_LT(s.out.fit.eval.left_rms, 1.0);
  EXPECT_LT(s.out.fit.eval.right_rms, 1.0);
  EXPECT_LT(s.out.fit.eval.pair_rms, 1.0);
  for (const char* f : {"stereo.yaml", "left.yaml", "right.yaml", "report.json", "report.md",
                        "rectified_pair.png"}) {
    EXPECT_TRUE(fs::is_regular_file(s.dir / f)) << f;
  }
  const cv::Mat picture = cv::imread((s.dir / "rectified_pair.png").string());
  EXPECT_EQ(picture.size(), cv::Size(2 * 960, 1080));
  std::ifstream in(s.dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["images"].size(), 11u);
  EXPECT_LT(j["cameras"]["left"]["rms_px"].get<double>(), 1.0);
  EXPECT_TRUE(j.contains("reference"));
  EXPECT_EQ(j["models"].size(), 3u);
}

TEST(CalibrateRealData, RectifiedCircleCentresOnTheSameRow) {
  REQUIRE_SHARED();
  // From the file, as `process` reads it.
  const msstereo::StereoCalibration c =
      msstereo::loadStereoCalibration((s.dir / "stereo.yaml").string());
  const msstereo::calib::Evaluation e = msstereo::calib::evaluateCalibration(
      c, s.out.detections, {msstereo::calib::parseTargetSpec("acircles:4x11:0.014", "t")});
  ASSERT_EQ(e.epipolar_per_view.size(), 11u);
  for (std::size_t i = 0; i < e.epipolar_per_view.size(); ++i) {
    EXPECT_LT(e.epipolar_per_view[i], 1.0) << s.out.detections.pairs[i].left_file;
  }
  EXPECT_LT(e.epipolar_rms, 0.5);

  // Independently of the point model: find the circles again in the rectified images themselves.
  const msstereo::Rectifier rect = msstereo::Rectifier::create(c, true);
  const msstereo::calib::TargetSpec spec = msstereo::calib::parseTargetSpec("acircles:4x11:1", "t");
  int found = 0;
  for (const auto& p : s.out.detections.pairs) {
    cv::Mat l, r;
    rect.rectify(cv::imread(p.left_file, cv::IMREAD_GRAYSCALE),
                 cv::imread(p.right_file, cv::IMREAD_GRAYSCALE), l, r);
    const auto dl = msstereo::calib::detectTarget(l, spec);
    const auto dr = msstereo::calib::detectTarget(r, spec);
    if (!dl.found || !dr.found) continue;  // balance 0 crops targets near the border
    ++found;
    double sum = 0;
    for (std::size_t k = 0; k < dl.points.size(); ++k) {
      const double d = dl.points[k].y - dr.points[k].y;
      sum += d * d;
    }
    EXPECT_LT(std::sqrt(sum / dl.points.size()), 1.0) << p.left_file;
  }
  EXPECT_GE(found, 6);
}

TEST(CalibrateRealData, OpenCvYamlAndRosPairGiveTheSameMaps) {
  REQUIRE_SHARED();
  const msstereo::StereoCalibration a =
      msstereo::loadStereoCalibration((s.dir / "stereo.yaml").string());
  const msstereo::StereoCalibration b = msstereo::loadRosCameraInfoPair(
      (s.dir / "left.yaml").string(), (s.dir / "right.yaml").string());
  EXPECT_EQ(a.fisheye, b.fisheye);
  EXPECT_EQ(a.image_size, b.image_size);
  const msstereo::Rectifier ra = msstereo::Rectifier::create(a, true);
  const msstereo::Rectifier rb = msstereo::Rectifier::create(b, true);
  EXPECT_LT(maxAbsDiff(ra.map1x, rb.map1x), 1e-3);
  EXPECT_LT(maxAbsDiff(ra.map1y, rb.map1y), 1e-3);
  EXPECT_LT(maxAbsDiff(ra.map2x, rb.map2x), 1e-3);
  EXPECT_LT(maxAbsDiff(ra.map2y, rb.map2y), 1e-3);
  EXPECT_NEAR(ra.geometry.baseline_m, rb.geometry.baseline_m, 1e-9);

  // The folder form of `process --calib`: stereo.yaml, and the ROS pair alone.
  const msstereo::Rectifier rc =
      msstereo::Rectifier::create(msstereo::loadCalibrationPath(s.dir.string(), {}), true);
  EXPECT_EQ(maxAbsDiff(ra.map1x, rc.map1x), 0.0);
  const fs::path ros_only = freshDir("ros_only");
  fs::copy_file(s.dir / "left.yaml", ros_only / "left.yaml");
  fs::copy_file(s.dir / "right.yaml", ros_only / "right.yaml");
  const msstereo::Rectifier rd =
      msstereo::Rectifier::create(msstereo::loadCalibrationPath(ros_only.string(), {}), true);
  EXPECT_LT(maxAbsDiff(ra.map2y, rd.map2y), 1e-3);
  fs::remove_all(ros_only);
}

TEST(CalibrateRealData, FisheyeBeatsThePlainPinholeModelAndTheAuthor) {
  REQUIRE_SHARED();
  const msstereo::calib::StereoFit* pinhole = nullptr;
  const msstereo::calib::StereoFit* fisheye = nullptr;
  for (const auto& m : s.out.all_models) {
    if (m.model == DistortionModel::kPinhole) pinhole = &m;
    if (m.model == DistortionModel::kFisheye) fisheye = &m;
  }
  ASSERT_NE(pinhole, nullptr);
  ASSERT_NE(fisheye, nullptr);
  // The default (auto) chooses fisheye on these wide-angle lenses by its held-out error.
  EXPECT_EQ(s.out.fit.model, DistortionModel::kFisheye);
  // The rectified rows are what the matcher depends on.
  EXPECT_LT(fisheye->eval.epipolar_rms, pinhole->eval.epipolar_rms);
  EXPECT_EQ(fisheye->calib.D1.total(), 4u);
  EXPECT_EQ(pinhole->calib.D1.total(), 5u);

  ASSERT_TRUE(s.out.has_reference);
  EXPECT_NEAR(cv::norm(s.out.fit.calib.T), cv::norm(s.out.reference.T), 0.002);
  EXPECT_LT(s.out.fit.eval.epipolar_rms, s.out.reference_eval.epipolar_rms);
  EXPECT_LT(s.out.fit.eval.pair_rms, s.out.reference_eval.pair_rms);
}

TEST(CalibrateCli, ImageWithoutTargetIsListedAndSkipped) {
  if (!haveSet()) return;
  const fs::path dir = freshDir("no_target");
  const fs::path in = dir / "in", out = dir / "out";
  fs::create_directories(in);
  copyPairs(in, 5);
  // A textured image of the right size that holds no target.
  cv::Mat noise(1080, 960, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3);
  ASSERT_TRUE(cv::imwrite((in / "image_9_left.jpg").string(), noise));
  fs::copy_file(kImages / "image_9_right.jpg", in / "image_9_right.jpg");
  const CliResult r = runCli(calibrateArgs(in, out), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream report(out / "report.json");
  const nlohmann::json j = nlohmann::json::parse(report);
  ASSERT_EQ(j["rejected"].size(), 1u);
  EXPECT_EQ(j["rejected"][0]["left"].get<std::string>(), (in / "image_9_left.jpg").string());
  EXPECT_NE(j["rejected"][0]["reason"].get<std::string>().find("left"), std::string::npos);
  EXPECT_EQ(j["images"].size(), 5u);
  fs::remove_all(dir);
}

TEST(CalibrateCli, TooFewUsablePairsIsExitTwoWithTheRejectedListed) {
  if (!haveSet()) return;
  const fs::path dir = freshDir("too_few");
  const fs::path in = dir / "in", out = dir / "out";
  fs::create_directories(in);
  copyPairs(in, 2);
  cv::Mat blank(1080, 960, CV_8UC3, cv::Scalar(128, 128, 128));
  ASSERT_TRUE(cv::imwrite((in / "image_7_left.jpg").string(), blank));
  ASSERT_TRUE(cv::imwrite((in / "image_7_right.jpg").string(), blank));
  const CliResult r = runCli(calibrateArgs(in, out), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("usable pairs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((in / "image_7_left.jpg").string()), std::string::npos) << r.err;
  EXPECT_TRUE(emptyOrAbsent(out));
  fs::remove_all(dir);
}

TEST(CalibrateCli, MismatchedImageSizeIsExitTwoNamingTheFile) {
  if (!haveSet()) return;
  const fs::path dir = freshDir("sizes");
  const fs::path in = dir / "in", out = dir / "out";
  fs::create_directories(in);
  copyPairs(in, 4);
  cv::Mat small;
  cv::resize(cv::imread((kImages / "image_3_right.jpg").string()), small, cv::Size(480, 540));
  ASSERT_TRUE(cv::imwrite((in / "image_3_right.jpg").string(), small));
  fs::create_directories(out);  // an existing, empty --out must stay empty
  const CliResult r = runCli(calibrateArgs(in, out), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find((in / "image_3_right.jpg").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("480x540"), std::string::npos) << r.err;
  EXPECT_TRUE(emptyOrAbsent(out));
  fs::remove_all(dir);
}

TEST(CalibrateCli, UnreadableImageIsExitTwoNamingTheFile) {
  if (!haveSet()) return;
  const fs::path dir = freshDir("unreadable");
  const fs::path in = dir / "in", out = dir / "out";
  fs::create_directories(in);
  copyPairs(in, 5);
  std::ofstream(in / "image_2_left.jpg", std::ios::trunc) << "not a jpeg";
  const CliResult r = runCli(calibrateArgs(in, out), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find((in / "image_2_left.jpg").string()), std::string::npos) << r.err;
  EXPECT_TRUE(emptyOrAbsent(out));
  fs::remove_all(dir);
}

TEST(CalibrateCli, GlobsThatMatchNothingOrDifferInCountAreExitTwo) {
  if (!haveSet()) return;
  const fs::path dir = freshDir("globs");
  const fs::path in = dir / "in", out = dir / "out";
  fs::create_directories(in);
  copyPairs(in, 4);
  fs::remove(in / "image_3_right.jpg");
  CliResult r = runCli(calibrateArgs(in, out), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("matches 4 files but --right 3"), std::string::npos) << r.err;
  const std::string none =
      "calibrate --pattern acircles --rows 11 --cols 4 --spacing 0.014 "
      "--left '" +
      (in / "*.png").string() + "' --right '" + (in / "*_right.jpg").string() + "' --out '" +
      out.string() + "'";
  r = runCli(none, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("matches no file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((in / "*.png").string()), std::string::npos) << r.err;
  EXPECT_TRUE(emptyOrAbsent(out));
  fs::remove_all(dir);
}

TEST(CalibrateCli, ProcessAcceptsTheCalibrationFolder) {
  REQUIRE_SHARED();
  const fs::path dir = freshDir("process");
  const CliResult r =
      runCli("process --rgb '" + (kImages / "image_0_left.jpg").string() + "' --nir '" +
                 (kImages / "image_0_right.jpg").string() + "' --calib '" + s.dir.string() +
                 "' --out '" + (dir / "out").string() + "' --max-disparity 64 --quiet",
             dir);
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream report(dir / "out" / "report.json");
  ASSERT_TRUE(report.good());
  const nlohmann::json j = nlohmann::json::parse(report);
  EXPECT_NEAR(j["geometry"]["baseline_m"].get<double>(), cv::norm(s.out.fit.calib.T), 1e-6);
  fs::remove_all(dir);
}

TEST(CalibrateTargets, SpecsParseAndBadSpecsNameTheProblem) {
  const auto t = msstereo::calib::parseTargetSpec("acircles:4x11:0.02", "--target");
  EXPECT_EQ(t.grid, cv::Size(4, 11));
  EXPECT_DOUBLE_EQ(t.spacing_m, 0.02);
  const auto pts = msstereo::calib::targetObjectPoints(t);
  ASSERT_EQ(pts.size(), 44u);
  // Row 1 is offset by one spacing; circles within a row are two spacings apart.
  EXPECT_FLOAT_EQ(pts[1].x, 0.04f);
  EXPECT_FLOAT_EQ(pts[4].x, 0.02f);
  EXPECT_FLOAT_EQ(pts[4].y, 0.02f);
  const auto c = msstereo::calib::parseTargetSpec("chessboard:9x6:0.025", "--target");
  EXPECT_EQ(c.kind, msstereo::calib::TargetKind::kChessboard);
  EXPECT_FLOAT_EQ(msstereo::calib::targetObjectPoints(c)[10].x, 0.025f);
  for (const char* bad : {"acircles:4x11", "dots:4x11:0.02", "acircles:4by11:0.02",
                          "acircles:4x11:-1", "acircles:4x11:abc", "acircles:1x11:0.02"}) {
    try {
      msstereo::calib::parseTargetSpec(bad, "--target");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const msstereo::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(CalibrateRos, MissingEntryNamesTheFile) {
  const fs::path dir = freshDir("ros_bad");
  std::ofstream(dir / "left.yaml") << "image_width: 640\nimage_height: 480\n";
  std::ofstream(dir / "right.yaml") << "image_width: 640\nimage_height: 480\n";
  try {
    msstereo::loadRosCameraInfoPair((dir / "left.yaml").string(), (dir / "right.yaml").string());
    ADD_FAILURE() << "accepted";
  } catch (const msstereo::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((dir / "left.yaml").string()), std::string::npos) << m;
    EXPECT_NE(m.find("camera_matrix"), std::string::npos) << m;
  }
  EXPECT_THROW(msstereo::loadCalibrationPath(dir.string() + "/nothing", {640, 480}),
               msstereo::InputError);
  fs::remove(dir / "left.yaml");
  EXPECT_THROW(msstereo::loadCalibrationPath(dir.string(), {640, 480}), msstereo::InputError);
  fs::remove_all(dir);
}
