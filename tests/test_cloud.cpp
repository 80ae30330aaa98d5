#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <unistd.h>
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace fs = std::filesystem;
using msstereo::InputError;
using msstereo::StereoGeometry;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

StereoGeometry geometry(double f, double b, double cx = -1, double cy = -1) {
  StereoGeometry g;
  g.focal_px = f;
  g.baseline_m = b;
  g.cx = cx;
  g.cy = cy;
  return g;
}

// Every point's position and colour equal, in order.
void expectSamePoints(const pcl::PointCloud<pcl::PointXYZRGB>& back,
                      const pcl::PointCloud<pcl::PointXYZRGB>& want) {
  ASSERT_EQ(back.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(back[i].x, want[i].x) << i;
    EXPECT_EQ(back[i].y, want[i].y) << i;
    EXPECT_EQ(back[i].z, want[i].z) << i;
    EXPECT_EQ(back[i].r, want[i].r) << i;
    EXPECT_EQ(back[i].g, want[i].g) << i;
    EXPECT_EQ(back[i].b, want[i].b) << i;
  }
}

void expectColour(const pcl::PointXYZRGB& p, int r, int g, int b) {
  EXPECT_EQ(p.r, r);
  EXPECT_EQ(p.g, g);
  EXPECT_EQ(p.b, b);
}

}  // namespace

TEST(CloudReprojection, HandComputedPointWithCentredPrincipalPoint) {
  // 5x3 image: centre (2, 1). Pixel (u=4, v=0), d = 20, f = 1000 px, B = 0.1 m:
  // z = 1000 * 0.1 / 20 = 5 m, x = (4 - 2) * 5 / 1000 = 0.01 m, y = (0 - 1) * 5 / 1000 = -0.005 m.
  cv::Mat d(3, 5, CV_32FC1, cv::Scalar(kNaN));
  d.at<float>(0, 4) = 20.0f;
  const cv::Mat rgb(3, 5, CV_8UC3, cv::Scalar(1, 2, 3));
  const auto cloud = msstereo::makeRgbCloud(d, rgb, cv::Mat(), geometry(1000, 0.1));
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_FLOAT_EQ(cloud[0].z, 5.0f);
  EXPECT_FLOAT_EQ(cloud[0].x, 0.01f);
  EXPECT_FLOAT_EQ(cloud[0].y, -0.005f);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_TRUE(cloud.is_dense);
}

TEST(CloudReprojection, HandComputedPointWithExplicitPrincipalPoint) {
  // cx = 1.5, cy = 0.5; pixel (u=0, v=2), d = 8, f = 800, B = 0.05:
  // z = 40 / 8 = 5, x = (0 - 1.5) * 5 / 800 = -0.009375, y = (2 - 0.5) * 5 / 800 = 0.009375.
  cv::Mat d(3, 4, CV_32FC1, cv::Scalar(kNaN));
  d.at<float>(2, 0) = 8.0f;
  const cv::Mat classes(3, 4, CV_8UC1, cv::Scalar(msstereo::kClassVegetation));
  const auto cloud =
      msstereo::makeClassifiedCloud(d, classes, cv::Mat(), geometry(800, 0.05, 1.5, 0.5));
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_FLOAT_EQ(cloud[0].z, 5.0f);
  EXPECT_FLOAT_EQ(cloud[0].x, -0.009375f);
  EXPECT_FLOAT_EQ(cloud[0].y, 0.009375f);
}

