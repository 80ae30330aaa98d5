// All-or-nothing output writing for `process` (writeFileSet): a failed run leaves an earlier
// run's files exactly as they were.
#include <functional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "msstereo/cloud.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/visualize.hpp"

namespace msstereo {

const std::vector<std::string>& outputFileNames() {
  static const std::vector<std::string> names = {
      "disparity.pfm", "disparity.png", "disparity16.png",      "ndvi.tiff",
      "classes.png",   "overlay.png",   "cloud_classified.pcd", "cloud_classified.ply",
      "cloud_rgb.pcd", "cloud_rgb.ply", "report.json"};
  return names;
}

const std::vector<std::string>& optionalOutputFileNames() {
  static const std::vector<std::string> names = {"rectified_rgb.png", "rectified_nir.png"};
  return names;
}

void writeOutputs(const std::string& dir, const PipelineResult& r, const StereoGeometry& geometry,
                  int max_disparity, const std::string& report_json,
                  const std::vector<ExtraOutput>& extra) {
  // Straight from the disparity into the files: no PCL cloud is built.
  const DisparityCloud classified{r.disparity, r.classes, r.sky, r.confidence, geometry};
  const DisparityCloud coloured{r.disparity, r.rgb8, r.sky, r.confidence, geometry};
  std::vector<std::function<void(const std::string&)>> writers = {
      [&](const std::string& p) { writePfm(p, r.disparity); },
      [&](const std::string& p) {
        writeImageAtomic(p, colorizeDisparity(r.disparity, max_disparity));
      },
      [&](const std::string& p) { writeDisparity16(p, r.disparity); },
      [&](const std::string& p) { writeFloatTiff(p, r.ndvi); },
      [&](const std::string& p) { writeImageAtomic(p, renderClasses(r.classes)); },
      [&](const std::string& p) { writeImageAtomic(p, renderOverlay(r.rgb8, r.classes)); },
      [&](const std::string& p) { writeCloudPcd(p, classified); },
      [&](const std::string& p) { writeCloudPly(p, classified); },
      [&](const std::string& p) { writeCloudPcd(p, coloured); },
      [&](const std::string& p) { writeCloudPly(p, coloured); },
      [&](const std::string& p) { writeTextAtomic(p, report_json); },
  };
  std::vector<std::string> names = outputFileNames();
  for (const ExtraOutput& e : extra) {
    names.push_back(e.name);
    writers.push_back(e.write);
  }
  std::vector<FileWriter> files;
  for (std::size_t i = 0; i < writers.size(); ++i) files.push_back({names[i], writers[i]});
  // Every optional name too, so that an output left from an earlier run with other options (e.g.
  // rectified_rgb.png) does not stay beside this run's files.
  writeFileSet(dir, files, optionalOutputFileNames());
}

}  // namespace msstereo
