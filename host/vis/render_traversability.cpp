// Bird's-eye picture of the traversability grid: far edge on top, the camera at the bottom
// centre, 1 m distance rings, obstacle footprints outlined, a legend strip below.
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/traversability.hpp"
#include "msstereo/visualize.hpp"
#include "vis/annotation.hpp"

namespace msstereo {
namespace {

cv::Vec3b classColour(std::uint8_t c) {
  switch (static_cast<CellClass>(c)) {
    case CellClass::kFree:
      return {150, 190, 215};  // sand
    case CellClass::kGrass:
      return {90, 200, 110};  // light green
    case CellClass::kVegetationHigh:
      return {40, 110, 30};  // dark green
    case CellClass::kSolid:
      return {30, 30, 230};  // red
    default:
      return {70, 70, 70};  // grey
  }
}

}  // namespace

cv::Mat renderTraversability(const TraversabilityMap& map) {
  const TraversabilityGrid& g = map.grid;
  if (g.classes.empty() || g.classes.type() != CV_8UC1)
    throw InputError("renderTraversability: the map has no class grid");
  // About 600 px high whatever the cell size.
  const int k = std::max(1, 600 / std::max(g.rows, 1));
  const int w = g.cols * k, h = g.rows * k;
  cv::Mat img(h, w, CV_8UC3);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      img(cv::Rect(c * k, (g.rows - 1 - r) * k, k, k)) =
          classColour(g.classes.at<std::uint8_t>(r, c));
  auto px = [&](double x, double z) {
    return cv::Point(static_cast<int>(std::lround((x - g.x_min) / g.cell_size * k)),
                     static_cast<int>(std::lround(h - (z - g.z_min) / g.cell_size * k)));
  };
  const double font = detail::annotationFontScale(w);
  const cv::Point origin = px(0, 0);
  const double z_far = g.z_min + g.rows * g.cell_size;
  for (int m = 1; m <= static_cast<int>(std::ceil(std::hypot(z_far, -g.x_min))); ++m) {
    const int radius = static_cast<int>(std::lround(m / g.cell_size * k));
    cv::circle(img, origin, radius, cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
    const cv::Point label = origin + cv::Point(4, -radius + 14);
    if (label.y > 12)
      cv::putText(img, std::to_string(m) + " m", label, detail::kAnnotationFont, font,
                  cv::Scalar(255, 255, 255), detail::kAnnotationThickness, cv::LINE_AA);
  }
  for (const Obstacle& o : map.obstacles)
    cv::rectangle(img, px(o.x_min, o.z_max), px(o.x_max, o.z_min), cv::Scalar(0, 230, 255), 2);
  cv::drawMarker(img, origin, cv::Scalar(255, 255, 255), cv::MARKER_TRIANGLE_UP, 14, 2);

  // Legend strip.
  const int strip = 28;
  cv::Mat out(h + strip, w, CV_8UC3, cv::Scalar(30, 30, 30));
  img.copyTo(out(cv::Rect(0, 0, w, h)));
  int x = 6;
  for (int c = 0; c <= 4; ++c) {
    const cv::Vec3b col = classColour(static_cast<std::uint8_t>(c));
    cv::rectangle(out, cv::Rect(x, h + 8, 12, 12), cv::Scalar(col[0], col[1], col[2]), cv::FILLED);
    const std::string name = cellClassName(static_cast<CellClass>(c));
    cv::putText(out, name, cv::Point(x + 16, h + 19), detail::kAnnotationFont, font,
                cv::Scalar(230, 230, 230), detail::kAnnotationThickness, cv::LINE_AA);
    int base = 0;
    x += 16 + cv::getTextSize(name, detail::kAnnotationFont, font, 1, &base).width + 12;
  }
  return out;
}

}  // namespace msstereo
