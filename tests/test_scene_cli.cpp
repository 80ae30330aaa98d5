// `msstereo synth` as a user runs it: the files it writes, byte-identical reruns (also from the
// scene.yaml it wrote), a calibration that `process --calib` accepts, and exit code 2 naming the
// unknown scene or the bad scene file, with no output folder left behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"
#include "msstereo/scene.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

const char* const kSceneFiles[] = {
    "rgb.png",        "nir.png",       "gt.pfm",        "nonocc.png", "gt_classes.png",
    "object_ids.png", "materials.png", "thin_mask.png", "calib.yaml", "scene.yaml"};

class SynthCli : public msstereo::test::TempDirTest {
 protected:
  // Runs the msstereo executable; returns the exit code, stdout+stderr in `output`.
  int msstereo(const std::vector<std::string>& args, std::string& output) const {
    std::string cmd = msstereo::test::shellQuote(MSSTEREO_CLI);
    for (const auto& a : args) cmd += " " + msstereo::test::shellQuote(a);
    const std::string log = path("log.txt");
    const int status = std::system((cmd + " >" + log + " 2>&1").c_str());
    output = msstereo::test::readText(log);
    fs::remove(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

}  // namespace

TEST_F(SynthCli, ListNamesTheScenes) {
  std::string out;
  ASSERT_EQ(msstereo({"synth", "--list"}, out), 0) << out;
  for (const std::string& name : msstereo::namedSceneNames())
    EXPECT_NE(out.find(name), std::string::npos) << name;
}

TEST_F(SynthCli, SameSeedSameFilesAlsoFromTheWrittenSceneFile) {
  std::string out;
  const std::vector<std::string> base = {"synth", "--scene", "rod-hedge", "--width",
                                         "320",   "--seed",  "5"};
  auto with = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(msstereo(with({"--out", path("a")}), out), 0) << out;
  ASSERT_EQ(msstereo(with({"--out", path("b")}), out), 0) << out;
  ASSERT_EQ(msstereo({"synth", "--scene", path("a/scene.yaml"), "--out", path("c")}, out), 0)
      << out;
  for (const char* f : kSceneFiles) {
    const std::string a = msstereo::test::readText(path("a/") + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, msstereo::test::readText(path("b/") + f)) << f;
    EXPECT_EQ(a, msstereo::test::readText(path("c/") + f)) << f;
  }
  ASSERT_EQ(msstereo({"synth", "--scene", "rod-hedge", "--width", "320", "--seed", "6", "--out",
                      path("d")},
                     out),
            0)
      << out;
  EXPECT_NE(msstereo::test::readText(path("a/rgb.png")),
            msstereo::test::readText(path("d/rgb.png")));

  // The size option scaled the focal length with the width: f = 1100 * 320 / 1280.
  const msstereo::StereoCalibration c = msstereo::loadStereoCalibration(path("a/calib.yaml"));
  EXPECT_EQ(c.image_size, cv::Size(320, 256));
  EXPECT_DOUBLE_EQ(c.M1.at<double>(0, 0), 275.0);
  const cv::Mat gt = msstereo::readPfm(path("a/gt.pfm"));
  EXPECT_EQ(gt.size(), cv::Size(320, 256));
  EXPECT_TRUE(std::isnan(gt.at<float>(0, 0)));  // gray card
  const cv::Mat ids = msstereo::readImageChecked(path("a/object_ids.png"), "ids");
  EXPECT_EQ(ids.type(), CV_16UC1);

  // process --calib takes the written calibration.
  ASSERT_EQ(msstereo({"process", "--rgb", path("a/rgb.png"), "--nir", path("a/nir.png"), "--calib",
                      path("a/calib.yaml"), "--out", path("p"), "--max-disparity", "32", "--quiet"},
                     out),
            0)
      << out;
  EXPECT_TRUE(fs::exists(path("p/disparity.pfm")));
}

TEST_F(SynthCli, UnknownSceneOrBadSceneFileExitsTwoNamingIt) {
  std::string out;
  EXPECT_EQ(msstereo({"synth", "--scene", "rod-at-the-moon", "--out", path("x")}, out), 2);
  EXPECT_NE(out.find("rod-at-the-moon"), std::string::npos) << out;
  EXPECT_NE(out.find("rod-hedge"), std::string::npos) << out;  // lists the known ones
  EXPECT_FALSE(fs::exists(path("x")));

  const std::string bad = path("bad.yaml");
  {
    std::ofstream f(bad);
    f << "name: bad\nobjects:\n  - {type: cylinder, radius: 0.004, height: 1, colour: red}\n";
  }
  EXPECT_EQ(msstereo({"synth", "--scene", bad, "--out", path("y")}, out), 2);
  EXPECT_NE(out.find(bad), std::string::npos) << out;
  EXPECT_NE(out.find("colour"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(path("y")));

  EXPECT_EQ(msstereo({"synth", "--scene", path("missing.yaml"), "--out", path("z")}, out), 2);
  EXPECT_NE(out.find("missing.yaml"), std::string::npos) << out;
  EXPECT_EQ(msstereo({"synth", "--scene", "rod-hedge", "--out", path("z"), "--width", "3"}, out),
            2);
  EXPECT_NE(out.find("--width"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(path("z")));
}
