#include "cli/process_command.hpp"

#include <opencv2/imgproc.hpp>

#include <sys/resource.h>

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "common/process_cpu_time.hpp"
#include "msstereo/calibration.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"

#include <pcl/console/print.h>

#include <sstream>

namespace msstereo::cli {
namespace {

// Inputs as the pipeline wants them: RGB with 3 channels, NIR with one, 8 or 16 bit.
cv::Mat checkedInput(const std::string& path, const std::string& what, bool want_color,
                     bool quiet) {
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
      std::cerr << "notice: " << what << " '" << path
                << "' has 3 channels; reduced to one (gray)\n";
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

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

long countFinite(const cv::Mat& m) {
  long n = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) n += std::isfinite(m.at<float>(y, x));
  return n;
}

}  // namespace

double peakRssMb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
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
  j["backend"] = toString(out.config.backend);
  j["device"] = out.config.device;
  j["parameters"] = yamlToJson(YAML::Load(configToYaml(out.config)));
  j["repeat"] = req.repeat;
  j["outputs"] = req.outputs.empty() ? outputFileNames() : req.outputs;
  nlohmann::json t = nlohmann::json::object(), cpu = nlohmann::json::object();
  nlohmann::json order = nlohmann::json::array();  // the objects below list stages by name
  for (const auto& s : out.median) {
    t[s.stage] = s.milliseconds;
    cpu[s.stage] = s.cpu_milliseconds;
    order.push_back(s.stage);
  }
  j["stages"] = order;
  j["timings_ms_median"] = t;
  j["total_ms_median"] = out.median_total_ms;
  // Process CPU time (user + system, all threads) per stage: robust to a busy machine.
  j["cpu_ms_median"] = cpu;
  j["total_cpu_ms_median"] = out.median_total_cpu_ms;
  j["first_frame_ms"] = out.first_total_ms;
  // Every run's total in order: the first frames still page-fault some of the memory later ones
  // reuse, so the steady state is the tail (the median of --repeat 5 can still hold them).
  j["total_ms_frames"] = out.total_ms;
  j["prepare_ms"] = out.prepare_ms;
  // The one-time costs of a call beside the frames: reading the inputs (the writing is printed,
  // as this file is one of the outputs).
  j["read_ms"] = out.read_ms;
  // Minor page faults of the first run and of a run (median, the upper one for an even count):
  // what the first frame pays beyond a steady one, counted rather than timed.
  j["first_frame_page_faults"] = out.first_page_faults;
  j["page_faults_median"] = out.median_page_faults;
  // Of the whole process so far (all repeats; file writing not included).
  j["peak_rss_mb"] = peakRssMb();
  long counts[4] = {0, 0, 0, 0};
  for (int y = 0; y < r.classes.rows; ++y)
    for (int x = 0; x < r.classes.cols; ++x)
      ++counts[std::min<int>(3, r.classes.at<std::uint8_t>(y, x))];
  const long pixels = static_cast<long>(r.disparity.total());
  j["counts"] = {{"pixels", pixels},
                 {"valid_disparity", countFinite(r.disparity)},
                 {"valid_ndvi", countFinite(r.ndvi)},
                 {"sky", static_cast<long>(cv::countNonZero(r.sky))},
                 {"excluded", static_cast<long>(cv::countNonZero(r.excluded))},
                 {"superpixels", r.superpixels},
                 {"vegetation", counts[kClassVegetation]},
                 {"non_vegetation", counts[kClassNonVegetation]}};
  // The colour model of the NIR band (second_cost.colour_model), of the last run.
  if (r.colour_model.samples > 0)
    j["colour_model"] = {{"used", r.colour_model.usable},
                         {"pairs", r.colour_model.samples},
                         {"inliers", r.colour_model.inliers},
                         {"r2", r.colour_model.r2},
                         {"weights", r.colour_model.weights}};
  j["traversability"] = nlohmann::json::parse(traversabilityReportJson(r.traversability));
  return j.dump(2) + "\n";
}

