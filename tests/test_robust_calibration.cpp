// Robustness of calibrations (issue 12, items 1, 4, 9): values no rig has are refused when the
// file is loaded, naming the file and the entry, instead of giving 99 % bad pixels, clouds within
// 1e-13 m, or an error after the whole pipeline; a calibration whose rectified view is mostly
// black is refused by process.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "msstereo/calibration.hpp"
#include "test_robust_support.hpp"

namespace {

struct Rig {
  cv::Mat M1 = (cv::Mat_<double>(3, 3) << 100, 0, 47.5, 0, 100, 31.5, 0, 0, 1);
  cv::Mat M2 = M1.clone();
  cv::Mat D1 = cv::Mat::zeros(1, 5, CV_64F), D2 = cv::Mat::zeros(1, 5, CV_64F);
  cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat T = (cv::Mat_<double>(3, 1) << -0.1, 0, 0);
  std::string model = "pinhole";
};

class RobustCalibration : public msstereo::test::RobustTest {
 protected:
  void write(const std::string& name, const Rig& rig) const {
    cv::FileStorage fs(path(name), cv::FileStorage::WRITE);
    fs << "image_width" << 96 << "image_height" << 64 << "distortion_model" << rig.model;
    fs << "M1" << rig.M1 << "D1" << rig.D1 << "M2" << rig.M2 << "D2" << rig.D2 << "R" << rig.R
       << "T" << rig.T << "T_units"
       << "m";
  }
  // The load error of a rig changed by `change` ("" when it loads).
  std::string loadError(const std::function<void(Rig&)>& change) const {
    Rig rig;
    change(rig);
    write("c.yaml", rig);
    try {
      msstereo::loadStereoCalibration(path("c.yaml"));
      return "";
    } catch (const msstereo::InputError& e) {
      return e.what();
    }
  }
};

cv::Mat rotationZ(double degrees) {
  const double a = degrees * CV_PI / 180;
  return (cv::Mat_<double>(3, 3) << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0,
          1);
}

// Cameras with an 18-degree field of view, turned 40 degrees apart about the vertical axis: a
// plausible rotation, but the common rectified view shows little of either image.
Rig turnedRig() {
  Rig rig;
  rig.M1.at<double>(0, 0) = rig.M1.at<double>(1, 1) = 300;
  rig.M2 = rig.M1.clone();
  const double a = 40 * CV_PI / 180;
  rig.R = (cv::Mat_<double>(3, 3) << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0,
           std::cos(a));
  return rig;
}

// Items 4 and 9.
TEST_F(RobustCalibration, ImplausibleEntriesAreRefusedAtLoadNamingTheEntry) {
  ASSERT_EQ(loadError([](Rig&) {}), "");
  const std::vector<std::pair<std::function<void(Rig&)>, std::string>> cases = {
      {[](Rig& r) { r.R = rotationZ(90); }, "'R'"},
      {[](Rig& r) { r.M1.at<double>(0, 2) = 1e9; }, "'M1'"},
      {[](Rig& r) { r.M2.at<double>(1, 2) = -3; }, "'M2'"},
      {[](Rig& r) { r.M1.at<double>(0, 0) = r.M1.at<double>(1, 1) = 1e300; }, "'M1'"},
      {[](Rig& r) { r.M2.at<double>(0, 0) = 1; }, "'M2'"},
      {[](Rig& r) { r.D1.at<double>(0) = 1e10; }, "'D1'"},
      {[](Rig& r) { r.T = (cv::Mat_<double>(3, 1) << -1e-16, 0, 0); }, "'T'"},
      {[](Rig& r) { r.T = (cv::Mat_<double>(3, 1) << -0.0005, 0, 0); }, "'T'"},
  };
  for (const auto& [change, entry] : cases) {
    const std::string e = loadError(change);
    EXPECT_NE(e.find(path("c.yaml")), std::string::npos) << e;
    EXPECT_NE(e.find(entry), std::string::npos) << entry << ": " << e;
  }
  // Just inside the limits: a 40-degree turn and a 2 mm baseline still load.
  EXPECT_EQ(loadError([](Rig& r) { r.R = rotationZ(40); }), "");
  EXPECT_EQ(loadError([](Rig& r) { r.T = (cv::Mat_<double>(3, 1) << -0.002, 0, 0); }), "");
}

// Found by fuzz_calibration: a matrix header asking for millions of entries made OpenCV allocate
// and clear them before it found the data short (a timeout of the harness).
TEST_F(RobustCalibration, HugeMatrixHeaderIsRefusedBeforeAllocation) {
  writeText("huge.yaml",
            "%YAML:1.0\nimage_width: 96\nimage_height: 64\nM1: !!opencv-matrix\n  rows: 3\n"
            "  cols: 3\n  dt: d\n  data: [100, 0, 47.5, 0, 100, 31.5, 0, 0, 1]\n"
            "D1: !!opencv-matrix\n  rows: 100000\n  cols: 100000\n  dt: d\n  data: [0, 0]\n");
  try {
    msstereo::loadStereoCalibration(path("huge.yaml"));
    FAIL() << "loaded";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'D1'"), std::string::npos) << e.what();
  }
}

// Found by fuzz_calibration: binary bytes in a calibration made OpenCV's parser end the process
// (std::terminate inside the library); only text reaches it now.
TEST_F(RobustCalibration, BinaryBytesAreRefusedBeforeOpenCvParsesThem) {
  writeText("bin.yaml", std::string("%YAML:1.0\nM1: \xff\xff\x0e\n") + std::string(8, '\0'));
  try {
    msstereo::loadStereoCalibration(path("bin.yaml"));
    FAIL() << "loaded";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a text file"), std::string::npos) << e.what();
  }
}

// Found by the CI fuzz run: a line whose key is empty (":cols 1") made OpenCV's parser end the
// process from inside FileStorage::open.
TEST_F(RobustCalibration, EmptyKeyIsRefusedBeforeOpenCvParsesIt) {
  writeText("key.yaml",
            "%YAML:1.0\nT: !!opencv-matrix\n   rows: 3\n   :clso 1\n   dt: d\n"
            "   data: [ -0.048, 0., 0. ]\n");
  try {
    msstereo::loadStereoCalibration(path("key.yaml"));
    FAIL() << "loaded";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 4: a key is empty"), std::string::npos) << e.what();
  }
}

// Found by the CI fuzz run: a document that ends before the file does (here the map starts on the
// '---' line itself, in column 4) sent OpenCV's document loop into an endless loop
// at the next line that starts with a '-'. Each such layout is refused, naming the line, and the
// layouts OpenCV writes and reads safely still load.
TEST_F(RobustCalibration, YamlLayoutsThatHangOpenCvAreRefused) {
  const std::string entries =
      "image_width: 96\nimage_height: 64\nM1: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [100, 0, 47.5, 0, 100, 31.5, 0, 0, 1]\n";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"%YAML:1.0\n---hYAML:1.0\n- --\n# msst\n%", "line 2: only one '---' line"},
      {"%YAML:1.0\n--- x: 1\n- --\n", "line 2: only one '---' line"},
      {"%YAML:1.0\n  a: 1\n- --\n", "line 2: the first entry is indented"},
      {"%YAML:1.0\n---\n---\n" + entries, "line 3: only one '---' line"},
      {"%YAML:1.0\n{a: 1}\n-- x\n", "line 2: the top level is not a block"},
      {"%YAML:1.0\n" + entries + "...\n- -\n", "line 9: a document marker"},
      {"%YAML:1.0\n" + entries + "---\n- -\n", "line 9: a document marker"},
  };
  for (const auto& [text, message] : refused) {
    writeText("layout.yaml", text);
    try {
      msstereo::loadStereoCalibration(path("layout.yaml"));
      ADD_FAILURE() << "loaded: " << text;
    } catch (const msstereo::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path("layout.yaml")), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  // What still reaches OpenCV: its own layout, a marker with a comment, JSON.
  // Each of these fails on the missing entries after parsing, not on the layout.
  for (const std::string& text :
       {"%YAML:1.0\n---\n" + entries, "%YAML:1.0\n--- # rig 2\n\n# c\n" + entries,
        std::string("{\n  \"image_width\": 96\n}\n")}) {
    writeText("layout.yaml", text);
    try {
      msstereo::loadStereoCalibration(path("layout.yaml"));
      ADD_FAILURE() << "loaded without D1 .. T: " << text;
    } catch (const msstereo::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is missing"), std::string::npos) << e.what();
    }
  }
}

