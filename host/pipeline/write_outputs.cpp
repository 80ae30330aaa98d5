// All-or-nothing output writing for `process` (writeFileSet): a failed run leaves an earlier
// run's files exactly as they were.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "msstereo/cloud.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"
#include "msstereo/visualize.hpp"

namespace msstereo {
namespace {

// A result without a confidence map (the field is optional) writes NaN everywhere.
cv::Mat confidenceOrNone(const PipelineResult& r) {
  if (!r.confidence.empty()) return r.confidence;
  return cv::Mat(r.disparity.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
}

// confidence.png: 8-bit gray, round(255 * confidence); 0 where there is no disparity.
cv::Mat renderConfidence(const cv::Mat& confidence) {
  cv::Mat out(confidence.size(), CV_8UC1);
  for (int y = 0; y < out.rows; ++y) {
    const float* c = confidence.ptr<float>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x)
      o[x] = std::isfinite(c[x]) ? cv::saturate_cast<std::uint8_t>(255.f * c[x]) : 0;
  }
  return out;
}

}  // namespace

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
                                                 "confidence.pfm",
                                                 "confidence.png",
                                                 "report.json",
                                                 "traversability.png",
                                                 "traversability.pgm",
                                                 "traversability.yaml",
                                                 "traversability_classes.png",
                                                 "obstacles.json"};
  return names;
}

std::vector<std::string> selectOutputs(const std::string& list, const std::string& what) {
  const std::vector<std::string>& names = outputFileNames();
  auto extension = [](const std::string& name) { return name.substr(name.rfind('.') + 1); };
  auto stem = [](const std::string& name) { return name.substr(0, name.rfind('.')); };
  auto isCloud = [](const std::string& name) { return name.rfind("cloud_", 0) == 0; };
  std::vector<bool> chosen(names.size(), false);
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string entry =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    bool matched = false;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& n = names[i];
      const bool in = entry == "all" || entry == n || entry == stem(n) ||
                      (entry == "clouds" && isCloud(n)) ||
                      ((entry == "pcd" || entry == "ply") && isCloud(n) && extension(n) == entry) ||
                      (entry == "pictures" && extension(n) == "png");
      if (in) chosen[i] = matched = true;
    }
    if (!matched) {
      std::vector<std::string> accepted = {"all", "clouds", "pcd", "ply", "pictures"};
      for (const std::string& n : names)
        for (const std::string& a : {stem(n), n})
          if (std::find(accepted.begin(), accepted.end(), a) == accepted.end())
            accepted.push_back(a);
      std::string message = what + ": '" + entry + "' is not an output; accepted:";
      for (std::size_t i = 0; i < accepted.size(); ++i) message += (i ? ", " : " ") + accepted[i];
      throw InputError(message);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (chosen[i] || names[i] == "report.json") out.push_back(names[i]);
  return out;
}

const std::vector<std::string>& optionalOutputFileNames() {
  static const std::vector<std::string> names = {"rectified_rgb.png", "rectified_nir.png"};
  return names;
}

void writeOutputs(const std::string& dir, const PipelineResult& r, const StereoGeometry& geometry,
                  int max_disparity, const std::string& report_json,
                  const std::vector<ExtraOutput>& extra, const std::vector<std::string>& selected) {
  // Straight from the disparity into the files: no PCL cloud is built.
  const DisparityCloud classified{r.disparity, r.classes, r.sky, r.confidence, geometry};
  const DisparityCloud coloured{r.disparity, r.rgb8, r.sky, r.confidence, geometry};
  // The step runs with the run's own config (addTraversability); no default-settings fallback
  // here, which gave `process --pairs` and `capture --process` another grid than `process`.
  if (!r.traversability.computed)
    throw std::logic_error("writeOutputs: the result has no traversability (addTraversability)");
  const TraversabilityMap& tmap = r.traversability;
  const TraversabilityFiles tfiles = traversabilityFiles(tmap);
  std::vector<std::function<void(const std::string&)>> writers = {
      [&](const std::string& p) { writePfm(p, r.disparity); },
      [&](const std::string& p) {
        writeImageAtomic(p, colorizeDisparity(r.disparity, max_disparity), PngFilter::kNone);
      },
      [&](const std::string& p) { writeDisparity16(p, r.disparity); },
      [&](const std::string& p) { writeFloatTiff(p, r.ndvi); },
      [&](const std::string& p) {
        writeImageAtomic(p, renderClasses(r.classes), PngFilter::kNone);
      },
      [&](const std::string& p) {
        writeImageAtomic(p, markObstacles(renderOverlay(r.rgb8, r.classes), tmap.obstacle_pixels));
      },
      [&](const std::string& p) { writeCloudPcd(p, classified); },
      [&](const std::string& p) { writeCloudPly(p, classified); },
      [&](const std::string& p) { writeCloudPcd(p, coloured); },
      [&](const std::string& p) { writeCloudPly(p, coloured); },
      [&](const std::string& p) { writePfm(p, confidenceOrNone(r)); },
      [&](const std::string& p) {
        writeImageAtomic(p, renderConfidence(confidenceOrNone(r)), PngFilter::kNone);
      },
      [&](const std::string& p) { writeTextAtomic(p, report_json); },
      [&](const std::string& p) { writeImageAtomic(p, tfiles.picture, PngFilter::kNone); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.pgm); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.map_yaml); },
      [&](const std::string& p) { writeImageAtomic(p, tfiles.classes, PngFilter::kNone); },
      [&](const std::string& p) { writeTextAtomic(p, tfiles.obstacles_json); },
  };
  const std::vector<std::string>& names = outputFileNames();
  for (const std::string& n : selected)
    if (std::find(names.begin(), names.end(), n) == names.end())
      throw std::invalid_argument("writeOutputs: '" + n + "' is not one of outputFileNames()");
  // Every optional name and every standard one not selected is stale, so that an output left from
  // an earlier run with other options (e.g. rectified_rgb.png) does not stay beside this run's.
  std::vector<std::string> stale = optionalOutputFileNames();
  std::vector<FileWriter> files;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (selected.empty() || std::find(selected.begin(), selected.end(), names[i]) != selected.end())
      files.push_back({names[i], writers[i]});
    else
      stale.push_back(names[i]);
  }
  for (const ExtraOutput& e : extra) files.push_back(e);
  writeFileSet(dir, files, stale);
}

}  // namespace msstereo