// The exclusion zones (descriptor border, no-overlap band, gray card) leave this many columns and
// rows where a disparity can be found; none is an error, a thin strip a warning, so that an
// image too small for the settings never gives an empty result with exit 0.
void checkMatchableArea(const Config& c, cv::Size size, bool quiet) {
  const int border = std::max(c.descriptor.local_radius, c.descriptor.area_radius);
  // As in the pipeline: -1 is the paper's band for its superpixel path, none for matcher v2.
  const int no_overlap = c.exclusion.no_overlap_columns >= 0 ? c.exclusion.no_overlap_columns
                         : c.pixel.enabled                   ? 0
                                                             : c.max_disparity;
  const std::string image = std::to_string(size.width) + "x" + std::to_string(size.height);
  if (c.max_disparity >= size.width)
    throw InputError("--max-disparity " + std::to_string(c.max_disparity) +
                     " must be smaller than the image width " + std::to_string(size.width));
  if (c.exclusion.gray_card_rows >= size.height)
    throw InputError("parameter 'exclusion.gray_card_rows' " +
                     std::to_string(c.exclusion.gray_card_rows) + " must be smaller than the " +
                     "image height " + std::to_string(size.height));
  const int columns = size.width - border - std::max(border, no_overlap);
  const int rows = size.height - border - std::max(border, c.exclusion.gray_card_rows);
  if (columns < 1 || rows < 1)
    throw InputError("the " + image + " image leaves no pixel to match: the border of " +
                     std::to_string(border) + " px (descriptor radius), the no-overlap band of " +
                     std::to_string(no_overlap) + " columns (max disparity " +
                     std::to_string(c.max_disparity) + ") and " +
                     std::to_string(c.exclusion.gray_card_rows) +
                     " gray-card rows cover all of it; use a larger image or a smaller "
                     "--max-disparity");
  if (!quiet && (columns < size.width / 4 || rows < size.height / 4))
    std::cerr << "warning: only " << columns << "x" << rows << " of the " << image
              << " image can be matched (the rest is border, no-overlap band and gray card); "
                 "a smaller --max-disparity leaves more\n";
}

namespace {

// Ranges no real camera has: f or B so large or small that every point is inf or 0, a principal
// point outside the image.
void checkGeometry(const StereoGeometry& g, cv::Size size, const std::string& where) {
  const auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  const bool options = where == "process";  // else the values come from a calibration
  const double side = std::max(size.width, size.height);
  std::ostringstream text;
  if (!(g.focal_px >= 0.05 * side && g.focal_px <= 100.0 * side)) {
    text << (options ? "--focal: focal length " : "rectified focal length ") << g.focal_px
         << " px is outside 0.05 .. 100 times the image side (" << 0.05 * side << " .. "
         << 100.0 * side << " px)";
    fail(text.str());
  }
  if (!(g.baseline_m >= kMinBaselineM && g.baseline_m <= 100.0)) {
    text << (options ? "--baseline: baseline " : "baseline ") << g.baseline_m
         << " m is outside 0.001 .. 100 m";
    fail(text.str());
  }
  const double cx = g.principalX(size.width), cy = g.principalY(size.height);
  if (!(cx >= 0 && cx <= size.width - 1 && cy >= 0 && cy <= size.height - 1)) {
    text << (options ? "--cx/--cy: principal point (" : "principal point (") << cx << ", " << cy
         << ") lies outside the " << size.width << "x" << size.height << " image";
    fail(text.str());
  }
}

// A calibration whose rectified view is mostly black (a wrong distortion model, say) would run
// to the end and give no depth: refuse it.
void checkRectifiedShare(const Rectifier& rect, const std::string& where) {
  for (const auto& [view, share] : {std::pair<const char*, double>{"left", rect.valid_share_left},
                                    {"right", rect.valid_share_right}})
    if (share < kMinRectifiedValidShare) {
      std::ostringstream text;
      text << where << ": the rectified " << view << " view shows the camera image in only "
           << static_cast<int>(100 * share) << " % of its pixels (at least "
           << static_cast<int>(100 * kMinRectifiedValidShare)
           << " % needed); the calibration does not fit this camera (wrong distortion model?)";
      throw InputError(text.str());
    }
}

}  // namespace

