// All-or-nothing output writing for `process`: a run that fails half-way leaves no mixture of new
// and missing files behind.
#include <filesystem>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "msstereo/cloud.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/visualize.hpp"

namespace fs = std::filesystem;

namespace msstereo {
namespace {

// A result without a confidence map (the field is optional) writes NaN everywhere.
cv::Mat confidenceOrNone(const PipelineResult& r) {
  if (!r.confidence.empty()) return r.confidence;
  return cv::Mat(r.disparity.size(), CV_32FC1,
                 cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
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
  static const std::vector<std::string> names = {
      "disparity.pfm", "disparity.png", "disparity16.png", "ndvi.tiff",
      "classes.png", "overlay.png", "cloud_classified.pcd", "cloud_classified.ply",
      "cloud_rgb.pcd", "cloud_rgb.ply", "confidence.pfm", "confidence.png",
      "report.json"};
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
  const std::vector<std::function<void(const std::string&)>> writers = {
      [&](const std::string& p) { writePfm(p, r.disparity); },
      [&](const std::string& p) { writeImageAtomic(p, colorizeDisparity(r.disparity, max_disparity)); },
      [&](const std::string& p) { writeDisparity16(p, r.disparity); },
      [&](const std::string& p) { writeFloatTiff(p, r.ndvi); },
      [&](const std::string& p) { writeImageAtomic(p, renderClasses(r.classes)); },
      [&](const std::string& p) { writeImageAtomic(p, renderOverlay(r.rgb8, r.classes)); },
      [&](const std::string& p) { writeCloudPcd(p, classified); },
      [&](const std::string& p) { writeCloudPly(p, classified); },
      [&](const std::string& p) { writeCloudPcd(p, coloured); },
      [&](const std::string& p) { writeCloudPly(p, coloured); },
      [&](const std::string& p) { writePfm(p, confidenceOrNone(r)); },
      [&](const std::string& p) { writeImageAtomic(p, renderConfidence(confidenceOrNone(r))); },
      [&](const std::string& p) { writeTextAtomic(p, report_json); },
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
