// Tests of the stereo calibration loader and the rectifier.
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"

namespace fs = std::filesystem;

namespace {

// One folder per test so that parallel ctest runs never share files.
class CalibrationFiles : public msstereo::test::TempDirTest {
 protected:
};

struct SyntheticCalib {
  cv::Mat M1 = (cv::Mat_<double>(3, 3) << 812.5, 0, 318.25, 0, 810.75, 242.125, 0, 0, 1);
  cv::Mat D1 = (cv::Mat_<double>(1, 5) << -0.125, 0.0625, 0.001, -0.002, 0.01);
  cv::Mat M2 = (cv::Mat_<double>(3, 3) << 805.0, 0, 322.5, 0, 806.0, 238.0, 0, 0, 1);
  cv::Mat D2 = (cv::Mat_<double>(1, 8) << -0.1, 0.05, 0.0005, 0.001, 0.0, 0.01, 0.002, 0.0);
  cv::Mat R;
  cv::Mat T = (cv::Mat_<double>(3, 1) << -0.0625, 0.00125, 0.0025);
  cv::Size size{640, 480};

  SyntheticCalib() { cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), R); }
};

// Writes `c`, letting `tweak` replace or drop entries: returning true from it for an entry name
// means "already written (or deliberately left out)".
void writeCalib(const std::string& file, const SyntheticCalib& c,
                const std::function<bool(cv::FileStorage&, const std::string&)>& tweak = {}) {
  cv::FileStorage out(file, cv::FileStorage::WRITE);
  ASSERT_TRUE(out.isOpened());
  const std::vector<std::pair<std::string, cv::Mat>> mats = {
      {"M1", c.M1}, {"D1", c.D1}, {"M2", c.M2}, {"D2", c.D2}, {"R", c.R}, {"T", c.T}};
  for (const auto& [name, m] : mats) {
    if (tweak && tweak(out, name)) continue;
    out << name << m;
  }
  if (!(tweak && tweak(out, "width"))) out << "width" << c.size.width;
  if (!(tweak && tweak(out, "height"))) out << "height" << c.size.height;
  if (tweak) tweak(out, "extra");
}

double maxDiff(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  return cv::norm(a, b, cv::NORM_INF);
}

// `r_tol` allows for a Rodrigues round trip; everything else must survive bit for bit.
void expectSame(const SyntheticCalib& c, const msstereo::StereoCalibration& got,
                double r_tol = 0.0) {
  EXPECT_EQ(maxDiff(got.M1, c.M1), 0.0);
  EXPECT_EQ(maxDiff(got.D1, c.D1), 0.0);
  EXPECT_EQ(maxDiff(got.M2, c.M2), 0.0);
  EXPECT_EQ(maxDiff(got.D2, c.D2), 0.0);
  EXPECT_LE(maxDiff(got.R, c.R), r_tol);
  EXPECT_EQ(maxDiff(got.T, c.T), 0.0);
  EXPECT_EQ(got.image_size, c.size);
  EXPECT_EQ(got.M1.type(), CV_64F);
  EXPECT_EQ(got.T.type(), CV_64F);
}

// Expects an InputError whose message contains every one of `parts`.
template <typename F>
void expectInputError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const msstereo::InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) {
      EXPECT_NE(msg.find(p), std::string::npos)
          << "message \"" << msg << "\" lacks \"" << p << "\"";
    }
  }
}

}  // namespace

TEST_F(CalibrationFiles, RoundTripsSyntheticFileExactly) {
  SyntheticCalib c;
  writeCalib(path("c.yml"), c);
  expectSame(c, msstereo::loadStereoCalibration(path("c.yml")));
}