InputPair readInputPair(const std::string& rgb_path, const std::string& nir_path,
                        const ProcessRequest& req) {
  InputPair p;
  // The two files are decoded side by side (a 1280x1024 pair: 51 -> 30 ms); the RGB image's error
  // comes first when both are bad, as when they were read one after the other.
  auto nir_read = std::async(std::launch::async,
                             [&] { return checkedInput(nir_path, "NIR image", false, req.quiet); });
  try {
    p.rgb = checkedInput(rgb_path, "RGB image", true, req.quiet);
  } catch (...) {
    nir_read.wait();
    throw;
  }
  p.nir = nir_read.get();
  const cv::Mat& rgb = p.rgb;
  const cv::Mat& nir = p.nir;
  if (rgb.size() != nir.size())
    throw InputError("RGB image '" + rgb_path + "' is " + std::to_string(rgb.cols) + "x" +
                     std::to_string(rgb.rows) + " but NIR image '" + nir_path + "' is " +
                     std::to_string(nir.cols) + "x" + std::to_string(nir.rows));
  return p;
}

namespace {

// Runs `check`; an InputError it throws also names the --config file, if any.
template <class F>
auto namingConfigFile(const ProcessRequest& req, F check) {
  try {
    return check();
  } catch (const InputError& e) {
    if (req.config_path.empty()) throw;
    throw InputError(std::string(e.what()) + " (config '" + req.config_path +
                     "' with the command-line options)");
  }
}

}  // namespace

Pipeline makePipeline(const ProcessRequest& req, const Config& config) {
  return namingConfigFile(req, [&] { return Pipeline(config); });
}

void checkConfig(const ProcessRequest& req, const Config& config) {
  namingConfigFile(req, [&] { validateConfig(config); });
}

