// The traversability step's files (msstereo::io): what `process` writes for a TraversabilityMap
// (picture, map_server PGM + YAML, obstacles.json, the report object) and their reader.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/traversability.hpp"

namespace msstereo {

/// A cell's value in an occupancy map, as nav_msgs/OccupancyGrid holds it and map_server reads
/// traversability.pgm: 0 free (free, grass), 100 occupied (solid), -1 unknown; vegetation_high as
/// `vegetation_high_in_map` (traversability config: occupied, free or unknown) says.
std::int8_t occupancyValue(CellClass c, const std::string& vegetation_high_in_map);

/// Contents of the files `process` writes.
struct TraversabilityFiles {
  cv::Mat picture;             ///< traversability.png: classes in colour, distance rings, legend
  cv::Mat classes;             ///< traversability_classes.png: CellClass per cell, far rows on top
  std::string pgm;             ///< traversability.pgm (binary P5, ROS map_server trinary)
  std::string map_yaml;        ///< traversability.yaml (map_server keys + the grid's geometry)
  std::string obstacles_json;  ///< obstacles.json
};
TraversabilityFiles traversabilityFiles(const TraversabilityMap& map);

/// The "traversability" object of report.json (JSON text): ground plane and fit quality, grid
/// geometry, cells per class, number of obstacles.
std::string traversabilityReportJson(const TraversabilityMap& map);

/// A traversability output read back: the class grid and its geometry, and the obstacles.
struct TraversabilityOutput {
  TraversabilityGrid grid;  ///< classes and geometry only (no statistics)
  std::vector<Obstacle> obstacles;
};
/// Reads traversability.yaml, traversability_classes.png and obstacles.json from `dir`. Throws
/// InputError naming the file and what is wrong.
TraversabilityOutput readTraversabilityOutput(const std::string& dir);

}  // namespace msstereo
