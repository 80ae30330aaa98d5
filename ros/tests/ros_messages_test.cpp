// ROS-free pieces and message conversions of ros/: pair matching, camera_info <-> calibration,
// rectified camera_infos against image_geometry. No roscore needed.
#include <gtest/gtest.h>
#include <image_geometry/stereo_camera_model.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/quaternion.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "msstereo_ros/messages.hpp"
#include "msstereo_ros/pair_matcher.hpp"

namespace {

using msstereo_ros::PairMatcher;
using msstereo_ros::Side;

TEST(RosPairMatcher, ExactPairsEqualStampsOnly) {
  PairMatcher<int> m(-1.0, 4);
  EXPECT_FALSE(m.add(Side::kRgb, 1, 10.0, 0.0));
  EXPECT_FALSE(m.add(Side::kNir, 2, 10.001, 0.0));
  auto p = m.add(Side::kNir, 3, 10.0, 0.0);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->rgb, 1);
  EXPECT_EQ(p->nir, 3);
  EXPECT_EQ(p->rgb_stamp, 10.0);
}

TEST(RosPairMatcher, ApproximatePairsTheClosestWithinTolerance) {
  PairMatcher<int> m(0.02, 4);
  EXPECT_FALSE(m.add(Side::kNir, 1, 9.985, 0.0));
  EXPECT_FALSE(m.add(Side::kNir, 2, 10.004, 0.0));
  EXPECT_FALSE(m.add(Side::kNir, 3, 10.030, 0.0));
  auto p = m.add(Side::kRgb, 7, 10.0, 0.0);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->nir, 2);  // 4 ms beats 15 ms
  EXPECT_EQ(p->nir_stamp, 10.004);
  EXPECT_EQ(m.unmatched(), 1u);  // 9.985 can no longer pair with a later RGB frame
  // 200 ms apart never pairs.
  EXPECT_FALSE(m.add(Side::kRgb, 8, 11.0, 0.1));
  EXPECT_FALSE(m.add(Side::kNir, 9, 11.2, 0.1));
}

TEST(RosPairMatcher, ExplainsWhyNoPairMatched) {
  PairMatcher<int> m(0.02, 4);
  EXPECT_EQ(m.whyNoPair(0.5, 0.0, 1.0), "");  // not yet N seconds
  EXPECT_NE(m.whyNoPair(2.0, 0.0, 1.0).find("no image on either topic"), std::string::npos);
  m.add(Side::kRgb, 1, 5.0, 2.0);
  EXPECT_NE(m.whyNoPair(2.5, 0.0, 1.0).find("NIR image topic is silent"), std::string::npos);
  m.add(Side::kNir, 2, 5.2, 2.5);
  const std::string why = m.whyNoPair(2.6, 0.0, 1.0);
  EXPECT_NE(why.find("stamps too far apart"), std::string::npos) << why;
  EXPECT_NE(why.find("difference -0.200 s"), std::string::npos) << why;
  ASSERT_TRUE(m.add(Side::kRgb, 3, 5.21, 2.7));
  EXPECT_EQ(m.whyNoPair(3.0, 0.0, 1.0), "");  // matched 0.3 s ago
}

msstereo::StereoCalibration testCalibration() {
  msstereo::StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 610, 0, 318, 0, 612, 243, 0, 0, 1);
  c.M2 = (cv::Mat_<double>(3, 3) << 605, 0, 322, 0, 606, 238, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.12, 0.05, 0.001, -0.0005, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << -0.10, 0.03, -0.0008, 0.0002, 0.0);
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), c.R);
  c.T = (cv::Mat_<double>(3, 1) << -0.048, 0.0007, 0.0012);
  c.image_size = cv::Size(640, 480);
  return c;
}