TEST(CloudReprojection, DropsInvalidNonPositiveAndSkyPixels) {
  cv::Mat d(2, 4, CV_32FC1, cv::Scalar(10));
  d.at<float>(0, 0) = kNaN;
  d.at<float>(0, 1) = 0.0f;
  d.at<float>(0, 2) = -2.0f;
  d.at<float>(0, 3) = std::numeric_limits<float>::infinity();
  cv::Mat sky(2, 4, CV_8UC1, cv::Scalar(0));
  sky.at<uchar>(1, 0) = 255;
  cv::Mat classes(2, 4, CV_8UC1, cv::Scalar(msstereo::kClassNonVegetation));
  classes.at<uchar>(1, 1) = msstereo::kClassSky;
  const cv::Mat rgb(2, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto g = geometry(100, 1);

  const auto classified = msstereo::makeClassifiedCloud(d, classes, sky, g);
  EXPECT_EQ(classified.size(), 2u) << "only (2,1) and (3,1) remain";
  for (const auto& p : classified) {
    EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    EXPECT_FLOAT_EQ(p.z, 10.0f);
  }
  const auto coloured = msstereo::makeRgbCloud(d, rgb, sky, g);
  EXPECT_EQ(coloured.size(), 3u) << "the sky class does not apply to the RGB cloud";
  EXPECT_EQ(msstereo::makeRgbCloud(d, rgb, cv::Mat(), g).size(), 4u) << "empty mask = no sky";
}

TEST(CloudClassified, ColoursByClass) {
  const cv::Mat d(1, 3, CV_32FC1, cv::Scalar(4));
  cv::Mat classes(1, 3, CV_8UC1);
  classes.at<uchar>(0, 0) = msstereo::kClassVegetation;
  classes.at<uchar>(0, 1) = msstereo::kClassNonVegetation;
  classes.at<uchar>(0, 2) = msstereo::kClassUnknown;
  const auto cloud = msstereo::makeClassifiedCloud(d, classes, cv::Mat(), geometry(10, 1));
  ASSERT_EQ(cloud.size(), 3u);
  // Row-major order: the point of pixel u has x increasing with u.
  EXPECT_LT(cloud[0].x, cloud[1].x);
  expectColour(cloud[0], 0, 255, 0);
  expectColour(cloud[1], 255, 0, 0);
  expectColour(cloud[2], 128, 128, 128);
}

TEST(CloudRgb, ColoursComeFromTheBgrImage) {
  const cv::Mat d(1, 2, CV_32FC1, cv::Scalar(4));
  cv::Mat rgb(1, 2, CV_8UC3);
  rgb.at<cv::Vec3b>(0, 0) = cv::Vec3b(10, 20, 30);  // B G R
  rgb.at<cv::Vec3b>(0, 1) = cv::Vec3b(200, 0, 7);
  const auto cloud = msstereo::makeRgbCloud(d, rgb, cv::Mat(), geometry(10, 1));
  ASSERT_EQ(cloud.size(), 2u);
  expectColour(cloud[0], 30, 20, 10);
  expectColour(cloud[1], 7, 0, 200);
}

TEST(CloudInputs, RejectsMismatchedOrBadInputs) {
  const cv::Mat d(3, 4, CV_32FC1, cv::Scalar(1));
  const cv::Mat classes(3, 4, CV_8UC1, cv::Scalar(0));
  const cv::Mat rgb(3, 4, CV_8UC3, cv::Scalar(0));
  const auto g = geometry(100, 0.1);
  EXPECT_THROW(msstereo::makeRgbCloud(d, cv::Mat(3, 5, CV_8UC3), cv::Mat(), g), InputError);
  EXPECT_THROW(msstereo::makeRgbCloud(d, rgb, cv::Mat(2, 4, CV_8UC1), g), InputError);
  EXPECT_THROW(msstereo::makeClassifiedCloud(d, cv::Mat(3, 4, CV_16UC1), cv::Mat(), g), InputError);
  EXPECT_THROW(msstereo::makeClassifiedCloud(cv::Mat(3, 4, CV_64FC1), classes, cv::Mat(), g),
               InputError);
  EXPECT_THROW(msstereo::makeRgbCloud(d, rgb, cv::Mat(), geometry(0, 0.1)), InputError);
  EXPECT_THROW(msstereo::makeRgbCloud(d, rgb, cv::Mat(), geometry(100, -1)), InputError);
  EXPECT_THROW(
      msstereo::makeClassifiedCloud(d, cv::Mat(3, 4, CV_8UC1, cv::Scalar(9)), cv::Mat(), g),
      InputError);
}

class CloudFiles : public msstereo::test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    cv::Mat d(3, 17, CV_32FC1);
    cv::randu(d, 0.5, 60.0);
    d.at<float>(1, 1) = kNaN;
    cv::Mat rgb(3, 17, CV_8UC3);
    cv::randu(rgb, 0, 256);
    cloud_ = msstereo::makeRgbCloud(d, rgb, cv::Mat(), StereoGeometry());
  }
  std::set<std::string> listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }

  void expectSameCloud(const pcl::PointCloud<pcl::PointXYZRGB>& back) const {
    expectSamePoints(back, cloud_);
  }

  pcl::PointCloud<pcl::PointXYZRGB> cloud_;
};

TEST_F(CloudFiles, PcdReadsBackEqualAndLeavesNoTemporary) {
  ASSERT_EQ(cloud_.size(), 50u);
  const std::string file = (dir_ / "cloud.pcd").string();
  msstereo::writeCloudPcd(file, cloud_);
  pcl::PointCloud<pcl::PointXYZRGB> back;
  ASSERT_EQ(pcl::io::loadPCDFile(file, back), 0);
  expectSameCloud(back);
  EXPECT_EQ(listing(), std::set<std::string>{"cloud.pcd"});
}

