// Reads a traversability output back (for `eval --traversability`): the grid geometry from
// traversability.yaml, the classes from traversability_classes.png, obstacles.json.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "msstereo/io.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"

namespace msstereo {

TraversabilityOutput readTraversabilityOutput(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string yaml_path = (fs::path(dir) / "traversability.yaml").string();
  const std::string png_path = (fs::path(dir) / "traversability_classes.png").string();
  const std::string json_path = (fs::path(dir) / "obstacles.json").string();
  TraversabilityOutput out;
  TraversabilityGrid& g = out.grid;
  try {
    const YAML::Node m = YAML::LoadFile(yaml_path)["msstereo"];
    if (!m) throw InputError("traversability map '" + yaml_path + "': no 'msstereo' section");
    g.cell_size = m["cell_size"].as<double>();
    g.x_min = m["x_min"].as<double>();
    g.z_min = m["z_min"].as<double>();
    g.cols = m["cols"].as<int>();
    g.rows = m["rows"].as<int>();
  } catch (const YAML::BadFile&) {
    throw InputError("traversability map '" + yaml_path + "': cannot be read");
  } catch (const YAML::Exception& e) {
    throw InputError("traversability map '" + yaml_path + "': " + e.msg);
  }
  if (!(g.cell_size > 0) || g.cols < 1 || g.rows < 1)
    throw InputError("traversability map '" + yaml_path + "': bad grid geometry");
  const cv::Mat img = readImageChecked(png_path, "traversability classes");
  if (img.type() != CV_8UC1 || img.cols != g.cols || img.rows != g.rows)
    throw InputError("traversability classes '" + png_path + "': must be 8-bit gray, " +
                     std::to_string(g.cols) + "x" + std::to_string(g.rows));
  double hi = 0;
  cv::minMaxLoc(img, nullptr, &hi);
  if (hi > static_cast<double>(CellClass::kSolid))
    throw InputError("traversability classes '" + png_path + "': value " +
                     std::to_string(static_cast<int>(hi)) + " is not a cell class (0..4)");
  cv::flip(img, g.classes, 0);  // the file has the far edge on top
  std::ifstream in(json_path);
  if (!in) throw InputError("obstacles '" + json_path + "': cannot be read");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& e : j.at("obstacles")) {
      Obstacle o;
      o.x = e.at("x").get<double>();
      o.z = e.at("z").get<double>();
      o.width = e.at("width").get<double>();
      o.depth = e.at("depth").get<double>();
      o.height = e.at("height").get<double>();
      o.distance = e.at("distance").get<double>();
      o.points = e.at("points").get<long>();
      o.cells = e.at("cells").get<int>();
      o.mean_confidence =
          e.at("mean_confidence").is_null() ? -1.0 : e.at("mean_confidence").get<double>();
      o.x_min = e.at("x_min").get<double>(), o.x_max = e.at("x_max").get<double>();
      o.z_min = e.at("z_min").get<double>(), o.z_max = e.at("z_max").get<double>();
      out.obstacles.push_back(o);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError("obstacles '" + json_path + "': " + e.what());
  }
  return out;
}

}  // namespace msstereo
