// Traversability: the mower's question (where may I drive, what must I not hit) answered from the
// pipeline's disparity, NDVI classes, sky mask and confidence. Stages, one file each in
// host/traversability/: fitGroundPlane (RANSAC on the low points), gridStatistics (bird's-eye
// cells), classifyCells, findObstacles (connected, supported solid structures); the files of
// `process` come from traversabilityFiles (traversability_files.hpp, msstereo::io).
//
// Ground frame (DESIGN.md): origin on the fitted ground plane below the RGB camera, x right,
// y up (the plane's normal), z forward along the plane, metres. Cloud points stay in the camera
// optical frame (x right, y down, z forward); the plane is given in both.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// Cell classes, the values of traversability_classes.png.
enum class CellClass : std::uint8_t {
  kUnknown = 0,         ///< fewer than traversability.min_points points
  kFree = 1,            ///< bare ground or gravel: nothing above traversability.free_max_height
  kGrass = 2,           ///< vegetation (or a loose scatter) no higher than grass_max_height
  kVegetationHigh = 3,  ///< hedges, bushes: vegetation above grass_max_height; not a hazard
  kSolid = 4,           ///< part of a connected, supported non-vegetation structure
};
const char* cellClassName(CellClass c);

/// The fitted ground. Height above the ground of a camera-frame point p: normal . p + height_m.
struct GroundPlane {
  bool valid = false;
  cv::Vec3d normal{0, -1, 0};  ///< unit normal in the camera frame, pointing up (to the camera)
  double height_m = 0;         ///< camera height above the plane
  double pitch_deg = 0;        ///< optical axis below the plane, degrees (down > 0)
  double roll_deg = 0;         ///< camera x axis against the plane, degrees (right side up > 0)
  long candidates = 0;         ///< points the fit saw (low, confident, subsampled)
  long inliers = 0;            ///< of those within traversability.ground_tolerance of the plane
  double rms_m = 0;            ///< RMS distance of the inliers to the plane
  bool from_prior = false;     ///< the fit failed; the plane is the rig prior
  std::string method;          ///< "ransac", "ransac+prior" or "prior"
};

/// Per-cell statistics of the points above (or near) the ground.
struct CellStats {
  int points = 0;                ///< all points in the cell
  int vegetation = 0;            ///< points classed vegetation
  int tall_vegetation = 0;       ///< vegetation points above grass_max_height
  int high_points = 0;           ///< points at or above solid_min_height
  int high_nonveg = 0;           ///< of those, non-vegetation (or no NDVI)
  float max_height_nonveg = -1;  ///< highest non-vegetation point above the ground, m (-1: none)
  float max_height_veg = -1;     ///< highest vegetation point, m (-1: none)
  float max_height = -1;         ///< highest point of any class
  /// Occupied height bins (one bit per cell_size of height, from 0) of non-vegetation points.
  std::uint64_t nonveg_bins = 0;
  std::uint64_t veg_bins = 0;  ///< the same for vegetation points
  float confidence_sum = 0;    ///< sum of the confidences present
  int confidence_count = 0;
  float nonveg_sum_x = 0, nonveg_sum_z = 0;  ///< sums of the high non-vegetation points' x, z
  float vegetationShare() const { return points ? static_cast<float>(vegetation) / points : 0.f; }
};

/// The bird's-eye grid. Cell (row r, column c) covers x in [x_min + c s, x_min + (c+1) s) and
/// z in [z_min + r s, ...) with s = cell_size: row 0 is the nearest.
struct TraversabilityGrid {
  double cell_size = 0.05, x_min = -3, z_min = 0;
  int cols = 0, rows = 0;
  std::vector<CellStats> cells;  ///< rows * cols, row-major
  cv::Mat classes;               ///< CV_8UC1 CellClass, rows x cols
  const CellStats& at(int r, int c) const { return cells[static_cast<size_t>(r) * cols + c]; }
  double cellX(int c) const { return x_min + (c + 0.5) * cell_size; }
  double cellZ(int r) const { return z_min + (r + 0.5) * cell_size; }
};