TEST_F(CalibrationFiles, AcceptsAlternativeSizeKeysAndShapes) {
  SyntheticCalib c;
  cv::Mat rvec;
  cv::Rodrigues(c.R, rvec);
  // image_width/image_height, Rodrigues R, 1x3 T and a 5x1 D.
  writeCalib(path("a.yml"), c, [&](cv::FileStorage& out, const std::string& name) {
    if (name == "R") return out << "R" << rvec, true;
    if (name == "T") return out << "T" << cv::Mat(c.T.t()), true;
    if (name == "D1") return out << "D1" << cv::Mat(c.D1.t()), true;
    if (name == "width") return out << "image_width" << c.size.width, true;
    if (name == "height") return out << "image_height" << c.size.height, true;
    return false;
  });
  expectSame(c, msstereo::loadStereoCalibration(path("a.yml")), 1e-13);

  // imageSize as a sequence (how cv::FileStorage writes a cv::Size) ...
  auto withImageSize = [&](const std::function<void(cv::FileStorage&)>& write_size) {
    return [write_size](cv::FileStorage& out, const std::string& name) {
      if (name == "width") return write_size(out), true;
      return name == "height";
    };
  };
  writeCalib(path("b.yml"), c,
             withImageSize([&](cv::FileStorage& out) { out << "imageSize" << c.size; }));
  expectSame(c, msstereo::loadStereoCalibration(path("b.yml")));
  // ... and as a matrix.
  writeCalib(path("m.yml"), c, withImageSize([&](cv::FileStorage& out) {
               out << "imageSize" << (cv::Mat_<int>(1, 2) << c.size.width, c.size.height);
             }));
  expectSame(c, msstereo::loadStereoCalibration(path("m.yml")));
}

TEST_F(CalibrationFiles, ConvertsMillimetres) {
  SyntheticCalib c;
  const cv::Mat t_mm = c.T * 1000.0;
  // Explicit units: no guess, no notice.
  writeCalib(path("units.yml"), c, [&](cv::FileStorage& out, const std::string& name) {
    if (name == "T")
      return out << "T" << t_mm << "T_units"
                 << "mm",
             true;
    return false;
  });
  ::testing::internal::CaptureStderr();
  msstereo::StereoCalibration got = msstereo::loadStereoCalibration(path("units.yml"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_LT(maxDiff(got.T, c.T), 1e-15);

  // |T| > 5 without units: millimetres assumed, with one notice line.
  writeCalib(path("guess.yml"), c, [&](cv::FileStorage& out, const std::string& name) {
    if (name == "T") return out << "T" << t_mm, true;
    return false;
  });
  ::testing::internal::CaptureStderr();
  got = msstereo::loadStereoCalibration(path("guess.yml"));
  const std::string notice = ::testing::internal::GetCapturedStderr();
  EXPECT_LT(maxDiff(got.T, c.T), 1e-15);
  EXPECT_NE(notice.find("millimetres"), std::string::npos) << notice;
  EXPECT_EQ(std::count(notice.begin(), notice.end(), '\n'), 1) << notice;

  // T_units "m" keeps a large T as it is.
  writeCalib(path("metres.yml"), c, [&](cv::FileStorage& out, const std::string& name) {
    if (name == "T")
      return out << "T" << t_mm << "T_units"
                 << "m",
             true;
    return false;
  });
  EXPECT_LT(maxDiff(msstereo::loadStereoCalibration(path("metres.yml")).T, t_mm), 1e-12);
}

TEST_F(CalibrationFiles, FallbackSizeOnlyWhenFileHasNone) {
  SyntheticCalib c;
  writeCalib(path("nosize.yml"), c, [](cv::FileStorage&, const std::string& name) {
    return name == "width" || name == "height";
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("nosize.yml")); },
                   {path("nosize.yml"), "'width'", "image size"});
  EXPECT_EQ(msstereo::loadStereoCalibration(path("nosize.yml"), cv::Size(960, 1080)).image_size,
            cv::Size(960, 1080));
  expectInputError([&] { msstereo::loadStereoCalibration(path("nosize.yml"), cv::Size(0, 1080)); },
                   {path("nosize.yml"), "fallback"});

  writeCalib(path("size.yml"), c);
  EXPECT_EQ(msstereo::loadStereoCalibration(path("size.yml"), cv::Size(960, 1080)).image_size,
            c.size);
}

TEST_F(CalibrationFiles, MissingOrUnparseableFile) {
  expectInputError([&] { msstereo::loadStereoCalibration(path("absent.yml")); },
                   {path("absent.yml"), "does not exist"});

  { std::ofstream(path("empty.yml")); }
  expectInputError([&] { msstereo::loadStereoCalibration(path("empty.yml")); },
                   {path("empty.yml")});

  { std::ofstream(path("bad.yml")) << "%YAML:1.0\nM1: !!opencv-matrix\n  rows: [3\n  data: {{\n"; }
  expectInputError([&] { msstereo::loadStereoCalibration(path("bad.yml")); },
                   {path("bad.yml"), "parseable"});

  fs::create_directories(path("folder.yml"));
  expectInputError([&] { msstereo::loadStereoCalibration(path("folder.yml")); },
                   {path("folder.yml")});
}

TEST_F(CalibrationFiles, EachMissingEntryIsNamed) {
  SyntheticCalib c;
  for (const std::string entry : {"M1", "D1", "M2", "D2", "R", "T", "height"}) {
    const std::string file = path("missing_" + entry + ".yml");
    writeCalib(file, c, [&](cv::FileStorage&, const std::string& name) { return name == entry; });
    expectInputError([&] { msstereo::loadStereoCalibration(file); },
                     {file, "'" + entry + "'", "missing"});
  }
}

TEST_F(CalibrationFiles, WrongShapesAreNamed) {
  SyntheticCalib c;
  const std::vector<std::pair<std::string, cv::Mat>> bad = {
      {"M1", cv::Mat::eye(3, 4, CV_64F)},   {"M2", cv::Mat::eye(2, 2, CV_64F)},
      {"D1", cv::Mat::zeros(1, 6, CV_64F)}, {"D2", cv::Mat::zeros(2, 4, CV_64F)},
      {"R", cv::Mat::eye(2, 2, CV_64F)},    {"R", cv::Mat::zeros(1, 4, CV_64F)},
      {"T", cv::Mat::zeros(4, 1, CV_64F)},  {"T", cv::Mat::zeros(3, 3, CV_64F)},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    const auto& [entry, m] = bad[i];
    const std::string file = path("shape_" + std::to_string(i) + ".yml");
    writeCalib(file, c, [&](cv::FileStorage& out, const std::string& name) {
      if (name != entry) return false;
      out << name << m;
      return true;
    });
    expectInputError([&] { msstereo::loadStereoCalibration(file); }, {file, "'" + entry + "'"});
  }
  // Not a matrix at all, and a 3x3 that is not a rotation.
  writeCalib(path("string.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "M1")
      return out << "M1"
                 << "identity",
             true;
    return false;
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("string.yml")); },
                   {path("string.yml"), "'M1'"});
  writeCalib(path("notrot.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "R") return out << "R" << cv::Mat(cv::Mat::eye(3, 3, CV_64F) * 2.0), true;
    return false;
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("notrot.yml")); },
                   {path("notrot.yml"), "'R'", "rotation"});
}

