// The traversability step in order: ground plane, grid statistics, cell classes, obstacles, and
// the image pixels of the obstacles (for the overlay).
#include <opencv2/core/utility.hpp>

#include "msstereo/traversability.hpp"
#include "traversability/ground_projection.hpp"

namespace msstereo {

const char* cellClassName(CellClass c) {
  switch (c) {
    case CellClass::kFree:
      return "free";
    case CellClass::kGrass:
      return "grass";
    case CellClass::kVegetationHigh:
      return "vegetation_high";
    case CellClass::kSolid:
      return "solid";
    default:
      return "unknown";
  }
}

TraversabilityMap computeTraversability(const cv::Mat& disparity, const cv::Mat& classes,
                                        const cv::Mat& sky, const cv::Mat& confidence,
                                        const StereoGeometry& geometry,
                                        const TraversabilityConfig& config) {
  using namespace traversability_detail;
  checkInputs("computeTraversability", disparity, &classes, sky, confidence, geometry);
  TraversabilityMap m;
  m.config = config;
  m.ground = fitGroundPlane(disparity, sky, confidence, geometry, config);
  m.grid = gridStatistics(disparity, classes, sky, confidence, geometry, m.ground, config);
  m.obstacles = findObstacles(m.grid, classifyCells(m.grid, config), config);
  m.obstacle_pixels = cv::Mat::zeros(disparity.size(), CV_8UC1);
  m.computed = true;
  if (m.obstacles.empty()) return m;
  // The pixels whose points made an obstacle: high non-vegetation points in solid cells.
  const GroundProjection proj(geometry, disparity.cols, disparity.rows, m.ground);
  const float high = static_cast<float>(config.solid_min_height);
  const auto solid = static_cast<std::uint8_t>(CellClass::kSolid);
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* d = disparity.ptr<float>(v);
      const std::uint8_t* cls = classes.ptr<std::uint8_t>(v);
      const std::uint8_t* sk = sky.empty() ? nullptr : sky.ptr<std::uint8_t>(v);
      const float* q = confidence.empty() ? nullptr : confidence.ptr<float>(v);
      std::uint8_t* out = m.obstacle_pixels.ptr<std::uint8_t>(v);
      for (int u = 0; u < disparity.cols; ++u) {
        if (cls[u] == kClassVegetation || !usable(d[u], sk, q, u, config.min_confidence)) continue;
        float x, y, z;
        proj.ground(u, v, d[u], x, y, z);
        if (y < high) continue;
        const long i = cellIndex(m.grid, x, z);
        if (i >= 0 && m.grid.classes.data[i] == solid) out[u] = 255;
      }
    }
  });
  return m;
}

}  // namespace msstereo