/// One connected solid obstacle, footprint in the ground frame.
struct Obstacle {
  double x = 0, z = 0;          ///< footprint centre (mean of its high non-vegetation points)
  double width = 0, depth = 0;  ///< footprint extent along x and z (whole cells), m
  double x_min = 0, x_max = 0, z_min = 0, z_max = 0;
  double height = 0;    ///< highest non-vegetation point above the ground, m
  double distance = 0;  ///< from the origin to the footprint centre, m
  long points = 0;      ///< high non-vegetation points in its cells
  int cells = 0;
  double mean_confidence = -1;  ///< over its cells' points; -1 = no confidence given
};

/// Result of the traversability step.
struct TraversabilityMap {
  bool computed = false;
  TraversabilityConfig config;  ///< the settings it was computed with (the files need some)
  GroundPlane ground;
  TraversabilityGrid grid;
  std::vector<Obstacle> obstacles;
  cv::Mat obstacle_pixels;  ///< CV_8UC1 of the image size: 255 on pixels of a solid obstacle
};

/// RANSAC plane on low, confident points (rows below the principal point, every 4th pixel), then
/// a least-squares refit on the inliers. With traversability.rig_height_m > 0 the rig's height and
/// pitch are a prior: the fit must lie within prior_tolerance_deg / prior_tolerance_m of it, and
/// the prior is used when the fit fails. `confidence` may be empty.
GroundPlane fitGroundPlane(const cv::Mat& disparity, const cv::Mat& sky, const cv::Mat& confidence,
                           const StereoGeometry& geometry, const TraversabilityConfig& config);

/// Reprojects every valid pixel into the ground frame of `ground` and accumulates CellStats;
/// `classes` is CV_8UC1 PixelClass. The returned grid's classes are still empty.
TraversabilityGrid gridStatistics(const cv::Mat& disparity, const cv::Mat& classes,
                                  const cv::Mat& sky, const cv::Mat& confidence,
                                  const StereoGeometry& geometry, const GroundPlane& ground,
                                  const TraversabilityConfig& config);

/// Per-cell decision before connectivity. `base` (CV_8UC1 CellClass, never kSolid) is the class
/// a cell has when it is not solid; `solid` (CV_8UC1): 0 = no, 1 = candidate (enough high
/// non-vegetation points, non-vegetation share, highest of them above the canopy defined below
/// by solid_min_height), 2 = supported: also a contiguous column of
/// non-vegetation at least solid_min_column tall that starts no higher than grass_max_height and
/// whose top rises solid_min_height above the grass canopy of the cells within 15 cm (cells with
/// standing vegetation no higher than grass_max_height, their top of either NDVI class). Dry
/// grass and blossoms have the NDVI of non-vegetation and stand on the ground like a rod; what
/// tells them apart is that they do not rise above the grass they grow in.
struct CellDecision {
  cv::Mat base, solid;
};
CellDecision classifyCells(const TraversabilityGrid& grid, const TraversabilityConfig& config);

/// Connected (8-neighbour) components of candidate cells; a component with a supported cell is an
/// obstacle and its cells become kSolid in grid.classes, the others keep their base class. Fills
/// grid.classes and returns the obstacles, nearest first.
std::vector<Obstacle> findObstacles(TraversabilityGrid& grid, const CellDecision& decision,
                                    const TraversabilityConfig& config);

/// The whole step: ground, grid, classes, obstacles and the obstacle pixel mask. Throws
/// InputError for malformed inputs (types, sizes, geometry).
TraversabilityMap computeTraversability(const cv::Mat& disparity, const cv::Mat& classes,
                                        const cv::Mat& sky, const cv::Mat& confidence,
                                        const StereoGeometry& geometry,
                                        const TraversabilityConfig& config);

}  // namespace msstereo
