// msstereo_compare: msstereo (each backend), OpenCV StereoSGBM and OpenCV contrib
// StereoBinarySGBM (census) on the same inputs in the same run, scored by the eval code and timed
// the same way (median of N runs after one warm-up run), printed as one table; optionally as
// Markdown, JSON and pictures (what tools/make_results.sh puts into docs/RESULTS.md).
// `--scaling` measures the per-frame time of the msstereo pipeline over image sizes and disparity
// ranges instead.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/stereo.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval/scores_json.hpp"
#include "msstereo/backend.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"

namespace fs = std::filesystem;
using namespace msstereo;

namespace {

const char* kUsage =
    R"(usage: msstereo_compare [--data DIR] [--case NAME,LEFT,RIGHT,GT,GT_SCALE,MAX_D] ...
                        [--no-default-cases] [--methods LIST] [--runs N] [--threads N]
                        [--config FILE] [--markdown FILE] [--json FILE] [--pictures DIR]
       msstereo_compare --scaling [--methods cpu,opencl] [--runs N] [--markdown FILE] [--json FILE]

Runs msstereo (backends cpu, opencl, vulkan), OpenCV StereoSGBM ("sgbm") and OpenCV contrib
StereoBinarySGBM with a census kernel ("census") on the same rectified pairs, scores them against
the ground truth (bad-N as 'msstereo eval': a missing estimate is bad) and times them: median of
--runs runs after one warm-up run, wall time of the whole matcher from the input images to the
disparity (msstereo: the whole pipeline incl. NDVI). One table; time ratio to msstereo cpu.
  --data DIR        shared data folder (default: the build's MSSTEREO_DATA_DIR)
  --case SPEC       extra case: NAME,LEFT,RIGHT,GT,GT_SCALE,MAX_D (GT_SCALE 0 = format default;
                    a negative GT_SCALE means the file stores -d); LEFT is the reference view
                    (RGB), RIGHT the other view (NIR or RGB, reduced to gray)
  --no-default-cases  only the --case cases (default cases: xspectral-middlebury teddy, cones
                    (RGB vs pseudo-NIR), middlebury teddy, cones, tsukuba, venus, cones-lr (RGB/RGB))
  --methods LIST    comma list of cpu,opencl,vulkan,sgbm,census (default: all)
  --runs N          timed runs per method and case (default 3)
  --threads N       worker threads for msstereo and OpenCV (default 0 = all cores)
  --config FILE     msstereo parameters (default: tools/configs/middlebury-indoor.yaml)
  --markdown FILE   also write the tables as Markdown
  --json FILE       also write every score and time as JSON
  --pictures DIR    write half-size pictures per case: ground truth, disparities and error maps
                    of msstereo cpu, sgbm and census, and the msstereo class overlay
  --scaling         per-frame time of the msstereo pipeline (xspectral teddy scaled) at 320x256,
                    640x512, 1280x1024, 2560x2048 (100 disparities) and at 64, 100, 128, 256
                    disparities (1280x1024), for --methods (default cpu,opencl)
)";

struct Case {
  std::string name, group, left, right, gt, gt_right, occlusion;
  DisparityFileOptions gt_options;
  int max_disparity = 64;
};

struct Result {
  std::string method;
  DisparityScores all, nonocc;
  bool has_nonocc = false;
  double median_ms = 0;
  std::string same_as_cpu;  // for the GPU-API backends: "yes"/"no"
  cv::Mat disparity;
};

double elapsedMs(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty()
             ? 0
             : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// CPU time of the whole process (all threads, PoCL's included), in ms.
double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

// Warm-up run, then `runs` timed runs; returns the median wall time (and in `cpu_ms` the median
// process CPU time: what a frame costs, much less disturbed than wall time by other load on a
// shared machine) and keeps the last output.
double timeRuns(int runs, const std::function<void()>& fn, double* cpu_ms = nullptr) {
  fn();
  std::vector<double> t, c;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = processCpuMs();
    fn();
    t.push_back(elapsedMs(t0));
    c.push_back(processCpuMs() - c0);
  }
  if (cpu_ms) *cpu_ms = median(c);
  return median(t);
}

int readMetaMaxDisparity(const fs::path& meta, int fallback) {
  std::ifstream in(meta);
  std::string key;
  int value = 0;
  while (in >> key)
    if (key == "max_disparity" && in >> value) return value;
  return fallback;
}

std::vector<Case> defaultCases(const fs::path& data) {
  std::vector<Case> cases;
  for (const char* scene : {"teddy", "cones"}) {
    const fs::path d = data / "xspectral-middlebury" / scene;
    Case c;
    c.name = std::string("xspectral ") + scene;
    c.group = "RGB vs pseudo-NIR";
    c.left = (d / "rgb.png").string(), c.right = (d / "nir.png").string(),
    c.gt = (d / "gt.pfm").string();
    c.max_disparity = readMetaMaxDisparity(d / "meta.txt", 64);
    cases.push_back(c);
  }
  // Middlebury 2001/2003 in their own RGB/RGB form; ground-truth scales from data/MANIFEST.md.
  struct Mb {
    const char *scene, *left, *right, *gt;
    double scale;
    int max_d;
  };
  const Mb mb[] = {{"teddy", "im2.png", "im6.png", "disp2.png", 4, 64},
                   {"cones", "im2.png", "im6.png", "disp2.png", 4, 64},
                   {"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16, 16},
                   {"venus", "im2.png", "im6.png", "disp2.pgm", 8, 32}};
  for (const Mb& m : mb) {
    const fs::path d = data / "middlebury" / m.scene;
    Case c;
    c.name = std::string("middlebury ") + m.scene;
    c.group = "RGB/RGB";
    c.left = (d / m.left).string(), c.right = (d / m.right).string(), c.gt = (d / m.gt).string();
    c.gt_options.scale = m.scale;
    c.max_disparity = m.max_d;
    cases.push_back(c);
  }
  // cones as packaged by the Pandora tests: float TIFFs of both views' truth (0 = unknown) and an
  // occlusion mask.
  const fs::path d = data / "middlebury/cones-lr";
  Case c;
  c.name = "middlebury cones-lr";
  c.group = "RGB/RGB";
  c.left = (d / "left_rgb.tif").string(), c.right = (d / "right_rgb.tif").string();
  c.gt = (d / "disp_left.tif").string(), c.gt_right = (d / "disp_right.tif").string();
  c.occlusion = (d / "occlusion.png").string();
  c.gt_options.zero_is_unknown = true;
  c.max_disparity = 64;
  cases.push_back(c);
  return cases;
}

Case parseCase(const std::string& spec) {
  std::vector<std::string> f;
  std::stringstream ss(spec);
  for (std::string part; std::getline(ss, part, ',');) f.push_back(part);
  if (f.size() != 6)
    throw InputError("--case '" + spec + "': expected NAME,LEFT,RIGHT,GT,GT_SCALE,MAX_D");
  Case c;
  c.name = f[0], c.group = "command line", c.left = f[1], c.right = f[2], c.gt = f[3];
  try {
    const double s = std::stod(f[4]);
    c.gt_options.scale = std::fabs(s);
    c.gt_options.negate = s < 0;
    c.max_disparity = std::stoi(f[5]);
  } catch (const std::exception&) {
    throw InputError("--case '" + spec + "': GT_SCALE and MAX_D must be numbers");
  }
  if (c.max_disparity < 1) throw InputError("--case '" + spec + "': MAX_D must be >= 1");
  return c;
}

// 8-bit BGR of any image the data sets hold (16-bit or float TIFFs included).
cv::Mat toBgr8(const cv::Mat& img, const std::string& path) {
  cv::Mat m = img;
  if (m.depth() != CV_8U) {
    double lo, hi;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    m.convertTo(m, CV_8U, hi > 255 ? 255.0 / hi : 1.0);
  }
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.channels() != 3) throw InputError("image '" + path + "': unsupported channel count");
  return m;
}

cv::Mat gray8(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

// OpenCV's 16-bit fixed-point output (4 fractional bits) to our convention: NaN = none.
cv::Mat fromFixedPoint(const cv::Mat& d16) {
  cv::Mat out;
  d16.convertTo(out, CV_32F, 1.0 / 16.0);
  out.setTo(std::numeric_limits<float>::quiet_NaN(), d16 < 0);
  return out;
}

int roundUp16(int d) {
  return (d + 16) / 16 * 16;
}  // numDisparities covers 0..d

cv::Ptr<cv::StereoSGBM> makeSgbm(int max_d) {
  const int block = 5, cn = 1;
  return cv::StereoSGBM::create(0, roundUp16(max_d), block, 8 * cn * block * block,
                                32 * cn * block * block, 1, 63, 10, 100, 2,
                                cv::StereoSGBM::MODE_SGBM);
}

cv::Ptr<cv::stereo::StereoBinarySGBM> makeCensus(int max_d) {
  auto m = cv::stereo::StereoBinarySGBM::create(0, roundUp16(max_d), 9, 100, 1000, 1, 0, 5, 400, 2);
  m->setBinaryKernelType(cv::stereo::CV_MODIFIED_CENSUS_TRANSFORM);
  m->setSubPixelInterpolationMethod(cv::stereo::CV_SIMETRICV_INTERPOLATION);
  return m;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string p; std::getline(ss, p, ',');)
    if (!p.empty()) out.push_back(p);
  return out;
}

bool sameDisparity(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct Options {
  fs::path data = MSSTEREO_COMPARE_DATA_DIR;
  std::string config =
      std::string(MSSTEREO_COMPARE_SOURCE_DIR) + "/tools/configs/middlebury-indoor.yaml";
  std::vector<std::string> methods;
  std::vector<Case> extra;
  bool defaults = true, scaling = false;
  int runs = 3, threads = 0;
  std::string markdown, json, pictures;
};

// ---- comparison ------------------------------------------------------------------------------

std::vector<Result> runCase(const Case& c, const Options& o, const cv::Mat& gt,
                            const cv::Mat& visible, cv::Mat& rgb8_out, cv::Mat& classes_out) {
  const cv::Mat left = toBgr8(readImageChecked(c.left, "left image"), c.left);
  const cv::Mat right = toBgr8(readImageChecked(c.right, "right image"), c.right);
  if (left.size() != right.size() || left.size() != gt.size())
    throw InputError("case '" + c.name + "': left, right and ground truth differ in size");
  const cv::Mat gl = gray8(left), gr = gray8(right);
  rgb8_out = left;
  std::vector<Result> results;
  cv::Mat cpu_disparity;
  for (const std::string& m : o.methods) {
    Result r;
    r.method = m;
    if (m == "cpu" || m == "opencl" || m == "vulkan") {
      Config cfg = loadConfig(o.config);
      cfg.max_disparity = c.max_disparity;
      parseChoice(m, cfg.backend);
      cfg.threads = o.threads;
      Pipeline p(cfg);
      PipelineResult pr;
      r.median_ms = timeRuns(o.runs, [&] { pr = p.run(left, gr, true); });
      r.disparity = pr.disparity;
      r.method = "msstereo " + m;
      if (m == "cpu")
        cpu_disparity = pr.disparity, classes_out = pr.classes;
      else if (!cpu_disparity.empty())
        r.same_as_cpu = sameDisparity(pr.disparity, cpu_disparity) ? "yes" : "no";
    } else if (m == "sgbm") {
      auto sgbm = makeSgbm(c.max_disparity);
      cv::Mat d16;
      r.median_ms = timeRuns(o.runs, [&] {
        sgbm->compute(gl, gr, d16);
        r.disparity = fromFixedPoint(d16);
      });
      r.method = "OpenCV StereoSGBM";
    } else if (m == "census") {
      auto census = makeCensus(c.max_disparity);
      cv::Mat d16;
      r.median_ms = timeRuns(o.runs, [&] {
        census->compute(gl, gr, d16);
        r.disparity = fromFixedPoint(d16);
      });
      r.method = "OpenCV census (StereoBinarySGBM)";
    } else {
      throw InputError("--methods: unknown method '" + m + "' (cpu, opencl, vulkan, sgbm, census)");
    }
    r.all = scoreDisparity(r.disparity, gt);
    if (!visible.empty()) r.nonocc = scoreDisparity(r.disparity, gt, visible), r.has_nonocc = true;
    results.push_back(r);
  }
  return results;
}

void writePictures(const fs::path& dir, const std::string& stem, const Case& c, const cv::Mat& gt,
                   const cv::Mat& rgb8, const cv::Mat& classes,
                   const std::vector<Result>& results) {
  fs::create_directories(dir);
  const auto half = [](const cv::Mat& m) {
    cv::Mat s;
    cv::resize(m, s, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    return s;
  };
  const auto halfNearest = [](const cv::Mat& m) {
    cv::Mat s;
    cv::resize(m, s, cv::Size(), 0.5, 0.5, cv::INTER_NEAREST);
    return s;
  };
  writeImageAtomic((dir / (stem + "_gt.png")).string(),
                   colorizeDisparity(halfNearest(gt), c.max_disparity));
  for (const Result& r : results) {
    std::string key = r.method == "msstereo cpu"                ? "msstereo"
                      : r.method == "OpenCV StereoSGBM"         ? "sgbm"
                      : r.method.rfind("OpenCV census", 0) == 0 ? "census"
                                                                : "";
    if (key.empty()) continue;
    // Subsampled pictures keep the full-resolution values, so the scale bar reads true pixels.
    writeImageAtomic((dir / (stem + "_" + key + "_disparity.png")).string(),
                     colorizeDisparity(halfNearest(r.disparity), c.max_disparity));
    writeImageAtomic((dir / (stem + "_" + key + "_error.png")).string(),
                     halfNearest(renderErrorMap(r.disparity, gt)));
  }
  if (!classes.empty())
    writeImageAtomic((dir / (stem + "_overlay.png")).string(), half(renderOverlay(rgb8, classes)));
}

std::string stemOf(const std::string& name) {
  std::string s;
  for (char ch : name) s += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return s;
}

int runComparison(const Options& o) {
  std::vector<Case> cases = o.defaults ? defaultCases(o.data) : std::vector<Case>{};
  cases.insert(cases.end(), o.extra.begin(), o.extra.end());
  if (cases.empty()) throw InputError("no cases (use --case or drop --no-default-cases)");
  std::ostringstream md;
  nlohmann::json j = nlohmann::json::array();
  std::printf("%-22s %-34s %7s %7s %7s %7s %7s %9s %9s %9s %6s\n", "case", "method", "bad-1",
              "bad-2", "bad-4", "mean", "dens %", "nonocc b2", "ms", "x cpu", "=cpu");
  md << "| case | method | bad-1 % | bad-2 % | bad-4 % | mean error px | density % | bad-2 "
        "non-occluded % | time ms | time / msstereo cpu |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream pics;
  for (const Case& c : cases) {
    const cv::Mat gt =
        readDisparityMap(c.gt, c.gt_options, "ground truth of case '" + c.name + "'");
    cv::Mat visible;
    if (!c.occlusion.empty()) {
      visible = readImageChecked(c.occlusion, "occlusion mask");
      if (visible.channels() == 3) cv::cvtColor(visible, visible, cv::COLOR_BGR2GRAY);
      visible = visible == 255;
    } else if (!c.gt_right.empty()) {
      visible = nonOccludedFromRightView(
          gt, readDisparityMap(c.gt_right, c.gt_options, "right ground truth"));
    }
    cv::Mat rgb8, classes;
    const auto results = runCase(c, o, gt, visible, rgb8, classes);
    double cpu_ms = 0;
    for (const Result& r : results)
      if (r.method == "msstereo cpu") cpu_ms = r.median_ms;
    for (const Result& r : results) {
      const double ratio = cpu_ms > 0 ? r.median_ms / cpu_ms : 0;
      std::printf("%-22s %-34s %7.2f %7.2f %7.2f %7.2f %7.2f %9s %9.1f %9.2f %6s\n", c.name.c_str(),
                  r.method.c_str(), r.all.bad1, r.all.bad2, r.all.bad4, r.all.mean_error,
                  r.all.density, r.has_nonocc ? fmt("%.2f", r.nonocc.bad2).c_str() : "-",
                  r.median_ms, ratio, r.same_as_cpu.empty() ? "-" : r.same_as_cpu.c_str());
      const bool ours = r.method.rfind("msstereo", 0) == 0;
      md << "| " << c.name << " | " << r.method
         << (r.same_as_cpu.empty()    ? ""
             : r.same_as_cpu == "yes" ? " (= cpu output)"
                                      : " (differs from cpu!)")
         << " | " << fmt("%.1f", r.all.bad1) << " | " << (ours ? "**" : "")
         << fmt("%.1f", r.all.bad2) << (ours ? "**" : "") << " | " << fmt("%.1f", r.all.bad4)
         << " | " << fmt("%.2f", r.all.mean_error) << " | " << fmt("%.1f", r.all.density) << " | "
         << (r.has_nonocc ? fmt("%.1f", r.nonocc.bad2) : "-") << " | " << fmt("%.0f", r.median_ms)
         << " | " << (cpu_ms > 0 ? fmt("%.2f", ratio) : "-") << " |\n";
      nlohmann::json e = {{"case", c.name},
                          {"group", c.group},
                          {"method", r.method},
                          {"all", toJson(r.all)},
                          {"median_ms", r.median_ms},
                          {"runs", o.runs},
                          {"max_disparity", c.max_disparity}};
      if (r.has_nonocc) e["nonocc"] = toJson(r.nonocc);
      if (!r.same_as_cpu.empty()) e["same_as_cpu"] = r.same_as_cpu == "yes";
      j.push_back(e);
    }
    std::fflush(stdout);
    if (!o.pictures.empty()) {
      const std::string stem = stemOf(c.name);
      writePictures(o.pictures, stem, c, gt, rgb8, classes, results);
      const std::string p = fs::path(o.pictures).filename().string() + "/" + stem;
      pics << "| " << c.name << " | ![](" << p << "_gt.png) | ![](" << p
           << "_msstereo_disparity.png) | ![](" << p << "_sgbm_disparity.png) | ![](" << p
           << "_census_disparity.png) | ![](" << p << "_overlay.png) |\n"
           << "| error maps | | ![](" << p << "_msstereo_error.png) | ![](" << p
           << "_sgbm_error.png) | ![](" << p << "_census_error.png) | |\n";
    }
  }
  if (!pics.str().empty())
    md << "\n| case | ground truth | msstereo | OpenCV StereoSGBM | OpenCV census | msstereo "
          "classes overlay |\n"
       << "|---|---|---|---|---|---|\n"
       << pics.str();
  if (!o.markdown.empty()) writeTextAtomic(o.markdown, md.str());
  if (!o.json.empty()) writeTextAtomic(o.json, j.dump(2) + "\n");
  return 0;
}

// ---- scaling ---------------------------------------------------------------------------------

struct Frame {
  cv::Mat rgb, nir;
};

Frame scaledFrame(const fs::path& data, cv::Size size) {
  const fs::path d = data / "xspectral-middlebury/teddy";
  Frame f;
  f.rgb = toBgr8(readImageChecked((d / "rgb.png").string(), "scaling input"), "rgb");
  f.nir = gray8(toBgr8(readImageChecked((d / "nir.png").string(), "scaling input"), "nir"));
  cv::resize(f.rgb, f.rgb, size, 0, 0, cv::INTER_CUBIC);
  cv::resize(f.nir, f.nir, size, 0, 0, cv::INTER_CUBIC);
  return f;
}

// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y,
             double* intercept = nullptr) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i)
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  if (intercept) *intercept = (sy - b * sx) / n;
  return b;
}