TEST_F(CalibrationFiles, NonFiniteValuesAreNamed) {
  SyntheticCalib c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const std::string entry : {"M1", "D2", "R", "T"}) {
    for (const double v : {nan, inf}) {
      const std::string file =
          path("nonfinite_" + entry + (std::isnan(v) ? "_nan" : "_inf") + ".yml");
      writeCalib(file, c, [&](cv::FileStorage& out, const std::string& name) {
        if (name != entry) return false;
        cv::Mat m = entry == "M1"   ? c.M1.clone()
                    : entry == "D2" ? c.D2.clone()
                    : entry == "R"  ? c.R.clone()
                                    : c.T.clone();
        m.at<double>(0) = v;
        out << name << m;
        return true;
      });
      expectInputError([&] { msstereo::loadStereoCalibration(file); },
                       {file, "'" + entry + "'", "non-finite"});
    }
  }
}

TEST_F(CalibrationFiles, BadImageSizeAndUnitsAreNamed) {
  SyntheticCalib c;
  for (const auto& [entry, value] :
       std::vector<std::pair<std::string, int>>{{"width", 0}, {"height", -5}}) {
    const std::string file = path("size_" + entry + ".yml");
    writeCalib(file, c, [&, e = entry, v = value](cv::FileStorage& out, const std::string& name) {
      if (name != e) return false;
      out << name << v;
      return true;
    });
    expectInputError([&] { msstereo::loadStereoCalibration(file); }, {file, "'" + entry + "'"});
  }
  writeCalib(path("imagesize.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "width") return out << "imageSize" << cv::Size(640, 0), true;
    return name == "height";
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("imagesize.yml")); },
                   {path("imagesize.yml"), "'imageSize'"});
  writeCalib(path("units.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "extra")
      out << "T_units"
          << "inches";
    return false;
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("units.yml")); },
                   {path("units.yml"), "'T_units'"});
}

