// Internal to host/cloud: the one place where disparity becomes metric points, shared by the PCL
// clouds (make_cloud.cpp) and the direct file writer (write_disparity_cloud.cpp), so both give the
// same points in the same order, bit for bit.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "msstereo/types.hpp"

namespace msstereo::detail {

struct Rgb {
  std::uint8_t r, g, b;
};

inline std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

/// Throws InputError (prefixed with `fn`) for a disparity, sky mask or geometry the clouds cannot
/// use.
void checkCloudInputs(const char* fn, const cv::Mat& disparity, const cv::Mat& sky,
                      const StereoGeometry& geometry);

/// Throws the InputError for a class-map value that is no PixelClass (out of line: the cold path
/// of classColour, which the writers call once per pixel).
[[noreturn]] void throwBadClass(const cv::Mat& classes, int u, int v, const char* fn);

/// Colour of a class-map pixel; no value for sky; InputError for a value that is no PixelClass.
inline std::optional<Rgb> classColour(const cv::Mat& classes, int u, int v, const char* fn) {
  switch (classes.ptr<uchar>(v)[u]) {
    case kClassVegetation:
      return Rgb{0, 255, 0};
    case kClassNonVegetation:
      return Rgb{255, 0, 0};
    case kClassSky:
      return std::nullopt;
    case kClassUnknown:
      return Rgb{128, 128, 128};
    default:
      throwBadClass(classes, u, v, fn);
  }
}

/// Whether forEachPoint makes a point of pixel u of a row: a finite d > 0 outside the sky mask
/// (`s`: the mask's row, or nullptr).
inline bool hasPoint(const float* d, const uchar* s, int u) {
  // d <= 0 is at or beyond infinity; !(d > 0) also rejects NaN.
  return d[u] > 0.0f && std::isfinite(d[u]) && (s == nullptr || s[u] == 0);
}

/// Calls emit(u, v, x, y, z, colour) for every pixel with a finite d > 0, outside the sky mask,
/// for which colour(u, v) has a value, in raster order.
template <typename ColourFn, typename EmitFn>
void forEachPoint(const cv::Mat& disparity, const cv::Mat& sky, const StereoGeometry& geometry,
                  ColourFn colour, EmitFn emit) {
  const double f = geometry.focal_px;
  const double fb = f * geometry.baseline_m;
  const double cx = geometry.principalX(disparity.cols);
  const double cy = geometry.principalY(disparity.rows);
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const uchar* s = sky.empty() ? nullptr : sky.ptr<uchar>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      if (!hasPoint(d, s, u)) continue;
      const std::optional<Rgb> c = colour(u, v);
      if (!c) continue;
      const double z = fb / d[u];
      emit(u, v, static_cast<float>((u - cx) * z / f), static_cast<float>((v - cy) * z / f),
           static_cast<float>(z), *c);
    }
  }
}

/// The number of points forEachPoint(disparity, sky, geometry, colour, ...) makes, without
/// reprojecting them: the pixels it visits and colour's answers are the same.
template <typename ColourFn>
std::size_t countPoints(const cv::Mat& disparity, const cv::Mat& sky, ColourFn colour) {
  std::size_t n = 0;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const uchar* s = sky.empty() ? nullptr : sky.ptr<uchar>(v);
    for (int u = 0; u < disparity.cols; ++u)
      if (hasPoint(d, s, u) && colour(u, v)) ++n;
  }
  return n;
}

}  // namespace msstereo::detail
