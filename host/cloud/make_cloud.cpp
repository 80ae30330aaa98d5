#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void checkInputs(const char* fn, const cv::Mat& disparity, const cv::Mat& sky,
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

// The one place where disparity becomes metric points, so both clouds agree point for point.
// `colour(x, y)` returns no value for pixels that must be dropped for reasons other than
// disparity or sky (e.g. the sky class).
template <typename ColourFn>
pcl::PointCloud<pcl::PointXYZRGB> reproject(const cv::Mat& disparity, const cv::Mat& sky,
                                            const StereoGeometry& geometry, ColourFn colour) {
  const double f = geometry.focal_px;
  const double fb = f * geometry.baseline_m;
  const double cx = geometry.principalX(disparity.cols);
  const double cy = geometry.principalY(disparity.rows);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const uchar* s = sky.empty() ? nullptr : sky.ptr<uchar>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      // d <= 0 is at or beyond infinity; !(d > 0) also rejects NaN.
      if (!(d[u] > 0.0f) || !std::isfinite(d[u])) continue;
      if (s != nullptr && s[u] != 0) continue;
      const std::optional<Rgb> c = colour(u, v);
      if (!c) continue;
      const double z = fb / d[u];
      pcl::PointXYZRGB p(c->r, c->g, c->b);
      p.x = static_cast<float>((u - cx) * z / f);
      p.y = static_cast<float>((v - cy) * z / f);
      p.z = static_cast<float>(z);
      cloud.push_back(p);
    }
  }
  // push_back keeps the cloud unorganized (height 1); every point is finite by construction.
  cloud.is_dense = true;
  return cloud;
}

}  // namespace

pcl::PointCloud<pcl::PointXYZRGB> makeClassifiedCloud(const cv::Mat& disparity,
                                                      const cv::Mat& classes, const cv::Mat& sky,
                                                      const StereoGeometry& geometry) {
  checkInputs("makeClassifiedCloud", disparity, sky, geometry);
  if (classes.type() != CV_8UC1 || classes.size() != disparity.size()) {
    throw InputError("makeClassifiedCloud: class map must be CV_8UC1 of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(classes));
  }
  return reproject(disparity, sky, geometry, [&](int u, int v) -> std::optional<Rgb> {
    switch (classes.at<uchar>(v, u)) {
      case kClassVegetation:
        return Rgb{0, 255, 0};
      case kClassNonVegetation:
        return Rgb{255, 0, 0};
      case kClassSky:
        return std::nullopt;
      case kClassUnknown:
        return Rgb{128, 128, 128};
      default:
        throw InputError("makeClassifiedCloud: class map value " +
                         std::to_string(classes.at<uchar>(v, u)) + " at pixel (" +
                         std::to_string(u) + ", " + std::to_string(v) +
                         ") is not a PixelClass (0 to 3)");
    }
  });
}

pcl::PointCloud<pcl::PointXYZRGB> makeRgbCloud(const cv::Mat& disparity, const cv::Mat& rgb8,
                                               const cv::Mat& sky, const StereoGeometry& geometry) {
  checkInputs("makeRgbCloud", disparity, sky, geometry);
  if (rgb8.type() != CV_8UC3 || rgb8.size() != disparity.size()) {
    throw InputError("makeRgbCloud: image must be CV_8UC3 (BGR) of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(rgb8));
  }
  return reproject(disparity, sky, geometry, [&](int u, int v) -> std::optional<Rgb> {
    const cv::Vec3b bgr = rgb8.at<cv::Vec3b>(v, u);
    return Rgb{bgr[2], bgr[1], bgr[0]};
  });
}

}  // namespace msstereo
