// Internal to host/traversability: the input checks and the pixel -> ground-frame projection
// shared by the stages, so the ground fit, the grid and the obstacle mask see the same points.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/traversability.hpp"

namespace msstereo::traversability_detail {

inline std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

/// Throws InputError naming `fn` for a malformed disparity, class map, sky mask or confidence.
inline void checkInputs(const char* fn, const cv::Mat& disparity, const cv::Mat* classes,
                        const cv::Mat& sky, const cv::Mat& confidence,
                        const StereoGeometry& geometry) {
  const std::string p = std::string(fn) + ": ";
  if (disparity.empty() || disparity.type() != CV_32FC1)
    throw InputError(p + "disparity must be a non-empty CV_32FC1 image");
  if (classes && (classes->type() != CV_8UC1 || classes->size() != disparity.size()))
    throw InputError(p + "class map must be CV_8UC1 of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(*classes));
  if (!sky.empty() && (sky.type() != CV_8UC1 || sky.size() != disparity.size()))
    throw InputError(p + "sky mask must be empty or CV_8UC1 of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(sky));
  if (!confidence.empty() &&
      (confidence.type() != CV_32FC1 || confidence.size() != disparity.size()))
    throw InputError(p + "confidence must be empty or CV_32FC1 of the disparity's size " +
                     sizeText(disparity) + ", got " + sizeText(confidence));
  if (!(geometry.focal_px > 0) || !std::isfinite(geometry.focal_px))
    throw InputError(p + "focal length must be positive");
  if (!(geometry.baseline_m > 0) || !std::isfinite(geometry.baseline_m))
    throw InputError(p + "baseline must be positive");
}

/// The ground frame's x (right) and z (forward) axes in the camera frame, for the plane normal
/// `n` (its y axis): z is the optical axis with its normal part removed, x = z cross y, which in
/// this left-handed frame (x right, y up, z forward) points to the camera's right.
inline void groundAxes(const cv::Vec3d& n, cv::Vec3d& ex, cv::Vec3d& ez) {
  ez = cv::Vec3d(0, 0, 1) - n * n[2];
  ez = ez / cv::norm(ez);
  ex = ez.cross(n);
}

/// Pixel (u, v) with disparity d to camera-frame point, and to ground-frame (x, y, z) of a
/// plane. Per-column and per-row terms are precomputed, so a pixel costs a few multiply-adds.
class GroundProjection {
 public:
  GroundProjection(const StereoGeometry& g, int width, int height, const GroundPlane& plane)
      : fb_(g.focal_px * g.baseline_m), h_(plane.height_m) {
    const double cx = g.principalX(width), cy = g.principalY(height), f = g.focal_px;
    const cv::Vec3d n = plane.normal;
    cv::Vec3d ex, ez;
    groundAxes(n, ex, ez);
    col_.resize(width);
    row_.resize(height);
    for (int u = 0; u < width; ++u) {
      const double xn = (u - cx) / f;
      col_[u] = {static_cast<float>(ex[0] * xn), static_cast<float>(n[0] * xn),
                 static_cast<float>(ez[0] * xn)};
    }
    for (int v = 0; v < height; ++v) {
      const double yn = (v - cy) / f;
      row_[v] = {static_cast<float>(ex[1] * yn + ex[2]), static_cast<float>(n[1] * yn + n[2]),
                 static_cast<float>(ez[1] * yn + ez[2])};
    }
  }
  /// Ground-frame point of pixel (u, v) with disparity d > 0.
  void ground(int u, int v, float d, float& x, float& y, float& z) const {
    const float depth = static_cast<float>(fb_) / d;
    const cv::Vec3f& c = col_[u];
    const cv::Vec3f& r = row_[v];
    x = depth * (c[0] + r[0]);
    y = depth * (c[1] + r[1]) + static_cast<float>(h_);
    z = depth * (c[2] + r[2]);
  }

 private:
  double fb_, h_;
  std::vector<cv::Vec3f> col_, row_;
};

/// Whether the pixel's point takes part: a finite positive disparity, not sky, confident enough.
inline bool usable(float d, const std::uint8_t* sky, const float* conf, int u,
                   double min_confidence) {
  if (!(d > 0.f) || !std::isfinite(d)) return false;
  if (sky && sky[u]) return false;
  if (conf && min_confidence > 0 && !(conf[u] >= min_confidence)) return false;
  return true;
}

/// Cell of a ground-frame point, or -1 outside the grid.
inline long cellIndex(const TraversabilityGrid& g, float x, float z) {
  const double c = std::floor((x - g.x_min) / g.cell_size);
  const double r = std::floor((z - g.z_min) / g.cell_size);
  if (!(c >= 0 && r >= 0 && c < g.cols && r < g.rows)) return -1;  // NaN too
  return static_cast<long>(r) * g.cols + static_cast<long>(c);
}

/// Points further below the ground than this are matching errors, not terrain.
constexpr float kMaxBelowGround = 0.3f;

}  // namespace msstereo::traversability_detail