TEST_F(CloudFiles, PlyReadsBackEqualAndLeavesNoTemporary) {
  const std::string file = (dir_ / "cloud.ply").string();
  msstereo::writeCloudPly(file, cloud_);
  pcl::PointCloud<pcl::PointXYZRGB> back;
  ASSERT_EQ(pcl::io::loadPLYFile(file, back), 0);
  expectSameCloud(back);
  EXPECT_EQ(listing(), std::set<std::string>{"cloud.ply"});
}

TEST_F(CloudFiles, OverwritesExistingFile) {
  const std::string file = (dir_ / "cloud.pcd").string();
  pcl::PointCloud<pcl::PointXYZRGB> small;
  small.push_back(pcl::PointXYZRGB(std::uint8_t{1}, std::uint8_t{2}, std::uint8_t{3}));
  msstereo::writeCloudPcd(file, small);
  msstereo::writeCloudPcd(file, cloud_);
  pcl::PointCloud<pcl::PointXYZRGB> back;
  ASSERT_EQ(pcl::io::loadPCDFile(file, back), 0);
  expectSameCloud(back);
  EXPECT_EQ(listing(), std::set<std::string>{"cloud.pcd"});
}

TEST_F(CloudFiles, UnwritableLocationThrowsNamingFile) {
  for (const std::string name : {"missing/cloud.pcd", "missing/cloud.ply"}) {
    const std::string file = (dir_ / name).string();
    try {
      if (name.substr(name.size() - 3) == "pcd") {
        msstereo::writeCloudPcd(file, cloud_);
      } else {
        msstereo::writeCloudPly(file, cloud_);
      }
      ADD_FAILURE() << "expected InputError for " << file;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(CloudFiles, EmptyCloudWritesReadableFiles) {
  // An all-sky scene yields no points; the files must still be valid, not an error.
  const pcl::PointCloud<pcl::PointXYZRGB> empty;
  const std::string pcd = (dir_ / "empty.pcd").string();
  const std::string ply = (dir_ / "empty.ply").string();
  msstereo::writeCloudPcd(pcd, empty);
  msstereo::writeCloudPly(ply, empty);
  // Read as PCLPointCloud2: PCL's typed conversion indexes element 0 of an empty cloud, which
  // the sanitizer build rejects.
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(pcd, blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
  blob = pcl::PCLPointCloud2();
  ASSERT_EQ(pcl::io::loadPLYFile(ply, blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
  std::vector<std::string> fields;
  for (const auto& f : blob.fields) fields.push_back(f.name);
  EXPECT_NE(std::find(fields.begin(), fields.end(), "x"), fields.end());
  EXPECT_EQ(listing(), (std::set<std::string>{"empty.pcd", "empty.ply"}));
}

// ---- Clouds written straight from the disparity (DisparityCloud) ----------------------------

namespace {

// A field of a PCLPointCloud2 as floats, one per point.
std::vector<float> floatField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  std::vector<float> out;
  for (const auto& f : blob.fields) {
    if (f.name != name) continue;
    EXPECT_EQ(f.datatype, pcl::PCLPointField::FLOAT32) << name;
    for (std::size_t i = 0; i < std::size_t(blob.width) * blob.height; ++i) {
      float v;
      std::memcpy(&v, &blob.data[i * blob.point_step + f.offset], sizeof v);
      out.push_back(v);
    }
  }
  return out;
}

class DirectCloudFiles : public msstereo::test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const cv::Size size(23, 7);
    cloud_.disparity.create(size, CV_32FC1);
    cv::randu(cloud_.disparity, -2.0, 60.0);  // some d <= 0: no point
    cloud_.disparity.at<float>(1, 1) = kNaN;
    cv::Mat rgb(size, CV_8UC3);
    cv::randu(rgb, 0, 256);
    rgb_ = rgb;
    classes_.create(size, CV_8UC1);
    cv::randu(classes_, 0, 4);  // every PixelClass, the sky class included
    cloud_.sky = cv::Mat(size, CV_8UC1, cv::Scalar(0));
    cloud_.sky.at<uchar>(3, 5) = 255;
    cloud_.confidence.create(size, CV_32FC1);
    cv::randu(cloud_.confidence, 0.0, 1.0);
    cloud_.geometry = geometry(900, 0.05, 10.5, 3.0);
  }

  // PCL's typed reading gives makeXCloud's points; the confidence field holds each point's pixel
  // value (or NaN when the cloud has none).
  template <typename LoadFn>
  void expectReadsBack(const std::string& file, const pcl::PointCloud<pcl::PointXYZRGB>& want,
                       const cv::Mat& confidence, LoadFn load) {
    pcl::PointCloud<pcl::PointXYZRGB> back;
    ASSERT_EQ(load(file, back), 0) << file;
    expectSamePoints(back, want);
    pcl::PCLPointCloud2 blob;
    ASSERT_EQ(load(file, blob), 0);
    const std::vector<float> conf = floatField(blob, "confidence");
    ASSERT_EQ(conf.size(), want.size()) << file << ": no confidence field";
    // The points' pixels in raster order: reproject each point's z back to its disparity.
    std::vector<float> expected;
    for (int v = 0; v < cloud_.disparity.rows; ++v)
      for (int u = 0; u < cloud_.disparity.cols; ++u) {
        const float d = cloud_.disparity.at<float>(v, u);
        const bool sky = cloud_.sky.at<uchar>(v, u) != 0;
        const bool sky_class =
            cloud_.colour.type() == CV_8UC1 && cloud_.colour.at<uchar>(v, u) == msstereo::kClassSky;
        if (!(d > 0) || sky || sky_class) continue;
        expected.push_back(confidence.empty() ? kNaN : confidence.at<float>(v, u));
      }
    ASSERT_EQ(expected.size(), conf.size());
    for (std::size_t i = 0; i < conf.size(); ++i) {
      if (std::isnan(expected[i]))
        EXPECT_TRUE(std::isnan(conf[i])) << i;
      else
        EXPECT_EQ(conf[i], expected[i]) << i;
    }
  }

  msstereo::DisparityCloud cloud_;
  cv::Mat rgb_, classes_;
};

}  // namespace

TEST_F(DirectCloudFiles, PcdAndPlyReadBackAsMakeCloudWithConfidence) {
  const auto pcd = [](const std::string& f, auto& c) { return pcl::io::loadPCDFile(f, c); };
  const auto ply = [](const std::string& f, auto& c) { return pcl::io::loadPLYFile(f, c); };
  for (const bool with_confidence : {true, false}) {
    msstereo::DisparityCloud c = cloud_;
    if (!with_confidence) c.confidence = cv::Mat();
    c.colour = rgb_;
    cloud_.colour = rgb_;
    const auto rgb_cloud = msstereo::makeRgbCloud(c.disparity, rgb_, c.sky, c.geometry);
    msstereo::writeCloudPcd(path("rgb.pcd"), c);
    msstereo::writeCloudPly(path("rgb.ply"), c);
    expectReadsBack(path("rgb.pcd"), rgb_cloud, c.confidence, pcd);
    expectReadsBack(path("rgb.ply"), rgb_cloud, c.confidence, ply);

    c.colour = classes_;
    cloud_.colour = classes_;
    const auto class_cloud =
        msstereo::makeClassifiedCloud(c.disparity, classes_, c.sky, c.geometry);
    ASSERT_LT(class_cloud.size(), rgb_cloud.size()) << "the sky class must remove points";
    msstereo::writeCloudPcd(path("classes.pcd"), c);
    msstereo::writeCloudPly(path("classes.ply"), c);
    expectReadsBack(path("classes.pcd"), class_cloud, c.confidence, pcd);
    expectReadsBack(path("classes.ply"), class_cloud, c.confidence, ply);
  }
}

TEST_F(DirectCloudFiles, EmptyCloudIsReadable) {
  msstereo::DisparityCloud c = cloud_;
  c.colour = rgb_;
  c.disparity.setTo(kNaN);
  msstereo::writeCloudPcd(path("e.pcd"), c);
  msstereo::writeCloudPly(path("e.ply"), c);
  for (const std::string f : {"e.pcd", "e.ply"}) {
    pcl::PCLPointCloud2 blob;
    const int rc =
        f == "e.pcd" ? pcl::io::loadPCDFile(path(f), blob) : pcl::io::loadPLYFile(path(f), blob);
    ASSERT_EQ(rc, 0) << f;
    EXPECT_EQ(blob.width * blob.height, 0u) << f;
  }
}

TEST_F(DirectCloudFiles, BadInputsThrowAndWriteNothing) {
  msstereo::DisparityCloud c = cloud_;
  c.colour = rgb_;
  c.confidence = cv::Mat(3, 3, CV_32FC1, cv::Scalar(0.5));
  EXPECT_THROW(msstereo::writeCloudPcd(path("a.pcd"), c), InputError);
  c.confidence = cv::Mat();
  c.colour = cv::Mat(7, 23, CV_16UC1);
  EXPECT_THROW(msstereo::writeCloudPly(path("a.ply"), c), InputError);
  c.colour = classes_.clone();
  c.colour.at<uchar>(6, 22) = 9;  // no PixelClass: found while counting, before any file
  c.disparity.at<float>(6, 22) = 5.f;
  c.sky.at<uchar>(6, 22) = 0;
  EXPECT_THROW(msstereo::writeCloudPcd(path("a.pcd"), c), InputError);
  EXPECT_TRUE(fs::is_empty(dir_));
}
