#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "cloud/reproject.hpp"
#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace detail {

void checkCloudInputs(const char* fn, const cv::Mat& disparity, const cv::Mat& sky,
                      const StereoGeometry& geometry) {
  const std::string prefix = std::string(fn) + ": ";
  if (disparity.empty() || disparity.type() != CV_32FC1) {
    throw InputError(prefix + "disparity must be a non-empty CV_32FC1 image");
  }
  if (!sky.empty() && (sky.type() != CV_8UC1 || sky.size() != disparity.size())) {
    throw InputError(prefix + "sky mask must be empty or CV_8UC1 of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(sky));
  }
  if (!(geometry.focal_px > 0.0) || !std::isfinite(geometry.focal_px)) {
    throw InputError(prefix + "focal length must be positive, got " +
                     std::to_string(geometry.focal_px));
  }
  if (!(geometry.baseline_m > 0.0) || !std::isfinite(geometry.baseline_m)) {
    throw InputError(prefix + "baseline must be positive, got " +
                     std::to_string(geometry.baseline_m));
  }
}

void throwBadClass(const cv::Mat& classes, int u, int v, const char* fn) {
  throw InputError(std::string(fn) + ": class map value " +
                   std::to_string(classes.at<uchar>(v, u)) + " at pixel (" + std::to_string(u) +
                   ", " + std::to_string(v) + ") is not a PixelClass (0 to 3)");
}

}  // namespace detail

namespace {

template <typename ColourFn>
pcl::PointCloud<pcl::PointXYZRGB> reproject(const cv::Mat& disparity, const cv::Mat& sky,
                                            const StereoGeometry& geometry, ColourFn colour) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  detail::forEachPoint(disparity, sky, geometry, colour,
                       [&](int, int, float x, float y, float z, const detail::Rgb& c) {
                         pcl::PointXYZRGB p(c.r, c.g, c.b);
                         p.x = x;
                         p.y = y;
                         p.z = z;
                         cloud.push_back(p);
                       });
  // push_back keeps the cloud unorganized (height 1); every point is finite by construction.
  cloud.is_dense = true;
  return cloud;
}

}  // namespace

pcl::PointCloud<pcl::PointXYZRGB> makeClassifiedCloud(const cv::Mat& disparity,
                                                      const cv::Mat& classes, const cv::Mat& sky,
                                                      const StereoGeometry& geometry) {
  detail::checkCloudInputs("makeClassifiedCloud", disparity, sky, geometry);
  if (classes.type() != CV_8UC1 || classes.size() != disparity.size()) {
    throw InputError("makeClassifiedCloud: class map must be CV_8UC1 of the disparity's size " +
                     detail::sizeText(disparity) + ", got " + detail::sizeText(classes));
  }
  return reproject(disparity, sky, geometry, [&](int u, int v) {
    return detail::classColour(classes, u, v, "makeClassifiedCloud");
  });
}

pcl::PointCloud<pcl::PointXYZRGB> makeRgbCloud(const cv::Mat& disparity, const cv::Mat& rgb8,
                                               const cv::Mat& sky, const StereoGeometry& geometry) {
  detail::checkCloudInputs("makeRgbCloud", disparity, sky, geometry);
  if (rgb8.type() != CV_8UC3 || rgb8.size() != disparity.size()) {
    throw InputError("makeRgbCloud: image must be CV_8UC3 (BGR) of the disparity's size " +
                     detail::sizeText(disparity) + ", got " + detail::sizeText(rgb8));
  }
  return reproject(disparity, sky, geometry, [&](int u, int v) -> std::optional<detail::Rgb> {
    const cv::Vec3b bgr = rgb8.at<cv::Vec3b>(v, u);
    return detail::Rgb{bgr[2], bgr[1], bgr[0]};
  });
}

}  // namespace msstereo
