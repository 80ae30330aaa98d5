// The node against a real roscore: outputs equal `msstereo process`, stamps and frames, remaps,
// sync, a bad config, a camera_info that changes size, the nodelet in a nodelet manager.
#include <gtest/gtest.h>
#include <image_geometry/stereo_camera_model.h>
#include <pcl/io/pcd_io.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <stereo_msgs/DisparityImage.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "msstereo/io.hpp"
#include "msstereo_ros/messages.hpp"
#include "ros_fixture.hpp"

namespace {

namespace enc = sensor_msgs::image_encodings;
using rostest::Child;
using rostest::waitFor;

const std::string kCli = MSSTEREO_CLI;
const std::string kNode = MSSTEREO_NODE;

// A rendered scene (msstereo synth) of the given width: rgb.png, nir.png, calib.yaml.
std::string renderScene(int width) {
  const std::string dir = rostest::tempDir("scene" + std::to_string(width));
  if (!std::ifstream(dir + "/calib.yaml")) {
    std::string out;
    const int code = rostest::runCommand(
        kCli + " synth --scene post-hedge --width " + std::to_string(width) + " --out " + dir,
        &out);
    if (code != 0) throw std::runtime_error("msstereo synth failed: " + out);
  }
  return dir;
}

// Collects the messages of one topic.
template <typename M>
struct Collector {
  std::mutex mutex;
  std::vector<boost::shared_ptr<const M>> messages;
  ros::Subscriber sub;
  Collector(ros::NodeHandle& nh, const std::string& topic) {
    sub = nh.subscribe<M>(topic, 10, [this](const boost::shared_ptr<const M>& m) {
      std::lock_guard<std::mutex> lock(mutex);
      messages.push_back(m);
    });
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.size();
  }
  boost::shared_ptr<const M> last() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.empty() ? nullptr : messages.back();
  }
  bool connected() { return sub.getNumPublishers() > 0; }
};

// Publishers of the default input topics and a collector of /disparity.
struct DefaultTopics {
  ros::Publisher rgb, nir;
  Collector<stereo_msgs::DisparityImage> disparity;
  explicit DefaultTopics(ros::NodeHandle& nh)
      : rgb(nh.advertise<sensor_msgs::Image>("/rgb/image_raw", 2)),
        nir(nh.advertise<sensor_msgs::Image>("/nir/image_raw", 2)),
        disparity(nh, "/disparity") {}
  bool connected() {
    return rgb.getNumSubscribers() && nir.getNumSubscribers() && disparity.connected();
  }
};

sensor_msgs::ImagePtr imageOf(const std::string& path, const std::string& encoding, ros::Time stamp,
                              const std::string& frame) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) throw std::runtime_error("cannot read " + path);
  std_msgs::Header h;
  h.stamp = stamp;
  h.frame_id = frame;
  return msstereo_ros::imageMessage(img, encoding, h);
}

// Raw camera_infos of a synth calib.yaml (RGB left), as a camera driver would publish them.
void infosOf(const std::string& calib_path, sensor_msgs::CameraInfo& rgb,
             sensor_msgs::CameraInfo& nir) {
  const msstereo::StereoCalibration c = msstereo::loadCalibrationPath(calib_path, cv::Size());
  msstereo_ros::rawCameraInfos(c, msstereo::Rectifier::create(c, true), rgb, nir);
}

std::string nodeLog(const std::string& name) {
  return rostest::tempDir("logs") + "/" + name + ".log";
}

// A base, so that ROS is up before the fixture's NodeHandle member is made.
struct RosStarted {
  RosStarted() { rostest::startRos(); }
};

class RosNode : public ::testing::Test, private RosStarted {
 protected:
  ros::NodeHandle nh_;
};

