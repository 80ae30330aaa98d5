// The node against a real roscore: outputs equal `msstereo process`, stamps and frames, remaps,
// sync, a bad config, a camera_info that changes size, the nodelet in a nodelet manager.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <image_geometry/stereo_camera_model.h>
#include <nav_msgs/OccupancyGrid.h>
#include <pcl/io/pcd_io.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <stereo_msgs/DisparityImage.h>
#include <tf2_msgs/TFMessage.h>

#include <opencv2/core/quaternion.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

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
  /// Publishes `dir`'s rgb.png and nir.png with one stamp.
  void publishPair(const std::string& dir, ros::Time stamp);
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

void DefaultTopics::publishPair(const std::string& dir, ros::Time stamp) {
  rgb.publish(imageOf(dir + "/rgb.png", enc::BGR8, stamp, "rgb"));
  nir.publish(imageOf(dir + "/nir.png", enc::MONO8, stamp, "nir"));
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

// The disparity message as a CV_32FC1 view of its data.
cv::Mat disparityOf(const stereo_msgs::DisparityImage& d) {
  return cv::Mat(static_cast<int>(d.image.height), static_cast<int>(d.image.width), CV_32FC1,
                 const_cast<std::uint8_t*>(d.image.data.data()), d.image.step);
}

// Checks that `d` is byte for byte `process`'s disparity.pfm (+inf there = NaN here); returns the
// number of finite disparities, which callers require to be a real share of the image.
int expectDisparityEqualsPfm(const stereo_msgs::DisparityImage& d, const std::string& pfm) {
  const cv::Mat expected = msstereo::readPfm(pfm);
  EXPECT_EQ(d.image.encoding, enc::TYPE_32FC1);
  EXPECT_EQ(static_cast<int>(d.image.width), expected.cols);
  EXPECT_EQ(static_cast<int>(d.image.height), expected.rows);
  if (d.image.encoding != enc::TYPE_32FC1 || static_cast<int>(d.image.width) != expected.cols ||
      static_cast<int>(d.image.height) != expected.rows)
    return 0;
  const cv::Mat got = disparityOf(d);
  int finite = 0;
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols; ++x) {
      const float e = expected.at<float>(y, x), g = got.at<float>(y, x);
      if (std::isnan(e)) {
        if (!std::isnan(g)) {
          ADD_FAILURE() << "NaN expected at " << x << "," << y << ", got " << g;
          return 0;
        }
      } else if (std::memcmp(&e, &g, 4) != 0) {
        ADD_FAILURE() << x << "," << y << ": " << e << " vs " << g;
        return 0;
      } else {
        ++finite;
      }
    }
  return finite;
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
  ASSERT_GT(expectDisparityEqualsPfm(*d, out + "/disparity.pfm"),
            expected.rows * expected.cols / 2);
  const cv::Mat got = disparityOf(*d);
  std::ifstream report_in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_in);
  EXPECT_FLOAT_EQ(d->f, report["geometry"]["focal_px"].get<float>());
  EXPECT_FLOAT_EQ(d->T, report["geometry"]["baseline_m"].get<float>());
  EXPECT_EQ(d->min_disparity, 0.0f);
  EXPECT_EQ(d->max_disparity, 32.0f);
  EXPECT_GT(d->delta_d, 0.0f);
  // Every disparity lies inside the valid window, and the window inside the image (the fill
  // stage gives the matcher's border pixels a guess, so the window may reach the image edges).
  const auto& w = d->valid_window;
  EXPECT_GT(w.width, 0u);
  EXPECT_LE(w.x_offset + w.width, d->image.width);
  EXPECT_LE(w.y_offset + w.height, d->image.height);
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
  io.publishPair(scene, ros::Time(5.0));
  ASSERT_TRUE(waitFor([&] { return io.disparity.count() == 1; }, 30)) << nodelet.log();
  EXPECT_EQ(io.disparity.last()->image.width, 160u);
}

