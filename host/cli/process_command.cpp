#include "cli/process_command.hpp"

#include <opencv2/imgproc.hpp>

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/traversability.hpp"

namespace msstereo::cli {
namespace {

// Inputs as the pipeline wants them: RGB with 3 channels, NIR with one, 8 or 16 bit.
cv::Mat checkedInput(const std::string& path, const std::string& what, bool want_color, bool quiet) {
  cv::Mat img = readImageChecked(path, what);
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw InputError(what + " '" + path + "': only 8- and 16-bit images are supported");
  if (want_color) {
    if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
    if (img.channels() != 3)
      throw InputError(what + " '" + path + "': needs 3 colour channels, has " +
                       std::to_string(img.channels()));
  } else if (img.channels() != 1) {
    if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
    if (!quiet)
      std::cerr << "notice: " << what << " '" << path << "' has 3 channels; reduced to one (gray)\n";
    cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  }
  return img;
}

nlohmann::json yamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = yamlToJson(kv.second);
    return j;
  }
  const std::string s = n.as<std::string>();
  if (s == "true" || s == "false") return s == "true";
  char* end = nullptr;
  const long i = std::strtol(s.c_str(), &end, 10);
  if (*end == '\0' && !s.empty()) return i;
  const double d = std::strtod(s.c_str(), &end);
  if (*end == '\0' && !s.empty()) return d;
  return s;
}

long countFinite(const cv::Mat& m) {
  long n = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) n += std::isfinite(m.at<float>(y, x));
  return n;
}

std::string buildReport(const ProcessRequest& req, const ProcessOutcome& out) {
  const PipelineResult& r = out.result;
  nlohmann::json j;
  j["msstereo_version"] = MSSTEREO_VERSION;
  j["inputs"] = {{"rgb", req.rgb_path}, {"nir", req.nir_path}, {"calib", req.calib_path}};
  j["image"] = {{"width", r.disparity.cols}, {"height", r.disparity.rows}};
  j["geometry"] = {{"focal_px", out.geometry.focal_px},
                   {"baseline_m", out.geometry.baseline_m},
                   {"cx", out.geometry.principalX(r.disparity.cols)},
                   {"cy", out.geometry.principalY(r.disparity.rows)},
                   {"rgb_side", out.geometry.rgb_is_left ? "left" : "right"}};
  j["backend"] = req.config.backend;
  j["device"] = req.config.device;
  j["parameters"] = yamlToJson(YAML::Load(configToYaml(req.config)));
  j["repeat"] = req.repeat;
  nlohmann::json t = nlohmann::json::object();
  for (const auto& s : out.median) t[s.stage] = s.milliseconds;
  j["timings_ms_median"] = t;
  j["total_ms_median"] = out.median_total_ms;
  long counts[4] = {0, 0, 0, 0};
  for (int y = 0; y < r.classes.rows; ++y)
    for (int x = 0; x < r.classes.cols; ++x) ++counts[std::min<int>(3, r.classes.at<std::uint8_t>(y, x))];
  const long pixels = static_cast<long>(r.disparity.total());
  j["counts"] = {{"pixels", pixels},
                 {"valid_disparity", countFinite(r.disparity)},
                 {"valid_ndvi", countFinite(r.ndvi)},
                 {"sky", static_cast<long>(cv::countNonZero(r.sky))},
                 {"excluded", static_cast<long>(cv::countNonZero(r.excluded))},
                 {"superpixels", r.superpixels},
                 {"vegetation", counts[kClassVegetation]},
                 {"non_vegetation", counts[kClassNonVegetation]}};
  j["traversability"] = nlohmann::json::parse(traversabilityReportJson(r.traversability));
  return j.dump(2) + "\n";
}

}  // namespace

