// All-or-nothing output writing for `process`: a run that fails half-way leaves no mixture of new
// and missing files behind.
#include <filesystem>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "msstereo/cloud.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/visualize.hpp"

namespace fs = std::filesystem;

namespace msstereo {

const std::vector<std::string>& outputFileNames() {
  static const std::vector<std::string> names = {"disparity.pfm",
                                                 "disparity.png",
                                                 "disparity16.png",
                                                 "ndvi.tiff",
                                                 "classes.png",
                                                 "overlay.png",
                                                 "cloud_classified.pcd",
                                                 "cloud_classified.ply",
                                                 "cloud_rgb.pcd",
                                                 "cloud_rgb.ply",
                                                 "report.json",
                                                 "traversability.png",
                                                 "traversability.pgm",
                                                 "traversability.yaml",
                                                 "traversability_classes.png",
                                                 "obstacles.json"};
  return names;
}

void writeOutputs(const std::string& dir, const PipelineResult& r, const StereoGeometry& geometry,
                  int max_disparity, const std::string& report_json) {
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec))
    throw InputError("output folder '" + dir + "': exists and is not a folder");
  if (!existed && !fs::create_directories(dir, ec))
    throw InputError("output folder '" + dir + "': cannot create (" + ec.message() + ")");

  const auto classified = makeClassifiedCloud(r.disparity, r.classes, r.sky, geometry);
  const auto coloured = makeRgbCloud(r.disparity, r.rgb8, r.sky, geometry);
  // Callers that did not run the step (capture) get it with the default settings.
  const TraversabilityMap trav =
      r.traversability.computed
          ? TraversabilityMap()
          : computeTraversability(r.disparity, r.classes, r.sky, r.confidence, geometry, {});
  const TraversabilityMap& tmap = r.traversability.computed ? r.traversability : trav;
  const TraversabilityFiles tfiles = traversabilityFiles(tmap);
  const std::vector<std::function<void(const std::string&)>> writers = {
      [&](const std::string& p) { writePfm(p, r.disparity); },
      [&](const std::string& p) {
        writeImageAtomic(p, colorizeDisparity(r.disparity, max_disparity));
      },
      [&](const std::string& p) { writeDisparity16(p, r.disparity); },
      [&](const std::string& p) { writeFloatTiff(p, r.ndvi); },
      [&](const std::string& p) { writeImageAtomic(p, renderClasses(r.classes)); },
      [&](const std::string& p) {
        writeImageAtomic(p, markObstacles(renderOverlay(r.rgb8, r.classes), tmap.obstacle_pixels));
      },
      [&](const std::string& p) { writeCloudPcd(p, classified); },
      [&](const std::string& p) { writeCloudPly(p, classified); },
      [&](const std::string& p) { writeCloudPcd(p, coloured); },
      [&](const std::string& p) { writeCloudPly(p, coloured); },
      [&](const std::string& p) { writeTextAtomic(p, report_json); },
      [&](const std::string& p) { writeImageAtomic(p, tfiles.picture); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.pgm); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.map_yaml); },
      [&](const std::string& p) { writeImageAtomic(p, tfiles.classes); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.obstacles_json); },
  };
  const auto& names = outputFileNames();
  std::vector<std::string> written;
  try {
    for (std::size_t i = 0; i < writers.size(); ++i) {
      const std::string path = (fs::path(dir) / names[i]).string();
      writers[i](path);
      written.push_back(path);
    }
  } catch (...) {
    for (const auto& p : written) fs::remove(p, ec);
    if (!existed) fs::remove(dir, ec);
    throw;
  }
}

}  // namespace msstereo