// Found by fuzz_calibration: an entry holding an empty list made reshape throw from OpenCV.
TEST_F(RobustCalibration, EmptyListIsRefusedNamingTheEntry) {
  writeText("list.yaml", "%YAML:1.0\nimage_width: 96\nimage_height: 64\nM1: []\n");
  try {
    msstereo::loadStereoCalibration(path("list.yaml"));
    FAIL() << "loaded";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("entry 'M1' is an empty sequence"), std::string::npos)
        << e.what();
  }
}

// Item 9 through the CLI: exit 2 before the pipeline, nothing written.
TEST_F(RobustCalibration, ProcessRefusesImplausibleCalibration) {
  writePair();
  Rig rig;
  rig.R = rotationZ(90);
  write("rot.yaml", rig);
  const auto r =
      run({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", path("out"),
           "--calib", path("rot.yaml"), "--max-disparity", "16", "--quiet"});
  expectError(r, {path("rot.yaml"), "'R'"});
  EXPECT_FALSE(std::filesystem::exists(path("out")));
}

// Item 1: a calibration whose rectified views are mostly outside the camera image.
TEST_F(RobustCalibration, ValidShareOfRectifiedViewIsMeasured) {
  Rig good;
  write("good.yaml", good);
  const msstereo::Rectifier ok =
      msstereo::Rectifier::create(msstereo::loadStereoCalibration(path("good.yaml")), true);
  EXPECT_GT(ok.valid_share_left, 0.95);
  EXPECT_GT(ok.valid_share_right, 0.95);
  write("turned.yaml", turnedRig());
  const msstereo::Rectifier bad =
      msstereo::Rectifier::create(msstereo::loadStereoCalibration(path("turned.yaml")), true);
  EXPECT_LT(std::min(bad.valid_share_left, bad.valid_share_right),
            msstereo::kMinRectifiedValidShare);
}