ProcessOutcome runProcess(const ProcessRequest& req) {
  validateConfig(req.config);
  if (req.repeat < 1) throw InputError("process: --repeat must be >= 1");
  cv::Mat rgb = checkedInput(req.rgb_path, "RGB image", true, req.quiet);
  cv::Mat nir = checkedInput(req.nir_path, "NIR image", false, req.quiet);
  if (rgb.size() != nir.size())
    throw InputError("RGB image '" + req.rgb_path + "' is " + std::to_string(rgb.cols) + "x" +
                     std::to_string(rgb.rows) + " but NIR image '" + req.nir_path + "' is " +
                     std::to_string(nir.cols) + "x" + std::to_string(nir.rows));
  if (req.config.max_disparity >= rgb.cols)
    throw InputError("--max-disparity " + std::to_string(req.config.max_disparity) +
                     " must be smaller than the image width " + std::to_string(rgb.cols));

  ProcessOutcome out;
  out.geometry = req.geometry;
  if (!req.calib_path.empty()) {
    const StereoCalibration calib = loadCalibrationPath(req.calib_path, rgb.size());
    if (calib.image_size != rgb.size())
      throw InputError("calibration '" + req.calib_path + "' is for " +
                       std::to_string(calib.image_size.width) + "x" +
                       std::to_string(calib.image_size.height) + " images, inputs are " +
                       std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows));
    const Rectifier rect = Rectifier::create(calib, req.geometry.rgb_is_left);
    cv::Mat l, r;
    if (req.geometry.rgb_is_left) {
      rect.rectify(rgb, nir, l, r);
      rgb = l, nir = r;
    } else {
      rect.rectify(nir, rgb, l, r);
      nir = l, rgb = r;
    }
    out.geometry = rect.geometry;
    out.geometry.rgb_is_left = req.geometry.rgb_is_left;
  }

  std::vector<std::vector<StageTiming>> runs;
  Pipeline pipeline(req.config);
  for (int i = 0; i < req.repeat; ++i) {
    out.result = pipeline.run(rgb, nir, out.geometry.rgb_is_left);
    // The traversability step needs the geometry, which only `process` knows; timed as a stage.
    const auto t0 = std::chrono::steady_clock::now();
    PipelineResult& pr = out.result;
    pr.traversability = computeTraversability(pr.disparity, pr.classes, pr.sky, pr.confidence,
                                              out.geometry, req.config.traversability);
    pr.timings.push_back(
        {"traversability",
         std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()});
    runs.push_back(out.result.timings);
    if (!req.quiet && req.repeat > 1)
      std::cerr << "\rrun " << (i + 1) << "/" << req.repeat << std::flush;
  }
  if (!req.quiet && req.repeat > 1) std::cerr << "\n";
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  std::vector<double> totals;
  for (const auto& run : runs) {
    double t = 0;
    for (const auto& s : run) t += s.milliseconds;
    totals.push_back(t);
  }
  out.median_total_ms = median(totals);
  for (std::size_t s = 0; s < runs[0].size(); ++s) {
    std::vector<double> v;
    for (const auto& run : runs) v.push_back(run[s].milliseconds);
    out.median.push_back({runs[0][s].stage, median(v)});
  }
  writeOutputs(req.out_dir, out.result, out.geometry, req.config.max_disparity, buildReport(req, out));
  return out;
}

int processCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << processUsage();
    return 0;
  }
  Arguments a("process", args,
              {"--rgb", "--nir", "--out", "--calib", "--focal", "--baseline", "--cx", "--cy",
               "--rgb-side", "--max-disparity", "--config", "--repeat", "--backend", "--device", "--threads"},
              {"--rectified", "--print-config", "--quiet"});
  ProcessRequest req;
  req.config = a.has("--config") ? loadConfig(a.get("--config")) : Config{};
  if (a.has("--max-disparity")) req.config.max_disparity = a.getInt("--max-disparity", 100);
  if (a.has("--backend")) req.config.backend = a.get("--backend");
  if (a.has("--device")) req.config.device = a.get("--device");
  if (a.has("--threads")) req.config.threads = a.getInt("--threads", 0);
  if (a.has("--print-config")) {
    std::cout << configToYaml(req.config);
    return 0;
  }
  if (req.config.max_disparity < 1)
    throw InputError("process: --max-disparity must be >= 1");
  validateConfig(req.config);
  req.rgb_path = a.require("--rgb");
  req.nir_path = a.require("--nir");
  req.out_dir = a.require("--out");
  req.repeat = a.getInt("--repeat", 1);
  req.quiet = a.has("--quiet");
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right")
    throw InputError("process: --rgb-side must be 'left' or 'right', got '" + side + "'");
  req.geometry.rgb_is_left = side == "left";
  if (a.has("--calib") == a.has("--rectified"))
    throw InputError("process: give exactly one of --calib CALIB.yaml or --rectified --focal F --baseline B");
  if (a.has("--calib")) {
    req.calib_path = a.get("--calib");
  } else {
    req.geometry.focal_px = a.getDouble("--focal", 0);
    req.geometry.baseline_m = a.getDouble("--baseline", 0);
    if (!a.has("--focal") || req.geometry.focal_px <= 0)
      throw InputError("process: --rectified needs --focal F (pixels, > 0)");
    if (!a.has("--baseline") || req.geometry.baseline_m <= 0)
      throw InputError("process: --rectified needs --baseline B (metres, > 0)");
    req.geometry.cx = a.getDouble("--cx", -1);
    req.geometry.cy = a.getDouble("--cy", -1);
  }
  const ProcessOutcome out = runProcess(req);
  if (!req.quiet) {
    std::cout << "msstereo process: " << out.result.disparity.cols << "x" << out.result.disparity.rows
              << ", max disparity " << req.config.max_disparity << ", " << out.result.superpixels
              << " superpixels, backend " << req.config.backend << "\n";
    std::cout << "stage timings (median of " << req.repeat << "):\n";
    for (const auto& s : out.median)
      std::printf("  %-20s %9.1f ms\n", s.stage.c_str(), s.milliseconds);
    std::printf("  %-20s %9.1f ms\n", "total", out.median_total_ms);
    std::cout << "outputs written to " << req.out_dir << "/\n";
  }
  return 0;
}

}  // namespace msstereo::cli