TEST(RosMessages, CameraInfosRoundTripTheCalibration) {
  const msstereo::StereoCalibration c = testCalibration();
  const msstereo::Rectifier rect = msstereo::Rectifier::create(c, true);
  sensor_msgs::CameraInfo left, right;
  msstereo_ros::rawCameraInfos(c, rect, left, right);
  EXPECT_EQ(left.distortion_model, "plumb_bob");
  EXPECT_EQ(left.width, 640u);
  EXPECT_EQ(right.P[3], rect.P2.at<double>(0, 3));
  const msstereo::StereoCalibration back =
      msstereo_ros::calibrationFromCameraInfos(left, right, "l", "r");
  EXPECT_LT(cv::norm(back.M1 - c.M1, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(back.D2 - c.D2, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(back.R - c.R, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(back.T - c.T, cv::NORM_INF), 1e-9);
  EXPECT_EQ(back.image_size, c.image_size);
}

TEST(RosMessages, BadCameraInfoIsNamed) {
  const msstereo::StereoCalibration c = testCalibration();
  const msstereo::Rectifier rect = msstereo::Rectifier::create(c, true);
  sensor_msgs::CameraInfo left, right;
  msstereo_ros::rawCameraInfos(c, rect, left, right);
  auto message = [&](sensor_msgs::CameraInfo l, sensor_msgs::CameraInfo r) {
    try {
      msstereo_ros::calibrationFromCameraInfos(l, r, "/cam/left_info", "/cam/right_info");
    } catch (const msstereo::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  sensor_msgs::CameraInfo no_baseline = right;
  no_baseline.P[3] = 0;
  EXPECT_NE(message(left, no_baseline).find("'/cam/right_info': P has no baseline"),
            std::string::npos);
  sensor_msgs::CameraInfo uncalibrated = left;
  uncalibrated.K.fill(0);
  EXPECT_NE(message(uncalibrated, right).find("'/cam/left_info': K has a non-positive focal"),
            std::string::npos);
  sensor_msgs::CameraInfo smaller = right;
  smaller.width = 320;
  EXPECT_NE(message(left, smaller).find("different image sizes (640x480 and 320x480)"),
            std::string::npos);
}

TEST(RosMessages, RectifiedCameraInfosAreAcceptedByStereoCameraModel) {
  const msstereo::Rectifier rect = msstereo::Rectifier::create(testCalibration(), true);
  sensor_msgs::CameraInfo left, right;
  msstereo_ros::rectifiedCameraInfos(rect.geometry, rect.image_size, left, right);
  left.header.frame_id = right.header.frame_id = "rgb_optical";  // as the nodelet sets them
  // StereoCameraModel asserts these three; check them explicitly too (ROS_ASSERT may be off).
  EXPECT_EQ(left.P[0], right.P[0]);
  EXPECT_EQ(left.P[5], right.P[5]);
  EXPECT_EQ(left.P[6], right.P[6]);
  image_geometry::StereoCameraModel model;
  ASSERT_TRUE(model.fromCameraInfo(left, right));
  EXPECT_NEAR(model.baseline(), rect.geometry.baseline_m, 1e-12);
  // A consumer's depth from disparity is msstereo's z = f B / d.
  EXPECT_NEAR(model.getZ(20.0), rect.geometry.focal_px * rect.geometry.baseline_m / 20.0, 1e-9);
  cv::Point3d xyz;
  model.projectDisparityTo3d(cv::Point2d(100, 50), 20.0f, xyz);
  const double z = rect.geometry.focal_px * rect.geometry.baseline_m / 20.0;
  EXPECT_NEAR(xyz.x, (100 - rect.geometry.cx) * z / rect.geometry.focal_px, 1e-9);
  EXPECT_NEAR(xyz.y, (50 - rect.geometry.cy) * z / rect.geometry.focal_px, 1e-9);
}

TEST(RosMessages, CloudAndDepthAreNanWhereThereIsNoDisparity) {
  msstereo::PipelineResult r;
  r.disparity = cv::Mat(2, 3, CV_32FC1, cv::Scalar(10.0f));
  r.disparity.at<float>(0, 1) = std::numeric_limits<float>::quiet_NaN();
  r.disparity.at<float>(1, 2) = 0.0f;  // at infinity: no point
  r.sky = cv::Mat::zeros(2, 3, CV_8UC1);
  r.sky.at<uchar>(1, 0) = 255;
  r.rgb8 = cv::Mat(2, 3, CV_8UC3, cv::Scalar(1, 2, 3));
  r.ndvi = cv::Mat(2, 3, CV_32FC1, cv::Scalar(0.5f));
  r.classes = cv::Mat(2, 3, CV_8UC1, cv::Scalar(msstereo::kClassVegetation));
  msstereo::StereoGeometry g;
  g.focal_px = 100;
  g.baseline_m = 0.05;
  std_msgs::Header h;
  h.frame_id = "f";
  const auto cloud = msstereo_ros::cloudMessage(r, g, h);
  EXPECT_EQ(cloud->height, 2u);
  EXPECT_EQ(cloud->width, 3u);
  EXPECT_FALSE(cloud->is_dense);
  const auto depth = msstereo_ros::depthMessage(r, g, h);
  const float* z = reinterpret_cast<const float*>(depth->data.data());
  for (int i = 0; i < 6; ++i) {
    const float x = *reinterpret_cast<const float*>(&cloud->data[i * cloud->point_step]);
    const bool expect_point = i == 0 || i == 2 || i == 4;
    EXPECT_EQ(std::isfinite(x), expect_point) << i;
    EXPECT_EQ(std::isfinite(z[i]), expect_point) << i;
    if (expect_point) {
      EXPECT_FLOAT_EQ(z[i], 100 * 0.05 / 10.0);
    }
    // confidence is NaN: the pipeline gave none.
    const float c = *reinterpret_cast<const float*>(
        &cloud->data[i * cloud->point_step + cloud->fields[6].offset]);
    EXPECT_TRUE(std::isnan(c));
    EXPECT_EQ(cloud->data[i * cloud->point_step + cloud->fields[5].offset],
              msstereo::kClassVegetation);
  }
  std::uint32_t rgb;
  std::memcpy(&rgb, &cloud->data[cloud->fields[3].offset], 4);
  EXPECT_EQ(rgb, (3u << 16) | (2u << 8) | 1u);  // BGR (1,2,3) -> r 3 g 2 b 1
}

// The child frame's coordinates of an optical-frame point, through the transform.
cv::Vec3d toGround(const geometry_msgs::TransformStamped& t, const cv::Vec3d& p) {
  const auto& q = t.transform.rotation;
  const cv::Matx33d r = cv::Quatd(q.w, q.x, q.y, q.z).toRotMat3x3();
  const auto& o = t.transform.translation;
  return r.t() * (p - cv::Vec3d(o.x, o.y, o.z));
}

TEST(RosMessages, GroundTransformPutsThePlaneInTheXyPlane) {
  std_msgs::Header h;
  h.frame_id = "rgb_optical";
  msstereo::GroundPlane level;
  level.normal = cv::Vec3d(0, -1, 0);
  level.height_m = 0.5;
  const auto t = msstereo_ros::groundTransform(level, h, "rgb_optical_ground");
  EXPECT_EQ(t.header.frame_id, "rgb_optical");
  EXPECT_EQ(t.child_frame_id, "rgb_optical_ground");
  // A level camera: (0, h, 0) and +90 degrees about the optical x axis.
  EXPECT_NEAR(t.transform.translation.y, 0.5, 1e-12);
  EXPECT_NEAR(t.transform.rotation.x, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.transform.rotation.w, std::sqrt(0.5), 1e-12);
  const cv::Vec3d ahead = toGround(t, {0.3, 0.5, 2.0});  // on the ground, 2 m ahead, 0.3 right
  EXPECT_NEAR(ahead[0], 0.3, 1e-12);
  EXPECT_NEAR(ahead[1], 2.0, 1e-12);
  EXPECT_NEAR(ahead[2], 0.0, 1e-12);

  // Pitched down 20 degrees and rolled 5: points of the plane have z 0, the camera z = h.
  const double p = 20 * CV_PI / 180, r = 5 * CV_PI / 180;
  msstereo::GroundPlane tilted;
  tilted.normal = cv::normalize(cv::Vec3d(std::sin(r), -std::cos(p), std::sin(p)));
  tilted.height_m = 0.7;
  const auto u = msstereo_ros::groundTransform(tilted, h, "g");
  EXPECT_NEAR(toGround(u, {0, 0, 0})[2], 0.7, 1e-12);
  const cv::Vec3d n = tilted.normal;
  for (const cv::Vec3d& a : {cv::Vec3d(1, 0, 0), cv::Vec3d(0, 0, 1), cv::Vec3d(0.4, 0.2, 3)}) {
    const cv::Vec3d on_plane = -0.7 * n + (a - n * n.dot(a));  // foot point + in-plane offset
    EXPECT_NEAR(toGround(u, on_plane)[2], 0.0, 1e-12);
  }
  EXPECT_GT(toGround(u, {0, 0.7, 3})[1], 2.5);                          // forward is forward
  EXPECT_GT(toGround(u, {1, 0.7, 3})[0], toGround(u, {0, 0.7, 3})[0]);  // right is right
}

}  // namespace
