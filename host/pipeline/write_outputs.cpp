// All-or-nothing output writing for `process`: a run that fails half-way leaves no mixture of new
// and missing files behind.
#include <exception>
#include <filesystem>
#include <functional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "msstereo/cloud.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/visualize.hpp"

namespace fs = std::filesystem;

namespace msstereo {

const std::vector<std::string>& outputFileNames() {
  static const std::vector<std::string> names = {
      "disparity.pfm", "disparity.png", "disparity16.png",      "ndvi.tiff",
      "classes.png",   "overlay.png",   "cloud_classified.pcd", "cloud_classified.ply",
      "cloud_rgb.pcd", "cloud_rgb.ply", "report.json"};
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

  // Straight from the disparity into the files: no PCL cloud is built.
  const DisparityCloud classified{r.disparity, r.classes, r.sky, r.confidence, geometry};
  const DisparityCloud coloured{r.disparity, r.rgb8, r.sky, r.confidence, geometry};
  const std::vector<std::function<void(const std::string&)>> writers = {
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
  const auto& names = outputFileNames();
  // The files are independent: encoded and written in parallel (PNG and cloud encoding dominate).
  // Each writer reports on its own; afterwards the successful ones are removed if any failed.
  std::vector<std::exception_ptr> errors(writers.size());
  std::vector<char> done(writers.size(), 0);
  cv::parallel_for_(cv::Range(0, static_cast<int>(writers.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      try {
        writers[i]((fs::path(dir) / names[i]).string());
        done[i] = 1;
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  });
  for (const auto& e : errors) {
    if (!e) continue;
    for (std::size_t i = 0; i < writers.size(); ++i)
      if (done[i]) fs::remove(fs::path(dir) / names[i], ec);
    if (!existed) fs::remove(dir, ec);
    std::rethrow_exception(e);
  }
}

}  // namespace msstereo