int runScaling(const Options& o) {
  const std::vector<cv::Size> sizes = {{320, 256}, {640, 512}, {1280, 1024}, {2560, 2048}};
  const std::vector<int> disparities = {64, 100, 128, 256};
  const cv::Size dsize(1280, 1024);
  struct Time {
    double median = 0, cpu = 0;
    std::vector<StageTiming> stages;  // of the last run
  };
  nlohmann::json j = nlohmann::json::array();
  const auto measure = [&](const std::string& backend, cv::Size s, int d) {
    const Frame f = scaledFrame(o.data, s);
    Config cfg;
    cfg.max_disparity = d;
    parseChoice(backend, cfg.backend);
    cfg.threads = o.threads;
    Pipeline p(cfg);
    Time t;
    t.median = timeRuns(
        o.runs, [&] { t.stages = p.run(f.rgb, f.nir, true).timings; }, &t.cpu);
    std::printf("scaling %-7s %5dx%-5d %4d disparities: wall %9.1f ms, CPU %9.1f ms\n",
                backend.c_str(), s.width, s.height, d, t.median, t.cpu);
    std::fflush(stdout);
    j.push_back({{"backend", backend},
                 {"width", s.width},
                 {"height", s.height},
                 {"max_disparity", d},
                 {"median_ms", t.median},
                 {"cpu_ms", t.cpu},
                 {"runs", o.runs}});
    return t;
  };
  std::map<std::string, std::vector<Time>> by_size, by_disp;
  for (const std::string& b : o.methods) {
    for (const cv::Size& s : sizes) by_size[b].push_back(measure(b, s, 100));
    for (int d : disparities) by_disp[b].push_back(d == 100 ? by_size[b][2] : measure(b, dsize, d));
  }
  std::ostringstream md;
  md << "Per-frame time of the whole pipeline against image size (100 disparities), median of "
     << o.runs << " runs after a warm-up run: wall time, and in brackets the process CPU time "
     << "(all threads). The CPU time is what a frame costs and is far less disturbed by other "
     << "load than the wall time, so ns/pixel, ratios and fits use it:\n\n| size | Mpixel |";
  for (const auto& b : o.methods)
    md << " " << b << " wall (CPU) ms | " << b << " CPU ns/pixel | " << b
       << " CPU x previous size |";
  md << "\n|---|---|";
  for (size_t i = 0; i < o.methods.size(); ++i) md << "---|---|---|";
  md << "\n";
  for (size_t i = 0; i < sizes.size(); ++i) {
    const double px = double(sizes[i].area());
    md << "| " << sizes[i].width << "x" << sizes[i].height << " | " << fmt("%.2f", px / 1e6)
       << " |";
    for (const auto& b : o.methods) {
      const Time& t = by_size[b][i];
      md << " " << fmt("%.0f", t.median) << " (" << fmt("%.0f", t.cpu) << ") | "
         << fmt("%.0f", t.cpu * 1e6 / px) << " | "
         << (i ? fmt("%.2f", t.cpu / by_size[b][i - 1].cpu) : std::string("-")) << " |";
    }
    md << "\n";
  }
  md << "\nEach size step has 4x the pixels. Fit CPU time ~ pixels^a (least squares, log-log; a = "
        "1 is "
        "linear):";
  for (const auto& b : o.methods) {
    std::vector<double> lx, ly;
    for (size_t i = 0; i < sizes.size(); ++i)
      lx.push_back(std::log(double(sizes[i].area()))), ly.push_back(std::log(by_size[b][i].cpu));
    md << " " << b << " a = " << fmt("%.2f", slope(lx, ly)) << ";";
  }
  md << "\n\nPer-frame time against the number of disparities (1280x1024):\n\n| max disparity |";
  for (const auto& b : o.methods)
    md << " " << b << " wall (CPU) ms | " << b << " CPU x the 64-disparity frame |";
  md << "\n|---|";
  for (size_t i = 0; i < o.methods.size(); ++i) md << "---|---|";
  md << "\n";
  for (size_t i = 0; i < disparities.size(); ++i) {
    md << "| " << disparities[i] << " |";
    for (const auto& b : o.methods) {
      const Time& t = by_disp[b][i];
      md << " " << fmt("%.0f", t.median) << " (" << fmt("%.0f", t.cpu) << ") | "
         << fmt("%.2f", t.cpu / by_disp[b][0].cpu) << " |";
    }
    md << "\n";
  }
  md << "\nLinear fit of the CPU time = fixed + per-disparity cost x (max disparity + 1):";
  for (const auto& b : o.methods) {
    std::vector<double> x, y;
    for (size_t i = 0; i < disparities.size(); ++i)
      x.push_back(disparities[i] + 1.0), y.push_back(by_disp[b][i].cpu);
    double fixed = 0;
    const double per = slope(x, y, &fixed);
    md << " " << b << ": " << fmt("%.0f", fixed) << " ms + " << fmt("%.1f", per)
       << " ms per disparity (the disparity-dependent part is "
       << fmt("%.0f", 100.0 * per * 101 / (fixed + per * 101)) << " % of a 100-disparity frame);";
  }
  md << "\n\nStages of one 1280x1024 frame with 100 disparities (the last timed run), ms:\n\n| "
        "stage |";
  for (const auto& b : o.methods) md << " " << b << " |";
  md << "\n|---|";
  for (size_t i = 0; i < o.methods.size(); ++i) md << "---|";
  md << "\n";
  const auto& first = by_size[o.methods.front()][2].stages;
  for (size_t k = 0; k < first.size(); ++k) {
    md << "| " << first[k].stage << " |";
    for (const auto& b : o.methods) {
      const auto& st = by_size[b][2].stages;
      md << " "
         << (k < st.size() && st[k].stage == first[k].stage ? fmt("%.1f", st[k].milliseconds) : "-")
         << " |";
    }
    md << "\n";
  }
  std::cout << "\n" << md.str();
  if (!o.markdown.empty()) writeTextAtomic(o.markdown, md.str());
  if (!o.json.empty()) writeTextAtomic(o.json, j.dump(2) + "\n");
  return 0;
}