// The value of `key` in the node's last status message ("" when absent).
std::string statusValue(Collector<diagnostic_msgs::DiagnosticArray>& status,
                        const std::string& key) {
  const auto m = status.last();
  if (!m || m->status.empty()) return "";
  for (const auto& kv : m->status[0].values)
    if (kv.key == key) return kv.value;
  return "";
}

// The pixels of a binary PGM (P5, maxval 255, comment lines allowed), rows as in the file.
cv::Mat readPgm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  in >> magic;
  if (magic != "P5") throw std::runtime_error(path + " is not a binary PGM");
  auto number = [&] {
    in >> std::ws;
    while (in.peek() == '#') {
      std::string comment;
      std::getline(in, comment);
      in >> std::ws;
    }
    int v = 0;
    in >> v;
    return v;
  };
  const int cols = number(), rows = number(), maxval = number();
  if (maxval != 255 || cols <= 0 || rows <= 0) throw std::runtime_error(path + ": bad header");
  in.get();  // the single whitespace before the pixels
  cv::Mat pgm(rows, cols, CV_8UC1);
  in.read(reinterpret_cast<char*>(pgm.data), static_cast<std::streamsize>(pgm.total()));
  if (!in) throw std::runtime_error(path + " is truncated");
  return pgm;
}

TEST_F(RosNode, TraversabilityGridEqualsProcessMapWithGroundTf) {
  const std::string scene = renderScene(320);
  const std::string dir = rostest::tempDir("traversability");
  // vegetation_high off its default, so the config must reach the node's map as process's.
  const std::string config = dir + "/config.yaml";
  std::ofstream(config) << "max_disparity: 32\ntraversability: {vegetation_high_in_map: unknown}\n";
  std::string text;
  ASSERT_EQ(rostest::runCommand(kCli + " process --rgb " + scene + "/rgb.png --nir " + scene +
                                    "/nir.png --calib " + scene + "/calib.yaml --config " + config +
                                    " --quiet --out " + dir + "/out",
                                &text),
            0)
      << text;
  Child node({kNode, "__name:=stereo_t", "_calib:=" + scene + "/calib.yaml", "_config:=" + config},
             nodeLog("traversability"));
  ros::Publisher rgb_pub = nh_.advertise<sensor_msgs::Image>("/rgb/image_raw", 2);
  ros::Publisher nir_pub = nh_.advertise<sensor_msgs::Image>("/nir/image_raw", 2);
  Collector<nav_msgs::OccupancyGrid> grid(nh_, "/traversability");
  Collector<tf2_msgs::TFMessage> tf(nh_, "/tf");
  ASSERT_TRUE(waitFor(
      [&] {
        return rgb_pub.getNumSubscribers() && nir_pub.getNumSubscribers() && grid.connected() &&
               tf.connected();
      },
      30))
      << node.log();
  const ros::Time stamp(77.25);
  rgb_pub.publish(imageOf(scene + "/rgb.png", enc::BGR8, stamp, "rgb_optical"));
  nir_pub.publish(imageOf(scene + "/nir.png", enc::MONO8, stamp, "nir_optical"));
  ASSERT_TRUE(waitFor([&] { return grid.count() && tf.count(); }, 60)) << node.log();

  // The map server's PGM has the far row first; the grid has the nearest row first.
  const auto g = grid.last();
  cv::Mat pgm = readPgm(dir + "/out/traversability.pgm");
  cv::flip(pgm, pgm, 0);
  ASSERT_EQ(static_cast<int>(g->info.width), pgm.cols);
  ASSERT_EQ(static_cast<int>(g->info.height), pgm.rows);
  ASSERT_EQ(g->data.size(), pgm.total());
  const cv::Mat classes = cv::imread(dir + "/out/traversability_classes.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(classes.size(), pgm.size());
  std::map<int, int> seen;
  for (int r = 0; r < pgm.rows; ++r)
    for (int c = 0; c < pgm.cols; ++c) {
      const int v = pgm.at<std::uint8_t>(r, c);
      const int expected = v == 254 ? 0 : v == 0 ? 100 : v == 205 ? -1 : 1000;
      const int got = g->data[static_cast<std::size_t>(r) * pgm.cols + c];
      ASSERT_EQ(got, expected) << "row " << r << " column " << c << ", PGM value " << v;
      ++seen[got];
      // vegetation_high (3; the class picture also has the far row first) is unknown here.
      if (classes.at<std::uint8_t>(pgm.rows - 1 - r, c) == 3) {
        ASSERT_EQ(got, -1);
      }
    }
  EXPECT_GT(seen[0], 0) << "no free cell: the comparison shows little";
  EXPECT_GT(seen[-1], 0);

  // Geometry and frame: resolution = cell size, origin = the near-left corner, in the ground
  // frame named after the RGB frame, with the RGB stamp.
  std::ifstream report_in(dir + "/out/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_in);
  const auto& grid_json = report["traversability"]["grid"];
  EXPECT_FLOAT_EQ(g->info.resolution, grid_json["cell_size"].get<float>());
  EXPECT_DOUBLE_EQ(g->info.origin.position.x, grid_json["x_min"].get<double>());
  EXPECT_DOUBLE_EQ(g->info.origin.position.y, grid_json["z_min"].get<double>());
  EXPECT_EQ(g->info.origin.orientation.w, 1.0);
  EXPECT_EQ(g->header.frame_id, "rgb_optical_ground");
  EXPECT_EQ(g->header.stamp, stamp);

  // The tf from the optical frame: origin on the plane below the camera, z = the plane's normal.
  const auto& ground = report["traversability"]["ground"];
  const double h = ground["camera_height_m"].get<double>();
  const std::vector<double> n = ground["normal_camera_frame"].get<std::vector<double>>();
  const auto t = tf.last();
  ASSERT_EQ(t->transforms.size(), 1u);
  const auto& tr = t->transforms[0];
  EXPECT_EQ(tr.header.frame_id, "rgb_optical");
  EXPECT_EQ(tr.child_frame_id, "rgb_optical_ground");
  EXPECT_EQ(tr.header.stamp, stamp);
  EXPECT_NEAR(tr.transform.translation.x, -h * n[0], 1e-9);
  EXPECT_NEAR(tr.transform.translation.y, -h * n[1], 1e-9);
  EXPECT_NEAR(tr.transform.translation.z, -h * n[2], 1e-9);
  const auto& q = tr.transform.rotation;
  const cv::Matx33d rot = cv::Quatd(q.w, q.x, q.y, q.z).toRotMat3x3();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rot(i, 2), n[i], 1e-9) << i;
  EXPECT_GT(rot(2, 1), 0.5);   // the frame's y looks forward, along the optical axis
  EXPECT_GT(rot(0, 0), 0.5);   // its x to the right
  EXPECT_LT(rot(1, 2), -0.5);  // up is the optical frame's -y
}

TEST_F(RosNode, UnsubscribedOutputsAreNotBuiltAndSubscribingLaterYieldsThem) {
  const std::string scene = renderScene(160);
  Child node({kNode, "__name:=stereo_l", "_calib:=" + scene + "/calib.yaml", "_max_disparity:=16"},
             nodeLog("lazy"));
  DefaultTopics io(nh_);
  Collector<diagnostic_msgs::DiagnosticArray> status(nh_, "/status");
  ASSERT_TRUE(waitFor([&] { return io.connected() && status.connected(); }, 30)) << node.log();
  io.publishPair(scene, ros::Time(1.0));
  ASSERT_TRUE(waitFor([&] { return io.disparity.count() == 1 && status.count() == 1; }, 30))
      << node.log();
  // Only the disparity was built: no cloud without a points2 subscriber.
  EXPECT_EQ(statusValue(status, "outputs"), "disparity");
  // The calibration gave the frame size, so the working memory was made at start, not by the
  // first frame.
  EXPECT_TRUE(node.logContains("working memory for 160x128 prepared in")) << node.log();
  EXPECT_EQ(statusValue(status, "prepare_ms"), "") << "the first frame prepared again";

  Collector<sensor_msgs::PointCloud2> points(nh_, "/points2");
  ASSERT_TRUE(waitFor([&] { return points.connected(); }, 30)) << node.log();
  int k = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        if (k++ % 50 == 0) {
          const ros::Time stamp(2.0 + k);
          io.publishPair(scene, stamp);
        }
        return points.count() > 0;
      },
      60))
      << node.log();
  EXPECT_EQ(points.last()->width, 160u);
  EXPECT_EQ(points.last()->header.stamp, io.disparity.last()->header.stamp);
  ASSERT_TRUE(waitFor([&] { return statusValue(status, "outputs") == "disparity points2"; }, 10))
      << statusValue(status, "outputs");
}