TEST_F(RosNode, OutputsEqualProcessWithRemappedTopics) {
  const std::string scene = renderScene(320);
  const std::string out = rostest::tempDir("process");
  std::string text;
  ASSERT_EQ(rostest::runCommand(kCli + " process --rgb " + scene + "/rgb.png --nir " + scene +
                                    "/nir.png --calib " + scene +
                                    "/calib.yaml --max-disparity 32 "
                                    "--quiet --out " +
                                    out,
                                &text),
            0)
      << text;
  Child node({kNode, "__name:=stereo_a", "_calib:=" + scene + "/calib.yaml", "_max_disparity:=32",
              "rgb/image_raw:=/cams/left/image", "nir/image_raw:=/cams/right/image",
              "disparity:=/out/disparity"},
             nodeLog("remapped"));
  ros::Publisher rgb_pub = nh_.advertise<sensor_msgs::Image>("/cams/left/image", 2);
  ros::Publisher nir_pub = nh_.advertise<sensor_msgs::Image>("/cams/right/image", 2);
  Collector<stereo_msgs::DisparityImage> disparity(nh_, "/out/disparity");
  Collector<sensor_msgs::PointCloud2> points(nh_, "/points2");
  Collector<sensor_msgs::Image> depth(nh_, "/depth"), ndvi(nh_, "/ndvi"), classes(nh_, "/classes"),
      rgb_rect(nh_, "/rgb/image_rect_color"), nir_rect(nh_, "/nir/image_rect");
  Collector<sensor_msgs::CameraInfo> rgb_info(nh_, "/rgb/camera_info_rect"),
      nir_info(nh_, "/nir/camera_info_rect");
  ASSERT_TRUE(waitFor(
      [&] {
        return rgb_pub.getNumSubscribers() > 0 && nir_pub.getNumSubscribers() > 0 &&
               disparity.connected() && points.connected() && depth.connected() &&
               ndvi.connected() && classes.connected() && rgb_rect.connected() &&
               nir_rect.connected() && rgb_info.connected() && nir_info.connected();
      },
      30))
      << node.log();
  const ros::Time stamp(1234.5678);
  rgb_pub.publish(imageOf(scene + "/rgb.png", enc::BGR8, stamp, "rgb_optical"));
  nir_pub.publish(imageOf(scene + "/nir.png", enc::MONO8, stamp, "nir_optical"));
  ASSERT_TRUE(waitFor(
      [&] {
        return disparity.count() && points.count() && depth.count() && ndvi.count() &&
               classes.count() && rgb_rect.count() && nir_rect.count() && rgb_info.count() &&
               nir_info.count();
      },
      60))
      << node.log();

  // Disparity: byte for byte the PFM of process (+inf there = NaN here).
  const auto d = disparity.last();
  const cv::Mat expected = msstereo::readPfm(out + "/disparity.pfm");
  ASSERT_EQ(d->image.encoding, enc::TYPE_32FC1);
  ASSERT_EQ(static_cast<int>(d->image.width), expected.cols);
  ASSERT_EQ(static_cast<int>(d->image.height), expected.rows);
  const cv::Mat got(expected.rows, expected.cols, CV_32FC1,
                    const_cast<std::uint8_t*>(d->image.data.data()), d->image.step);
  int finite = 0;
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols; ++x) {
      const float e = expected.at<float>(y, x), g = got.at<float>(y, x);
      if (std::isnan(e)) {
        ASSERT_TRUE(std::isnan(g)) << x << "," << y;
      } else {
        ASSERT_EQ(std::memcmp(&e, &g, 4), 0) << x << "," << y << ": " << e << " vs " << g;
        ++finite;
      }
    }
  EXPECT_GT(finite, expected.rows * expected.cols / 2);
  std::ifstream report_in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_in);
  EXPECT_FLOAT_EQ(d->f, report["geometry"]["focal_px"].get<float>());
  EXPECT_FLOAT_EQ(d->T, report["geometry"]["baseline_m"].get<float>());
  EXPECT_EQ(d->min_disparity, 0.0f);
  EXPECT_EQ(d->max_disparity, 32.0f);
  EXPECT_GT(d->delta_d, 0.0f);
  // Every disparity lies inside the valid window, which is smaller than the image (borders).
  const auto& w = d->valid_window;
  EXPECT_GT(w.x_offset, 0u);
  EXPECT_LT(w.width, d->image.width);
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols; ++x)
      if (std::isfinite(got.at<float>(y, x))) {
        ASSERT_TRUE(x >= int(w.x_offset) && x < int(w.x_offset + w.width) && y >= int(w.y_offset) &&
                    y < int(w.y_offset + w.height))
            << x << "," << y;
      }

  // Cloud: organized, x y z equal the PCD's points in order, NaN where no disparity.
  const auto c = points.last();
  ASSERT_EQ(static_cast<int>(c->width), expected.cols);
  ASSERT_EQ(static_cast<int>(c->height), expected.rows);
  EXPECT_FALSE(c->is_dense);
  std::vector<std::string> names;
  for (const auto& f : c->fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "rgb", "ndvi", "class", "confidence"}));
  pcl::PointCloud<pcl::PointXYZRGB> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(out + "/cloud_rgb.pcd", pcd), 0);
  std::size_t next = 0;
  const float* z_img = reinterpret_cast<const float*>(depth.last()->data.data());
  for (int i = 0; i < expected.rows * expected.cols; ++i) {
    float xyz[3];
    std::memcpy(xyz, &c->data[i * c->point_step], sizeof xyz);
    const bool has_disparity = std::isfinite(got.at<float>(i / expected.cols, i % expected.cols));
    if (!std::isfinite(xyz[2])) {
      EXPECT_TRUE(std::isnan(xyz[0]) && std::isnan(xyz[1]) && std::isnan(z_img[i]));
      continue;
    }
    ASSERT_TRUE(has_disparity) << i;
    ASSERT_LT(next, pcd.size());
    const auto& p = pcd[next++];
    ASSERT_EQ(xyz[0], p.x) << i;
    ASSERT_EQ(xyz[1], p.y) << i;
    ASSERT_EQ(xyz[2], p.z) << i;
    ASSERT_EQ(z_img[i], p.z) << i;  // REP 118 depth = the cloud's z, metres
  }
  EXPECT_EQ(next, pcd.size());

  // NDVI equals process's ndvi.tiff; classes are PixelClass values.
  const cv::Mat ndvi_expected = cv::imread(out + "/ndvi.tiff", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ndvi.last()->encoding, enc::TYPE_32FC1);
  ASSERT_EQ(ndvi_expected.type(), CV_32FC1);
  const float* n = reinterpret_cast<const float*>(ndvi.last()->data.data());
  for (int i = 0; i < expected.rows * expected.cols; ++i) {
    const float e = ndvi_expected.at<float>(i / expected.cols, i % expected.cols);
    ASSERT_TRUE(std::isnan(e) ? std::isnan(n[i]) : n[i] == e) << i;
  }
  EXPECT_EQ(classes.last()->encoding, enc::MONO8);
  for (std::uint8_t v : classes.last()->data) ASSERT_LE(v, 3);

  // Stamps (the RGB image's) and frames: all RGB optical, as image_geometry requires of both
  // rectified camera_infos.
  for (const std_msgs::Header* h :
       {&d->header, &d->image.header, &c->header, &depth.last()->header, &ndvi.last()->header,
        &classes.last()->header, &rgb_rect.last()->header, &rgb_info.last()->header,
        &nir_rect.last()->header, &nir_info.last()->header}) {
    EXPECT_EQ(h->stamp, stamp);
    EXPECT_EQ(h->frame_id, "rgb_optical");
  }
  EXPECT_EQ(rgb_rect.last()->encoding, enc::BGR8);
  EXPECT_EQ(nir_rect.last()->encoding, enc::MONO8);

  // An image_geometry consumer accepts the rectified camera_infos and agrees with the cloud.
  image_geometry::StereoCameraModel model;
  ASSERT_TRUE(model.fromCameraInfo(*rgb_info.last(), *nir_info.last()));
  EXPECT_EQ(model.left().fx(), model.right().fx());
  EXPECT_EQ(model.left().fy(), model.right().fy());
  EXPECT_EQ(model.left().cy(), model.right().cy());
  EXPECT_NEAR(model.baseline(), d->T, 1e-6);
  const int probe = static_cast<int>(w.y_offset + w.height / 2) * expected.cols +
                    static_cast<int>(w.x_offset + w.width / 2);
  const float dp = got.at<float>(probe / expected.cols, probe % expected.cols);
  if (std::isfinite(dp)) {
    cv::Point3d xyz;
    model.projectDisparityTo3d(cv::Point2d(probe % expected.cols, probe / expected.cols), dp, xyz);
    EXPECT_NEAR(xyz.z, z_img[probe], 1e-4 * z_img[probe]);
  }
}