Options parseOptions(int argc, char** argv) {
  Options o;
  std::string methods;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError("option " + a + " needs a value");
      return argv[++i];
    };
    const auto number = [&](const std::string& v) {
      try {
        size_t used = 0;
        const int n = std::stoi(v, &used);
        if (used == v.size()) return n;
      } catch (const std::exception&) {
      }
      throw InputError("option " + a + " must be an integer, got '" + v + "'");
    };
    if (a == "--help" || a == "-h")
      std::cout << kUsage, std::exit(0);
    else if (a == "--data")
      o.data = value();
    else if (a == "--case")
      o.extra.push_back(parseCase(value()));
    else if (a == "--no-default-cases")
      o.defaults = false;
    else if (a == "--methods")
      methods = value();
    else if (a == "--runs")
      o.runs = number(value());
    else if (a == "--threads")
      o.threads = number(value());
    else if (a == "--config")
      o.config = value();
    else if (a == "--markdown")
      o.markdown = value();
    else if (a == "--json")
      o.json = value();
    else if (a == "--pictures")
      o.pictures = value();
    else if (a == "--scaling")
      o.scaling = true;
    else
      throw InputError("unknown option '" + a + "' (see msstereo_compare --help)");
  }
  if (o.runs < 1) throw InputError("--runs must be >= 1");
  o.methods = splitList(
      methods.empty() ? (o.scaling ? "cpu,opencl" : "cpu,opencl,vulkan,sgbm,census") : methods);
  for (const std::string& m : o.methods)
    if (m != "cpu" && m != "opencl" && m != "vulkan" &&
        (o.scaling || (m != "sgbm" && m != "census")))
      throw InputError("--methods: unknown method '" + m + "' (cpu, opencl, vulkan" +
                       (o.scaling ? "" : ", sgbm, census") + ")");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parseOptions(argc, argv);
    cv::setNumThreads(o.threads == 0 ? -1 : o.threads);
    return o.scaling ? runScaling(o) : runComparison(o);
  } catch (const InputError& e) {
    std::cerr << "msstereo_compare: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "msstereo_compare: internal error: " << e.what() << "\n";
    return 1;
  }
}