// Item 1: process --calib on such a calibration ran to the end and gave no depth with exit 0.
TEST_F(RobustCalibration, ProcessRefusesMostlyEmptyRectifiedView) {
  writePair();
  write("turned.yaml", turnedRig());
  const auto r =
      run({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", path("out"),
           "--calib", path("turned.yaml"), "--max-disparity", "16", "--quiet"});
  expectError(r, {path("turned.yaml"), "rectified", "view"});
  EXPECT_FALSE(std::filesystem::exists(path("out")));
}

// Item 9 for the other calibration format process --calib reads, the ROS camera_info pair that
// calibrate writes (and the ROS node receives): the same rules, naming the file and the field.
TEST_F(RobustCalibration, CameraInfoPairRefusesImplausibleEntriesNamingFileAndField) {
  const auto camera = [](const std::string& file) {
    msstereo::CameraInfoCamera c;
    c.size = cv::Size(96, 64);
    c.K = (cv::Mat_<double>(3, 3) << 100, 0, 47.5, 0, 100, 31.5, 0, 0, 1);
    c.D = cv::Mat::zeros(1, 5, CV_64F);
    c.R = cv::Mat::eye(3, 3, CV_64F);
    c.P = (cv::Mat_<double>(3, 4) << 100, 0, 47.5, 0, 0, 100, 31.5, 0, 0, 0, 1, 0);
    c.distortion_model = "plumb_bob";
    c.source = "camera_info file '" + file + "'";
    c.k_name = "entry 'camera_matrix'";
    c.d_name = "entry 'distortion_coefficients'";
    c.r_name = "entry 'rectification_matrix'";
    c.p_name = "entry 'projection_matrix'";
    return c;
  };
  const auto error = [&](const std::function<void(msstereo::CameraInfoCamera&,
                                                  msstereo::CameraInfoCamera&)>& change) {
    msstereo::CameraInfoCamera l = camera("left.yaml"), r = camera("right.yaml");
    r.P.at<double>(0, 3) = -100 * 0.1;  // 10 cm baseline
    change(l, r);
    try {
      msstereo::calibrationFromCameraInfoPair(l, r);
      return std::string();
    } catch (const msstereo::InputError& e) {
      return std::string(e.what());
    }
  };
  using Cam = msstereo::CameraInfoCamera;
  ASSERT_EQ(error([](Cam&, Cam&) {}), "");
  const std::vector<std::tuple<std::function<void(Cam&, Cam&)>, std::string, std::string>> cases = {
      {[](Cam& l, Cam&) { l.K.at<double>(0, 0) = l.K.at<double>(1, 1) = 1e300; }, "left.yaml",
       "camera_matrix"},
      {[](Cam&, Cam& r) { r.K.at<double>(0, 2) = 1e9; }, "right.yaml", "camera_matrix"},
      {[](Cam& l, Cam&) { l.D.at<double>(0) = 1e10; }, "left.yaml", "distortion_coefficients"},
      {[](Cam&, Cam& r) { r.R = rotationZ(90); }, "right.yaml", "rectification_matrix"},
      {[](Cam&, Cam& r) { r.P.at<double>(0, 3) = -100 * 1e-16; }, "right.yaml",
       "projection_matrix"}};
  for (const auto& [change, file, field] : cases) {
    const std::string e = error(change);
    EXPECT_NE(e.find("'" + file + "'"), std::string::npos) << field << ": " << e;
    EXPECT_NE(e.find("entry '" + field + "'"), std::string::npos) << field << ": " << e;
  }
}