TEST_F(RosNode, ApproximateSyncPairsFramesFiveMsApartAndExplainsRefusals) {
  const std::string scene = renderScene(160);
  Child node({kNode, "__name:=stereo_b", "_calib:=" + scene + "/calib.yaml", "_max_disparity:=16",
              "_approximate_sync:=true", "_sync_tolerance:=0.02", "_no_pair_warning:=1.0"},
             nodeLog("approximate"));
  DefaultTopics io(nh_);
  ASSERT_TRUE(waitFor([&] { return io.connected(); }, 30)) << node.log();
  const auto rgb = imageOf(scene + "/rgb.png", enc::BGR8, ros::Time(100.0), "rgb");
  const auto nir = imageOf(scene + "/nir.png", enc::MONO8, ros::Time(100.005), "nir");
  io.rgb.publish(rgb);
  io.nir.publish(nir);
  ASSERT_TRUE(waitFor([&] { return io.disparity.count() == 1; }, 30)) << node.log();
  EXPECT_EQ(io.disparity.last()->header.stamp, ros::Time(100.0));  // the RGB stamp

  // A stream with NIR 200 ms behind never pairs, and the log says why.
  int k = 0;
  const bool explained = waitFor(
      [&] {
        if (k++ % 10 == 0) {
          auto r = boost::make_shared<sensor_msgs::Image>(*rgb);
          auto n = boost::make_shared<sensor_msgs::Image>(*nir);
          r->header.stamp = ros::Time(200.0 + k);
          n->header.stamp = ros::Time(200.2 + k);
          io.rgb.publish(r);
          io.nir.publish(n);
        }
        return node.logContains("stamps too far apart");
      },
      20);
  ASSERT_TRUE(explained) << node.log();
  EXPECT_TRUE(node.logContains("difference -0.200 s; tolerance 0.020 s")) << node.log();
  EXPECT_EQ(io.disparity.count(), 1u);

  // RGB alone: the NIR topic is named as silent.
  k = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        if (k++ % 10 == 0) {
          auto r = boost::make_shared<sensor_msgs::Image>(*rgb);
          r->header.stamp = ros::Time(300.0 + k);
          io.rgb.publish(r);
        }
        return node.logContains("the NIR image topic is silent");
      },
      20))
      << node.log();
  EXPECT_EQ(io.disparity.count(), 1u);
}