TEST_F(CalibrationFiles, SplitFilesNameTheirOwnFile) {
  SyntheticCalib c;
  {
    cv::FileStorage in(path("intrinsics.yml"), cv::FileStorage::WRITE);
    in << "image_width" << c.size.width << "image_height" << c.size.height;
    in << "M1" << c.M1 << "D1" << c.D1 << "M2" << c.M2 << "D2" << c.D2;
    cv::FileStorage ex(path("extrinsics.yml"), cv::FileStorage::WRITE);
    ex << "R" << c.R << "T" << cv::Mat(c.T * 1000.0) << "T_units"
       << "mm";
  }
  msstereo::StereoCalibration got =
      msstereo::loadStereoCalibrationFiles(path("intrinsics.yml"), path("extrinsics.yml"));
  EXPECT_EQ(maxDiff(got.M2, c.M2), 0.0);
  EXPECT_LT(maxDiff(got.T, c.T), 1e-15);
  EXPECT_EQ(got.image_size, c.size);
  // A bad entry names the file it is in, a missing one names both.
  {
    cv::FileStorage ex(path("extrinsics.yml"), cv::FileStorage::WRITE);
    ex << "R" << cv::Mat::eye(2, 2, CV_64F);
  }
  expectInputError(
      [&] { msstereo::loadStereoCalibrationFiles(path("intrinsics.yml"), path("extrinsics.yml")); },
      {path("extrinsics.yml"), "'R'"});
  {
    cv::FileStorage ex(path("extrinsics.yml"), cv::FileStorage::WRITE);
    ex << "R" << c.R;
  }
  expectInputError(
      [&] { msstereo::loadStereoCalibrationFiles(path("intrinsics.yml"), path("extrinsics.yml")); },
      {path("intrinsics.yml"), path("extrinsics.yml"), "'T'", "missing"});
}

namespace {
const std::string kAcircles = std::string(MSSTEREO_DATA_DIR) + "/calibration/acircles-stereo";
}

TEST(CalibrationRealData, AcirclesLoadsWithBaselineAbout52mm) {
  const std::string params = kAcircles + "/save_param";
  if (!fs::is_directory(params)) GTEST_SKIP() << "real calibration folder absent: " << params;

  // In this data set calib_para.yml is an empty file; the parameters are in the
  // intrinsics/extrinsics pair. If calib_para.yml ever holds them, it must load as well.
  const std::string combined = params + "/calib_para.yml";
  msstereo::StereoCalibration calib;
  if (fs::exists(combined) && fs::file_size(combined) == 0) {
    expectInputError([&] { msstereo::loadStereoCalibration(combined, cv::Size(960, 1080)); },
                     {combined});
    ::testing::internal::CaptureStderr();
    calib = msstereo::loadStereoCalibrationFiles(params + "/intrinsics.yml",
                                                 params + "/extrinsics.yml", cv::Size(960, 1080));
    const std::string notice = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(notice.find("millimetres"), std::string::npos) << notice;
    // Its D1/D2 are cv::fisheye coefficients (p1 = 1.56 would be absurd for a pinhole lens).
    EXPECT_NE(notice.find("fisheye"), std::string::npos) << notice;
    EXPECT_TRUE(calib.fisheye);
  } else {
    calib = msstereo::loadStereoCalibration(combined, cv::Size(960, 1080));
  }
  EXPECT_EQ(calib.image_size, cv::Size(960, 1080));
  EXPECT_NEAR(cv::norm(calib.T), 0.052, 0.001);

  const msstereo::Rectifier rect = msstereo::Rectifier::create(calib, true);
  EXPECT_NEAR(rect.geometry.baseline_m, 0.052, 0.001);
  // The data set's own rectification (P1 in extrinsics.yml) is reproduced.
  cv::FileStorage ex(params + "/extrinsics.yml", cv::FileStorage::READ);
  cv::Mat p1;
  ex["P1"] >> p1;
  if (calib.fisheye && !p1.empty()) {
    EXPECT_NEAR(rect.geometry.focal_px, p1.at<double>(0, 0), 1e-6);
    EXPECT_NEAR(rect.geometry.cx, p1.at<double>(0, 2), 1e-6);
    EXPECT_NEAR(rect.geometry.cy, p1.at<double>(1, 2), 1e-6);
  }
  EXPECT_GT(rect.geometry.focal_px, 500.0);
  EXPECT_LT(rect.geometry.focal_px, 2000.0);
  EXPECT_EQ(rect.map1x.size(), cv::Size(960, 1080));
  EXPECT_EQ(rect.map2y.type(), CV_32FC1);

  const cv::Mat left = cv::imread(kAcircles + "/save_image/image_0_left.jpg");
  const cv::Mat right = cv::imread(kAcircles + "/save_image/image_0_right.jpg");
  if (!left.empty() && !right.empty()) {
    cv::Mat l, r;
    rect.rectify(left, right, l, r);
    EXPECT_EQ(l.size(), left.size());
    EXPECT_EQ(r.type(), right.type());
  }
}