// Item 1: OpenCV's own stereo sample (9x6 chessboard, ordinary pinhole lenses). The former default
// (fisheye) wrote a calibration whose rectified views were entirely black and reported 0.000 px.
// Now the default chooses a model by held-out pairs and the valid share of the rectified views,
// and a calibration with mostly empty views is never written. 9 of the 13 pairs keep it short.
TEST_F(RobustCalibration, DefaultModelWorksOnOpenCvsPinholeSample) {
  const std::string data = "/usr/share/doc/opencv-doc/examples/data";
  if (!std::filesystem::exists(data + "/left01.jpg"))
    GTEST_SKIP() << data << " missing: tools/setup.sh installs opencv-doc";
  const std::vector<std::string> base = {
      "calibrate",          "--target", "chessboard:9x6:0.025", "--left",
      data + "/left0*.jpg", "--right",  data + "/right0*.jpg"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const auto fisheye = run(with({"--out", path("f"), "--model", "fisheye", "--quiet"}), 300);
  expectError(fisheye, {"rectified", "fisheye"});
  EXPECT_FALSE(std::filesystem::exists(path("f/stereo.yaml")));

  const auto r = run(with({"--out", path("c")}), 600);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("model fisheye"), std::string::npos) << r.out;
  const msstereo::StereoCalibration calib = msstereo::loadStereoCalibration(path("c/stereo.yaml"));
  const msstereo::Rectifier rect = msstereo::Rectifier::create(calib, true);
  EXPECT_GT(std::min(rect.valid_share_left, rect.valid_share_right), 0.8);
  // The epipolar error of the written calibration, printed as measured on the detected corners.
  const auto at = r.out.find("rectified epipolar error");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double epipolar = std::stod(r.out.substr(r.out.find(':', at) + 1));
  EXPECT_GT(epipolar, 0.01);  // never the 0.000 of a view with no valid point
  EXPECT_LT(epipolar, 0.5);

  // Item 4: the same images as left and right: no baseline, nothing written.
  const auto same =
      run({"calibrate", "--target", "chessboard:9x6:0.025", "--left", data + "/left0*.jpg",
           "--right", data + "/left0*.jpg", "--out", path("same"), "--model", "pinhole", "--quiet"},
          300);
  expectError(same, {"baseline"});
  EXPECT_FALSE(std::filesystem::exists(path("same/stereo.yaml")));
}

// Item 21: a negative grid size was reported as "grid 0x11".
TEST_F(RobustCalibration, TargetGridIsReportedAsGiven) {
  expectError(run({"calibrate", "--target", "acircles:-4x11:0.02", "--left", path("l*.png"),
                   "--right", path("r*.png"), "--out", path("c")}),
              {"-4x11"});
}

}  // namespace