TEST_F(RosNode, BadConfigParameterEndsTheNodeWithTheCliMessage) {
  const std::string dir = rostest::tempDir("badconfig");
  const std::string config = dir + "/bad.yaml";
  std::ofstream(config) << "max_disparity: 32\nsky: {blue_hue_mni: 80}\n";
  std::string cli;
  ASSERT_EQ(rostest::runCommand(kCli + " process --config " + config + " --print-config", &cli), 2);
  const std::string marker = "msstereo process: error: ";
  ASSERT_NE(cli.find(marker), std::string::npos) << cli;
  std::string message = cli.substr(cli.find(marker) + marker.size());
  message = message.substr(0, message.find('\n'));
  ASSERT_NE(message.find("blue_hue_mni"), std::string::npos) << message;
  Child node({kNode, "__name:=stereo_c", "_config:=" + config}, nodeLog("badconfig"));
  int code = -1;
  ASSERT_TRUE(node.waitExit(30, &code)) << node.log();
  EXPECT_EQ(code, 2);
  EXPECT_TRUE(node.logContains("msstereo: error: " + message)) << node.log();
}

TEST_F(RosNode, CameraInfoChangingSizeReinitialisesOrRefuses) {
  const std::string big = renderScene(320), small = renderScene(160);
  Child node({kNode, "__name:=stereo_d", "_max_disparity:=16"}, nodeLog("infochange"));
  ros::Publisher rgb_pub = nh_.advertise<sensor_msgs::Image>("/rgb/image_raw", 2);
  ros::Publisher nir_pub = nh_.advertise<sensor_msgs::Image>("/nir/image_raw", 2);
  ros::Publisher rgb_info_pub = nh_.advertise<sensor_msgs::CameraInfo>("/rgb/camera_info", 2);
  ros::Publisher nir_info_pub = nh_.advertise<sensor_msgs::CameraInfo>("/nir/camera_info", 2);
  Collector<stereo_msgs::DisparityImage> disparity(nh_, "/disparity");
  ASSERT_TRUE(waitFor(
      [&] {
        return rgb_pub.getNumSubscribers() && nir_pub.getNumSubscribers() &&
               rgb_info_pub.getNumSubscribers() && nir_info_pub.getNumSubscribers() &&
               disparity.connected();
      },
      30))
      << node.log();
  // A camera stream: camera_info then images, every 100 ms, until `done`.
  double t = 10.0;
  auto stream = [&](const std::string& images, const std::string& infos,
                    const std::function<bool()>& done) {
    sensor_msgs::CameraInfo ri, ni;
    infosOf(infos + "/calib.yaml", ri, ni);
    int k = 0;
    return waitFor(
        [&] {
          if (k++ % 10 == 0) {
            t += 0.1;
            ri.header.stamp = ni.header.stamp = ros::Time(t);
            rgb_info_pub.publish(ri);
            nir_info_pub.publish(ni);
            rgb_pub.publish(imageOf(images + "/rgb.png", enc::BGR8, ros::Time(t), "rgb"));
            nir_pub.publish(imageOf(images + "/nir.png", enc::MONO8, ros::Time(t), "nir"));
          }
          return done();
        },
        40);
  };
  auto width = [&] { return disparity.count() ? int(disparity.last()->image.width) : 0; };
  ASSERT_TRUE(stream(big, big, [&] { return width() == 320; })) << node.log();
  ASSERT_TRUE(stream(small, small, [&] { return width() == 160; })) << node.log();
  EXPECT_TRUE(
      node.logContains("camera_info changed (320x256 -> 160x128): rectification "
                       "reinitialised"))
      << node.log();
  // Images that do not match their camera_info are refused, with both sizes named.
  const std::size_t before = disparity.count();
  ASSERT_TRUE(stream(small, big, [&] {
    return node.logContains("are 160x128 but the camera_info on '/rgb/camera_info' says 320x256");
  })) << node.log();
  EXPECT_TRUE(node.logContains("refused")) << node.log();
  // Still alive, and back to normal with matching camera_infos.
  ASSERT_TRUE(stream(small, small, [&] { return disparity.count() > before + 1; })) << node.log();
}

TEST_F(RosNode, NodeletLoadsThroughPluginlib) {
  const std::string scene = renderScene(160);
  Child nodelet({"/usr/lib/nodelet/nodelet", "standalone", "msstereo/StereoNodelet",
                 "__name:=stereo_e", "_calib:=" + scene + "/calib.yaml", "_max_disparity:=16"},
                nodeLog("nodelet"));
  DefaultTopics io(nh_);
  ASSERT_TRUE(waitFor([&] { return io.connected(); }, 30)) << nodelet.log();
  io.rgb.publish(imageOf(scene + "/rgb.png", enc::BGR8, ros::Time(5.0), "rgb"));
  io.nir.publish(imageOf(scene + "/nir.png", enc::MONO8, ros::Time(5.0), "nir"));
  ASSERT_TRUE(waitFor([&] { return io.disparity.count() == 1; }, 30)) << nodelet.log();
  EXPECT_EQ(io.disparity.last()->image.width, 160u);
}

}  // namespace
