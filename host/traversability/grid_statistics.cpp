// Bird's-eye statistics: every usable pixel becomes a ground-frame point and is counted in its
// cell. One pass over the image with a precomputed projection (ground_projection.hpp).
#include <algorithm>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <vector>

#include "msstereo/traversability.hpp"
#include "traversability/ground_projection.hpp"

namespace msstereo {

TraversabilityGrid gridStatistics(const cv::Mat& disparity, const cv::Mat& classes,
                                  const cv::Mat& sky, const cv::Mat& confidence,
                                  const StereoGeometry& geometry, const GroundPlane& ground,
                                  const TraversabilityConfig& config) {
  using namespace traversability_detail;
  checkInputs("gridStatistics", disparity, &classes, sky, confidence, geometry);
  TraversabilityGrid g;
  g.cell_size = config.cell_size;
  g.x_min = -config.lateral_extent;
  g.z_min = config.range_min;
  g.cols = static_cast<int>(std::lround(2 * config.lateral_extent / config.cell_size));
  g.rows = static_cast<int>(std::lround((config.range_max - config.range_min) / config.cell_size));
  g.cells.assign(static_cast<size_t>(g.rows) * g.cols, CellStats{});
  if (!ground.valid) return g;  // no ground, no heights: every cell stays unknown

  const GroundProjection proj(geometry, disparity.cols, disparity.rows, ground);
  const float s = static_cast<float>(config.cell_size);
  const float high = static_cast<float>(config.solid_min_height);
  const float grass = static_cast<float>(config.grass_max_height);
  // Fixed bands of rows, each into its own grid, merged in band order: the result does not
  // depend on the number of threads (float sums are added in the same order).
  constexpr int kBands = 8;
  std::vector<std::vector<CellStats>> partial(kBands);
  cv::parallel_for_(cv::Range(0, kBands), [&](const cv::Range& bands) {
    for (int b = bands.start; b < bands.end; ++b) {
      std::vector<CellStats>& cells = partial[b];
      cells.assign(g.cells.size(), CellStats{});
      const int v0 = disparity.rows * b / kBands, v1 = disparity.rows * (b + 1) / kBands;
      for (int v = v0; v < v1; ++v) {
        const float* d = disparity.ptr<float>(v);
        const std::uint8_t* cls = classes.ptr<std::uint8_t>(v);
        const std::uint8_t* sk = sky.empty() ? nullptr : sky.ptr<std::uint8_t>(v);
        const float* q = confidence.empty() ? nullptr : confidence.ptr<float>(v);
        for (int u = 0; u < disparity.cols; ++u) {
          if (!usable(d[u], sk, q, u, config.min_confidence)) continue;
          float x, y, z;
          proj.ground(u, v, d[u], x, y, z);
          if (y < -kMaxBelowGround) continue;
          const long i = cellIndex(g, x, z);
          if (i < 0) continue;
          CellStats& c = cells[i];
          ++c.points;
          c.max_height = std::max(c.max_height, y);
          if (q && std::isfinite(q[u])) c.confidence_sum += q[u], ++c.confidence_count;
          // Vegetation only by NDVI; a pixel without NDVI counts as non-vegetation (a dark thing
          // standing up is an obstacle until shown otherwise).
          if (cls[u] == kClassVegetation) {
            ++c.vegetation;
            c.max_height_veg = std::max(c.max_height_veg, y);
            if (y >= 0) c.veg_bins |= std::uint64_t{1} << std::min(63, static_cast<int>(y / s));
            c.tall_vegetation += y > grass;
            c.high_points += y >= high;
            continue;
          }
          c.max_height_nonveg = std::max(c.max_height_nonveg, y);
          if (y >= 0) c.nonveg_bins |= std::uint64_t{1} << std::min(63, static_cast<int>(y / s));
          if (y >= high) {
            ++c.high_points;
            ++c.high_nonveg;
            c.nonveg_sum_x += x;
            c.nonveg_sum_z += z;
          }
        }
      }
    }
  });
  for (const std::vector<CellStats>& cells : partial)
    for (size_t i = 0; i < cells.size(); ++i) {
      const CellStats& a = cells[i];
      if (a.points == 0) continue;
      CellStats& c = g.cells[i];
      c.points += a.points;
      c.vegetation += a.vegetation;
      c.tall_vegetation += a.tall_vegetation;
      c.high_points += a.high_points;
      c.high_nonveg += a.high_nonveg;
      c.max_height_nonveg = std::max(c.max_height_nonveg, a.max_height_nonveg);
      c.max_height_veg = std::max(c.max_height_veg, a.max_height_veg);
      c.max_height = std::max(c.max_height, a.max_height);
      c.nonveg_bins |= a.nonveg_bins;
      c.veg_bins |= a.veg_bins;
      c.confidence_sum += a.confidence_sum;
      c.confidence_count += a.confidence_count;
      c.nonveg_sum_x += a.nonveg_sum_x;
      c.nonveg_sum_z += a.nonveg_sum_z;
    }
  return g;
}

}  // namespace msstereo
