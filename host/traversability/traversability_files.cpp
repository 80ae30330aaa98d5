// The contents of the traversability files of `process`: the ROS map_server pair (trinary PGM
// and its YAML), the class grid, obstacles.json, the picture, and the report.json section.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"
#include "msstereo/visualize.hpp"

namespace msstereo {
namespace {

// map_server's trinary convention (the values map_saver writes): p = (255 - v) / 255 above
// occupied_thresh 0.65 is occupied (100), below free_thresh 0.196 free (0), else unknown (-1).
std::uint8_t pgmValue(CellClass c, const std::string& vegetation_high) {
  switch (occupancyValue(c, vegetation_high)) {
    case 0:
      return 254;
    case 100:
      return 0;
    default:
      return 205;
  }
}

nlohmann::json confidenceJson(double c) {
  return c < 0 ? nlohmann::json(nullptr) : nlohmann::json(c);
}

}  // namespace

std::int8_t occupancyValue(CellClass c, const std::string& vegetation_high_in_map) {
  switch (c) {
    case CellClass::kFree:
    case CellClass::kGrass:
      return 0;
    case CellClass::kSolid:
      return 100;
    case CellClass::kVegetationHigh:
      return vegetation_high_in_map == "free" ? 0 : vegetation_high_in_map == "unknown" ? -1 : 100;
    default:
      return -1;
  }
}

TraversabilityFiles traversabilityFiles(const TraversabilityMap& map) {
  const TraversabilityConfig& config = map.config;
  const TraversabilityGrid& g = map.grid;
  TraversabilityFiles f;
  // Images have the far edge on top (map_server: the first row is the largest map y).
  cv::flip(g.classes, f.classes, 0);
  std::string pgm = "P5\n# msstereo traversability: 254 free/grass, 0 solid, 205 unknown\n" +
                    std::to_string(g.cols) + " " + std::to_string(g.rows) + "\n255\n";
  const size_t header = pgm.size();
  pgm.resize(header + static_cast<size_t>(g.rows) * g.cols);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      pgm[header + static_cast<size_t>(r) * g.cols + c] = static_cast<char>(pgmValue(
          static_cast<CellClass>(f.classes.at<std::uint8_t>(r, c)), config.vegetation_high_in_map));
  f.pgm = std::move(pgm);

  std::ostringstream y;
  y.precision(10);
  y << "# ROS map_server map of msstereo's traversability grid. Map frame = the ground frame seen\n"
       "# from above: map x = ground x (right), map y = ground z (forward), map z = up; origin is\n"
       "# the lower-left cell's corner. Trinary: 254 free or grass, 0 solid, 205 unknown;\n"
       "# vegetation_high as msstereo.vegetation_high_in_map says.\n"
    << "image: traversability.pgm\nmode: trinary\nresolution: " << g.cell_size << "\norigin: ["
    << g.x_min << ", " << g.z_min << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
    << "free_thresh: 0.196\nmsstereo:\n  classes_image: traversability_classes.png\n"
    << "  classes: {0: unknown, 1: free, 2: grass, 3: vegetation_high, 4: solid}\n"
    << "  cell_size: " << g.cell_size << "\n  x_min: " << g.x_min << "\n  z_min: " << g.z_min
    << "\n  cols: " << g.cols << "\n  rows: " << g.rows
    << "\n  vegetation_high_in_map: " << config.vegetation_high_in_map << "\n";
  f.map_yaml = y.str();

  nlohmann::json obs = nlohmann::json::array();
  for (const Obstacle& o : map.obstacles)
    obs.push_back({{"x", o.x},
                   {"z", o.z},
                   {"width", o.width},
                   {"depth", o.depth},
                   {"height", o.height},
                   {"distance", o.distance},
                   {"points", o.points},
                   {"cells", o.cells},
                   {"mean_confidence", confidenceJson(o.mean_confidence)},
                   {"x_min", o.x_min},
                   {"x_max", o.x_max},
                   {"z_min", o.z_min},
                   {"z_max", o.z_max}});
  const nlohmann::json doc = {
      {"frame", "ground: origin on the ground below the RGB camera, x right, y up, z forward, m"},
      {"obstacles", obs}};
  f.obstacles_json = doc.dump(2) + "\n";
  f.picture = renderTraversability(map);
  return f;
}

std::string traversabilityReportJson(const TraversabilityMap& map) {
  const TraversabilityGrid& g = map.grid;

  const GroundPlane& gp = map.ground;
  long counts[5] = {0, 0, 0, 0, 0};
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) ++counts[std::min<int>(4, g.classes.at<std::uint8_t>(r, c))];
  nlohmann::json cells = nlohmann::json::object();
  for (int k = 0; k < 5; ++k) cells[cellClassName(static_cast<CellClass>(k))] = counts[k];
  const nlohmann::json report = {
      {"ground",
       {{"valid", gp.valid},
        {"method", gp.method},
        {"normal_camera_frame", {gp.normal[0], gp.normal[1], gp.normal[2]}},
        {"camera_height_m", gp.height_m},
        {"pitch_deg", gp.pitch_deg},
        {"roll_deg", gp.roll_deg},
        {"candidates", gp.candidates},
        {"inliers", gp.inliers},
        {"inlier_share", gp.candidates ? static_cast<double>(gp.inliers) / gp.candidates : 0.0},
        {"rms_m", gp.rms_m}}},
      {"grid",
       {{"cell_size", g.cell_size},
        {"x_min", g.x_min},
        {"z_min", g.z_min},
        {"cols", g.cols},
        {"rows", g.rows}}},
      {"cells", cells},
      {"obstacles", map.obstacles.size()}};
  return report.dump();
}

}  // namespace msstereo