TEST(CalibrationRectifier, IdealPairGivesIdentityMaps) {
  msstereo::StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 500, 0, 319.5, 0, 500, 239.5, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -0.05, 0, 0);
  c.image_size = cv::Size(640, 480);

  const msstereo::Rectifier r = msstereo::Rectifier::create(c, false);
  EXPECT_NEAR(r.geometry.baseline_m, 0.05, 1e-12);
  EXPECT_NEAR(r.geometry.focal_px, 500.0, 1e-6);
  EXPECT_NEAR(r.geometry.cx, 319.5, 1e-6);
  EXPECT_NEAR(r.geometry.cy, 239.5, 1e-6);
  EXPECT_FALSE(r.geometry.rgb_is_left);
  ASSERT_EQ(r.map1x.type(), CV_32FC1);
  cv::Mat xs(c.image_size, CV_32F), ys(c.image_size, CV_32F);
  for (int y = 0; y < xs.rows; ++y) {
    for (int x = 0; x < xs.cols; ++x) {
      xs.at<float>(y, x) = static_cast<float>(x);
      ys.at<float>(y, x) = static_cast<float>(y);
    }
  }
  EXPECT_LT(cv::norm(r.map1x, xs, cv::NORM_INF), 1e-3);
  EXPECT_LT(cv::norm(r.map1y, ys, cv::NORM_INF), 1e-3);
  EXPECT_LT(cv::norm(r.map2x, xs, cv::NORM_INF), 1e-3);
  EXPECT_LT(cv::norm(r.map2y, ys, cv::NORM_INF), 1e-3);

  // Identity maps reproduce the images; the outputs may alias the inputs.
  cv::Mat left(c.image_size, CV_8UC3), right(c.image_size, CV_8UC1);
  cv::randu(left, 0, 256);
  cv::randu(right, 0, 256);
  cv::Mat l = left.clone(), rr = right.clone();
  r.rectify(l, rr, l, rr);
  EXPECT_EQ(cv::norm(l, left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(rr, right, cv::NORM_INF), 0.0);
  cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));
  expectInputError([&] { r.rectify(small, right, l, rr); }, {"left", "100x100"});
}

namespace {
// Bilinear sample of a CV_32FC1 map at a sub-pixel position.
double sampleMap(const cv::Mat& map, cv::Point2d p) {
  const int x0 = static_cast<int>(std::floor(p.x)), y0 = static_cast<int>(std::floor(p.y));
  const double fx = p.x - x0, fy = p.y - y0;
  auto at = [&](int y, int x) { return static_cast<double>(map.at<float>(y, x)); };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
         fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
}
}  // namespace

TEST(CalibrationRectifier, ProjectedPointLandsOnTheSameRectifiedRow) {
  SyntheticCalib c;
  msstereo::StereoCalibration calib;
  calib.M1 = c.M1;
  calib.D1 = c.D1;
  calib.M2 = c.M2;
  calib.D2 = c.D2;
  calib.R = c.R;
  calib.T = c.T;
  calib.image_size = c.size;
  const msstereo::Rectifier r = msstereo::Rectifier::create(calib, true);
  EXPECT_NEAR(r.geometry.baseline_m, cv::norm(c.T), 2e-3);

  std::vector<cv::Point3d> world;
  for (double z : {0.8, 1.5, 3.0, 10.0}) {
    for (double x : {-0.25, 0.0, 0.2}) {
      for (double y : {-0.15, 0.05, 0.18}) world.emplace_back(x * z, y * z, z);
    }
  }
  cv::Mat rvec;
  cv::Rodrigues(c.R, rvec);
  std::vector<cv::Point2d> p1, p2, q1, q2;
  cv::projectPoints(world, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.M1, c.D1, p1);
  cv::projectPoints(world, rvec, c.T, c.M2, c.D2, p2);
  const cv::TermCriteria tight(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14);
  cv::undistortPoints(p1, q1, c.M1, c.D1, r.R1, r.P1, tight);
  cv::undistortPoints(p2, q2, c.M2, c.D2, r.R2, r.P2, tight);

  const cv::Matx33d R1(r.R1);
  for (size_t i = 0; i < world.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "point " << world[i]);
    EXPECT_NEAR(q1[i].y, q2[i].y, 0.01);
    // Rectified disparity is focal * baseline / depth in the rotated (rectified) left frame.
    const cv::Vec3d rotated = R1 * cv::Vec3d(world[i].x, world[i].y, world[i].z);
    EXPECT_NEAR(q1[i].x - q2[i].x, r.geometry.focal_px * r.geometry.baseline_m / rotated[2], 0.01);
    // The maps send a rectified pixel back to where the camera saw it.
    if (q1[i].inside(cv::Rect2d(1, 1, c.size.width - 3, c.size.height - 3))) {
      EXPECT_NEAR(sampleMap(r.map1x, q1[i]), p1[i].x, 0.02);
      EXPECT_NEAR(sampleMap(r.map1y, q1[i]), p1[i].y, 0.02);
    }
    if (q2[i].inside(cv::Rect2d(1, 1, c.size.width - 3, c.size.height - 3))) {
      EXPECT_NEAR(sampleMap(r.map2x, q2[i]), p2[i].x, 0.02);
      EXPECT_NEAR(sampleMap(r.map2y, q2[i]), p2[i].y, 0.02);
    }
  }
}