// A synth calibration (RGB left) seen in a mirror: the mirrored NIR camera is the left one and
// the mirrored RGB camera the right one. x' = S x with S = diag(-1, 1, 1): R' = S R^T S,
// T' = -S R^T T, cx' = w - 1 - cx, and p2 changes sign.
void writeMirroredCalibration(const std::string& from, const std::string& to) {
  const msstereo::StereoCalibration c = msstereo::loadCalibrationPath(from, cv::Size());
  const cv::Mat S = (cv::Mat_<double>(3, 3) << -1, 0, 0, 0, 1, 0, 0, 0, 1);
  auto intrinsics = [&](const cv::Mat& M) {
    cv::Mat m = M.clone();
    m.at<double>(0, 2) = c.image_size.width - 1 - M.at<double>(0, 2);
    return m;
  };
  auto distortion = [](const cv::Mat& D) {
    cv::Mat d = D.clone();
    if (d.total() >= 4) d.at<double>(3) = -d.at<double>(3);
    return d;
  };
  cv::FileStorage fs(to, cv::FileStorage::WRITE);
  fs << "M1" << intrinsics(c.M2) << "D1" << distortion(c.D2) << "M2" << intrinsics(c.M1) << "D2"
     << distortion(c.D1) << "R" << cv::Mat(S * c.R.t() * S) << "T" << cv::Mat(-S * c.R.t() * c.T);
  fs << "T_units"
     << "m"
     << "distortion_model"
     << "pinhole";
  fs << "width" << c.image_size.width << "height" << c.image_size.height;
  if (c.gray_card_rows > 0) fs << "gray_card_rows" << c.gray_card_rows;
}

