// `msstereo bag` (msstereo_bag): capture and synth folders to rosbags. No roscore needed.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "msstereo/calibration.hpp"
#include "msstereo_ros/messages.hpp"
#include "ros_fixture.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kCli = MSSTEREO_CLI;

struct BagContents {
  std::map<std::string, std::vector<sensor_msgs::Image::ConstPtr>> images;
  std::map<std::string, std::vector<sensor_msgs::CameraInfo::ConstPtr>> infos;
};

BagContents readBag(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  BagContents c;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto i = m.instantiate<sensor_msgs::Image>()) c.images[m.getTopic()].push_back(i);
    if (auto i = m.instantiate<sensor_msgs::CameraInfo>()) c.infos[m.getTopic()].push_back(i);
  }
  return c;
}

bool sameImage(const sensor_msgs::Image& msg, const std::string& png) {
  const cv::Mat img = cv::imread(png, cv::IMREAD_UNCHANGED);
  if (img.cols != int(msg.width) || img.rows != int(msg.height) || !img.isContinuous())
    return false;
  return msg.data.size() == img.total() * img.elemSize() &&
         std::memcmp(msg.data.data(), img.data, msg.data.size()) == 0;
}

TEST(RosBag, SynthFramesWithSyntheticStampsAndTheirCalibration) {
  const std::string dir = rostest::tempDir("bag_synth");
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(rostest::runCommand(kCli + " synth --scene rod-hedge --width 160 --seed " +
                                  std::to_string(i + 1) + " --out " + dir + "/frames/00" +
                                  std::to_string(i)),
              0);
  }
  const std::string bag = dir + "/out.bag";
  std::string out;
  ASSERT_EQ(
      rostest::runCommand(
          kCli + " bag --pairs " + dir + "/frames --out " + bag + " --rate 20 --start 500", &out),
      0)
      << out;
  const BagContents c = readBag(bag);
  ASSERT_EQ(c.images.at("/rgb/image_raw").size(), 2u);
  ASSERT_EQ(c.images.at("/nir/image_raw").size(), 2u);
  ASSERT_EQ(c.infos.at("/rgb/camera_info").size(), 2u);
  ASSERT_EQ(c.infos.at("/nir/camera_info").size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const auto& rgb = *c.images.at("/rgb/image_raw")[i];
    const auto& nir = *c.images.at("/nir/image_raw")[i];
    EXPECT_EQ(rgb.header.stamp, ros::Time(500.0 + i * 0.05));
    EXPECT_EQ(nir.header.stamp, rgb.header.stamp);
    EXPECT_EQ(rgb.encoding, "bgr8");
    EXPECT_EQ(nir.encoding, "mono8");
    EXPECT_EQ(rgb.header.frame_id, "msstereo_rgb_optical_frame");
    const std::string frame = dir + "/frames/00" + std::to_string(i);
    EXPECT_TRUE(sameImage(rgb, frame + "/rgb.png"));
    EXPECT_TRUE(sameImage(nir, frame + "/nir.png"));
    // The camera_infos describe the scene's calibration.
    const msstereo::StereoCalibration expected =
        msstereo::loadCalibrationPath(frame + "/calib.yaml", cv::Size());
    const msstereo::StereoCalibration got = msstereo_ros::calibrationFromCameraInfos(
        *c.infos.at("/rgb/camera_info")[i], *c.infos.at("/nir/camera_info")[i], "rgb", "nir");
    EXPECT_LT(cv::norm(got.M1 - expected.M1, cv::NORM_INF), 1e-9);
    EXPECT_LT(cv::norm(got.T - expected.T, cv::NORM_INF), 1e-9);
    EXPECT_EQ(c.infos.at("/rgb/camera_info")[i]->header.stamp, rgb.header.stamp);
  }
}

TEST(RosBag, CaptureFolderKeepsTheCaptureTimestamps) {
  const std::string dir = rostest::tempDir("bag_capture");
  std::string out;
  ASSERT_EQ(
      rostest::runCommand(kCli + " capture --fake --frames 2 --quiet --out " + dir + "/cap", &out),
      0)
      << out;
  // The fake cameras give 320x240; a rig calibration of that size.
  ASSERT_EQ(rostest::runCommand(kCli + " synth --scene post-hedge --width 320 --height 240 --out " +
                                dir + "/rig"),
            0);
  const std::string bag = dir + "/capture.bag";
  ASSERT_EQ(rostest::runCommand(kCli + " bag --pairs " + dir + "/cap --calib " + dir +
                                    "/rig/calib.yaml --out " + bag,
                                &out),
            0)
      << out;
  const BagContents c = readBag(bag);
  ASSERT_EQ(c.images.at("/rgb/image_raw").size(), 2u);
  for (int i = 0; i < 2; ++i) {
    std::ifstream in(dir + "/cap/pairs/00000" + std::to_string(i) + ".json");
    const nlohmann::json j = nlohmann::json::parse(in);
    ros::Time rgb_stamp, nir_stamp;
    rgb_stamp.fromNSec(j["rgb"]["timestamp_ns"].get<std::uint64_t>());
    nir_stamp.fromNSec(j["nir"]["timestamp_ns"].get<std::uint64_t>());
    const auto& rgb = *c.images.at("/rgb/image_raw")[i];
    const auto& nir = *c.images.at("/nir/image_raw")[i];
    // Through a double in seconds: equal to well under a microsecond.
    EXPECT_NEAR((rgb.header.stamp - rgb_stamp).toSec(), 0.0, 1e-6);
    EXPECT_NEAR((nir.header.stamp - nir_stamp).toSec(), 0.0, 1e-6);
    EXPECT_TRUE(sameImage(rgb, dir + "/cap/pairs/" + j["rgb"]["file"].get<std::string>()));
  }
}

TEST(RosBag, BadInputIsNamedAndLeavesNoBag) {
  const std::string dir = rostest::tempDir("bag_bad");
  fs::create_directories(dir + "/empty");
  std::string out;
  EXPECT_EQ(
      rostest::runCommand(kCli + " bag --pairs " + dir + "/empty --out " + dir + "/a.bag", &out),
      2);
  EXPECT_NE(out.find("msstereo bag: error: pairs folder '" + dir + "/empty' has no pairs"),
            std::string::npos)
      << out;
  // A calibration for another image size.
  ASSERT_EQ(rostest::runCommand(kCli + " synth --scene post-hedge --width 160 --out " + dir + "/s"),
            0);
  ASSERT_EQ(rostest::runCommand(kCli + " synth --scene post-hedge --width 320 --out " + dir + "/t"),
            0);
  EXPECT_EQ(rostest::runCommand(kCli + " bag --pairs " + dir + "/s --calib " + dir +
                                    "/t/calib.yaml --out " + dir + "/b.bag",
                                &out),
            2);
  EXPECT_NE(out.find("is for 320x256 images"), std::string::npos) << out;
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".bag") << e.path();
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