TEST(CalibrationRectifier, RejectsIncompleteCalibration) {
  msstereo::StereoCalibration c;
  expectInputError([&] { msstereo::Rectifier::create(c, true); }, {"M1"});
}

TEST_F(CalibrationFiles, DistortionModelEntry) {
  SyntheticCalib c;
  writeCalib(path("bad.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "extra")
      out << "distortion_model"
          << "fisheye";
    return false;
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("bad.yml")); },
                   {path("bad.yml"), "'D1'", "fisheye"});
  writeCalib(path("odd.yml"), c, [](cv::FileStorage& out, const std::string& name) {
    if (name == "extra")
      out << "distortion_model"
          << "rational";
    return false;
  });
  expectInputError([&] { msstereo::loadStereoCalibration(path("odd.yml")); },
                   {path("odd.yml"), "'distortion_model'"});
  // Small 4-element pinhole distortion stays pinhole, without a notice.
  const cv::Mat d4 = (cv::Mat_<double>(1, 4) << -0.1, 0.02, 0.001, -0.0005);
  writeCalib(path("pinhole4.yml"), c, [&](cv::FileStorage& out, const std::string& name) {
    if (name == "D1" || name == "D2") return out << name << d4, true;
    return false;
  });
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(msstereo::loadStereoCalibration(path("pinhole4.yml")).fisheye);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(CalibrationRectifier, FisheyePointLandsOnTheSameRectifiedRow) {
  SyntheticCalib c;
  msstereo::StereoCalibration calib;
  calib.M1 = (cv::Mat_<double>(3, 3) << 420, 0, 322, 0, 421, 238, 0, 0, 1);
  calib.M2 = (cv::Mat_<double>(3, 3) << 418, 0, 317, 0, 419, 243, 0, 0, 1);
  calib.D1 = (cv::Mat_<double>(1, 4) << 0.02, -0.01, 0.005, -0.001);
  calib.D2 = (cv::Mat_<double>(1, 4) << 0.015, -0.008, 0.003, 0.0);
  calib.R = c.R;
  calib.T = c.T;
  calib.image_size = c.size;
  calib.fisheye = true;
  const msstereo::Rectifier r = msstereo::Rectifier::create(calib, true);
  EXPECT_NEAR(r.geometry.baseline_m, cv::norm(c.T), 2e-3);

  std::vector<cv::Point3d> world;
  for (double z : {1.0, 4.0}) {
    for (double x : {-0.3, 0.0, 0.25}) {
      for (double y : {-0.2, 0.1}) world.emplace_back(x * z, y * z, z);
    }
  }
  cv::Mat rvec;
  cv::Rodrigues(c.R, rvec);
  std::vector<cv::Point2d> p1, p2, q1, q2;
  cv::fisheye::projectPoints(world, p1, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), calib.M1, calib.D1);
  cv::fisheye::projectPoints(world, p2, rvec, c.T, calib.M2, calib.D2);
  cv::fisheye::undistortPoints(p1, q1, calib.M1, calib.D1, r.R1, r.P1);
  cv::fisheye::undistortPoints(p2, q2, calib.M2, calib.D2, r.R2, r.P2);
  for (size_t i = 0; i < world.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "point " << world[i]);
    EXPECT_NEAR(q1[i].y, q2[i].y, 0.01);
    if (q1[i].inside(cv::Rect2d(1, 1, c.size.width - 3, c.size.height - 3))) {
      EXPECT_NEAR(sampleMap(r.map1x, q1[i]), p1[i].x, 0.02);
      EXPECT_NEAR(sampleMap(r.map1y, q1[i]), p1[i].y, 0.02);
    }
  }
}