TEST_F(RosNode, RgbOnTheRightEqualsProcessWithRgbSideRight) {
  const std::string scene = renderScene(320);
  const std::string dir = rostest::tempDir("rgb_right");
  cv::Mat rgb = cv::imread(scene + "/rgb.png", cv::IMREAD_UNCHANGED),
          nir = cv::imread(scene + "/nir.png", cv::IMREAD_UNCHANGED);
  cv::flip(rgb, rgb, 1);
  cv::flip(nir, nir, 1);
  ASSERT_TRUE(cv::imwrite(dir + "/rgb.png", rgb) && cv::imwrite(dir + "/nir.png", nir));
  writeMirroredCalibration(scene + "/calib.yaml", dir + "/calib.yaml");
  std::string text;
  ASSERT_EQ(rostest::runCommand(kCli + " process --rgb " + dir + "/rgb.png --nir " + dir +
                                    "/nir.png --calib " + dir +
                                    "/calib.yaml --rgb-side right --max-disparity 32 --quiet "
                                    "--out " +
                                    dir + "/out",
                                &text),
            0)
      << text;
  Child node({kNode, "__name:=stereo_r", "_calib:=" + dir + "/calib.yaml", "_rgb_side:=right",
              "_max_disparity:=32"},
             nodeLog("rgb_right"));
  DefaultTopics io(nh_);
  ASSERT_TRUE(waitFor([&] { return io.connected(); }, 30)) << node.log();
  io.publishPair(dir, ros::Time(3.0));
  ASSERT_TRUE(waitFor([&] { return io.disparity.count() == 1; }, 60)) << node.log();
  EXPECT_GT(expectDisparityEqualsPfm(*io.disparity.last(), dir + "/out/disparity.pfm"),
            rgb.rows * rgb.cols / 2);
  EXPECT_TRUE(node.logContains("RGB right")) << node.log();
}

}  // namespace