std::optional<Rectifier> makeRectifier(const ProcessRequest& req, cv::Size size, Config* config) {
  if (req.calib_path.empty()) return std::nullopt;
  const StereoCalibration calib = loadCalibrationPath(req.calib_path, size);
  if (calib.image_size != size)
    throw InputError("calibration '" + req.calib_path + "' is for " +
                     std::to_string(calib.image_size.width) + "x" +
                     std::to_string(calib.image_size.height) + " images, inputs are " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  if (config) applyCalibrationGrayCard(calib, *config);
  Rectifier rect = Rectifier::create(calib, req.geometry.rgb_is_left);
  checkRectifiedShare(rect, "calibration '" + req.calib_path + "'");
  return rect;
}

StereoGeometry rectifyPair(const ProcessRequest& req, const std::optional<Rectifier>& rect,
                           InputPair& p) {
  StereoGeometry g = req.geometry;
  if (rect) {
    cv::Mat l, r;
    if (req.geometry.rgb_is_left) {
      rect->rectify(p.rgb, p.nir, l, r);
      p.rgb = l, p.nir = r;
    } else {
      rect->rectify(p.nir, p.rgb, l, r);
      p.nir = l, p.rgb = r;
    }
    g = rect->geometry;
    g.rgb_is_left = req.geometry.rgb_is_left;
  }
  checkGeometry(g, p.rgb.size(),
                req.calib_path.empty() ? "process" : "calibration '" + req.calib_path + "'");
  return g;
}

ProcessOutcome runProcess(const ProcessRequest& req) {
  if (req.repeat < 1 || req.repeat > kMaxRepeat)
    throw InputError("process: --repeat must be 1 .. " + std::to_string(kMaxRepeat));
  if (req.quiet) pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const auto read_start = std::chrono::steady_clock::now();
  InputPair pair = readInputPair(req.rgb_path, req.nir_path, req);
  ProcessOutcome out;
  out.read_ms = millisecondsSince(read_start);
  out.config = req.config;
  Config& config = out.config;
  const std::optional<Rectifier> rect = makeRectifier(req, pair.rgb.size(), &config);
  // The config's one check (with the calibration's gray card), before the image-size checks that
  // use its values and before anything is written.
  Pipeline pipeline = makePipeline(req, config);
  checkMatchableArea(config, pair.rgb.size(), req.quiet);
  out.geometry = rectifyPair(req, rect, pair);
  const cv::Mat& rgb = pair.rgb;
  const cv::Mat& nir = pair.nir;
  std::vector<ExtraOutput> extra;
  if (req.save_rectified) {
    extra.push_back(
        {"rectified_rgb.png", [rgb](const std::string& p) { writeImageAtomic(p, rgb); }});
    extra.push_back(
        {"rectified_nir.png", [nir](const std::string& p) { writeImageAtomic(p, nir); }});
  }

  // The working memory's page faults before the first frame (Pipeline::prepare), timed apart.
  const auto prepare_start = std::chrono::steady_clock::now();
  pipeline.prepare(rgb.size());
  out.prepare_ms = millisecondsSince(prepare_start);
  std::vector<std::vector<StageTiming>> runs;
  std::vector<long> faults;
  for (int i = 0; i < req.repeat; ++i) {
    // The last run's result goes first: its images are the blocks this run allocates again
    // (held through the run, they made the second frame page-fault ~40 MB of new ones in).
    out.result = PipelineResult();
    const long faults_before = processMinorPageFaults();
    out.result = pipeline.run(rgb, nir, out.geometry.rgb_is_left);
    addTraversability(out.result, out.geometry, config.traversability);
    faults.push_back(processMinorPageFaults() - faults_before);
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
  std::vector<double> totals, cpu_totals;
  for (const auto& run : runs) {
    double t = 0, c = 0;
    for (const auto& s : run) t += s.milliseconds, c += s.cpu_milliseconds;
    totals.push_back(t);
    cpu_totals.push_back(c);
  }
  out.median_total_ms = median(totals);
  out.median_total_cpu_ms = median(cpu_totals);
  out.first_total_ms = totals.front();
  out.total_ms = totals;
  out.first_page_faults = faults.front();
  std::sort(faults.begin(), faults.end());
  out.median_page_faults = faults[faults.size() / 2];
  for (std::size_t s = 0; s < runs[0].size(); ++s) {
    std::vector<double> v, c;
    for (const auto& run : runs) {
      v.push_back(run[s].milliseconds);
      c.push_back(run[s].cpu_milliseconds);
    }
    out.median.push_back({runs[0][s].stage, median(v), median(c)});
  }
  const std::string report = buildReport(req, out);
  const auto write_start = std::chrono::steady_clock::now();
  writeOutputs(req.out_dir, out.result, out.geometry, config.max_disparity, report, extra,
               req.outputs);
  out.write_ms = millisecondsSince(write_start);
  return out;
}

int processCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << processUsage();
    return 0;
  }
  Arguments a("process", args,
              {"--rgb", "--nir", "--out", "--calib", "--focal", "--baseline", "--cx", "--cy",
               "--rgb-side", "--max-disparity", "--config", "--repeat", "--backend", "--device",
               "--threads", "--pairs", "--min-confidence", "--outputs"},
              {"--rectified", "--print-config", "--quiet", "--save-rectified"});
  ProcessRequest req;
  // Not checked yet: the options below and the calibration's gray card change it, and the
  // Pipeline checks the result once (runProcess, runProcessPairs).
  req.config_path = a.get("--config");
  req.config = a.has("--config") ? readConfigFile(req.config_path) : Config{};
  if (a.has("--max-disparity")) req.config.max_disparity = a.getInt("--max-disparity", 100);
  if (a.has("--backend")) parseChoice(a.get("--backend"), req.config.backend);
  if (a.has("--device")) req.config.device = a.get("--device");
  if (a.has("--threads")) req.config.threads = a.getInt("--threads", 0);
  if (a.has("--min-confidence"))
    req.config.pixel.min_confidence = a.getDouble("--min-confidence", 0.0, 0.0, 1.0);
  if (a.has("--print-config")) {
    // Checked here, as no Pipeline is made: --print-config never prints a value --config refuses.
    checkConfig(req, req.config);
    std::cout << configToYaml(req.config);
    return 0;
  }
  const bool pairs = a.has("--pairs");
  if (pairs && (a.has("--rgb") || a.has("--nir") || a.has("--repeat") || a.has("--save-rectified")))
    throw InputError(
        "process: --pairs DIR takes the images from DIR; leave out --rgb, --nir, --repeat and "
        "--save-rectified");
  if (!pairs) {
    req.rgb_path = a.require("--rgb");
    req.nir_path = a.require("--nir");
    req.out_dir = a.require("--out");
  } else {
    req.out_dir = a.get("--out");
  }
  req.repeat = a.getInt("--repeat", 1, 1, kMaxRepeat);
  req.quiet = a.has("--quiet");
  req.save_rectified = a.has("--save-rectified");
  if (a.has("--outputs")) req.outputs = selectOutputs(a.get("--outputs"), "process: --outputs");
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right")
    throw InputError("process: --rgb-side must be 'left' or 'right', got '" + side + "'");
  req.geometry.rgb_is_left = side == "left";
  if (a.has("--calib") == a.has("--rectified"))
    throw InputError(
        "process: give exactly one of --calib CALIB.yaml or --rectified --focal F --baseline B");
  for (const char* o : {"--focal", "--baseline", "--cx", "--cy"})
    if (a.has(o) && !a.has("--rectified"))
      throw InputError(std::string("process: ") + o +
                       " goes with --rectified (with --calib the geometry comes from the file)");
  if (a.has("--calib")) {
    req.calib_path = a.get("--calib");
  } else {
    if (!a.has("--focal")) throw InputError("process: --rectified needs --focal F (pixels, > 0)");
    if (!a.has("--baseline"))
      throw InputError("process: --rectified needs --baseline B (metres, > 0)");
    req.geometry.focal_px = a.getDouble("--focal", 0, 1e-9, 1e9);
    req.geometry.baseline_m = a.getDouble("--baseline", 0, 1e-9, 1e9);
    // Negative means "image centre" inside StereoGeometry, so a given value must not be one;
    // the upper limit is the image size, checked once the images are read.
    req.geometry.cx = a.getDouble("--cx", -1, 0, 1e9);
    req.geometry.cy = a.getDouble("--cy", -1, 0, 1e9);
  }
  if (pairs) return runProcessPairs(req, a.get("--pairs"));
  const ProcessOutcome out = runProcess(req);
  if (!req.quiet) {
    std::cout << "msstereo process: " << out.result.disparity.cols << "x"
              << out.result.disparity.rows << ", max disparity " << req.config.max_disparity << ", "
              << out.result.superpixels << " superpixels, backend " << toString(req.config.backend)
              << "\n";
    const ColourToNirModel& cm = out.result.colour_model;
    if (cm.samples > 0)
      std::printf("colour model of the NIR band: r2 %.2f over %d of %d matched pairs, %s\n", cm.r2,
                  cm.inliers, cm.samples, cm.usable ? "used" : "not used (gray image only)");
    std::cout << "stage timings (median of " << req.repeat << "), wall and process CPU:\n";
    for (const auto& s : out.median)
      std::printf("  %-20s %9.1f ms %9.1f ms CPU\n", s.stage.c_str(), s.milliseconds,
                  s.cpu_milliseconds);
    std::printf("  %-20s %9.1f ms %9.1f ms CPU\n", "total", out.median_total_ms,
                out.median_total_cpu_ms);
    std::printf("read %.1f ms, prepare %.1f ms, first frame %.1f ms, outputs written in %.1f ms\n",
                out.read_ms, out.prepare_ms, out.first_total_ms, out.write_ms);
    std::cout << "outputs written to " << req.out_dir << "/\n";
  }
  return 0;
}

}  // namespace msstereo::cli
