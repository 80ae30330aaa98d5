// `msstereo process --pairs DIR`: a folder of pairs (as `msstereo capture` records them) through
// one Pipeline, so buffers, kernels and the rectification maps are made once; each frame's files
// are written on a writer thread while the next frame is computed.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "cli/process_command.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"

namespace fs = std::filesystem;

namespace msstereo::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void onInterrupt(int) {
  g_interrupted = 1;
}

// SIGINT sets a flag for the length of the run; the previous handler comes back afterwards.
class InterruptFlag {
 public:
  InterruptFlag() {
    g_interrupted = 0;
    previous_ = std::signal(SIGINT, onInterrupt);
  }
  ~InterruptFlag() { std::signal(SIGINT, previous_); }
  bool raised() const { return g_interrupted != 0; }

 private:
  void (*previous_)(int) = SIG_DFL;
};

struct PairFiles {
  std::string name, rgb, nir;
};

// NNNNNN_rgb.EXT with its NNNNNN_nir.EXT (png, tiff or tif), sorted by name. An RGB image
// without its NIR one (a capture stopped between the two files) is left out with a notice.
std::vector<PairFiles> listPairs(const std::string& dir, bool quiet) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("process --pairs '" + dir + "': not a folder");
  static const std::regex kImage(R"((\d+)_(rgb|nir)\.(png|tiff|tif))");
  std::map<std::string, PairFiles> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (!e.is_regular_file() || !std::regex_match(file, m, kImage)) continue;
    PairFiles& p = found[m[1]];
    p.name = m[1];
    (m[2] == "rgb" ? p.rgb : p.nir) = e.path().string();
  }
  std::vector<PairFiles> pairs;
  for (auto& [name, p] : found) {
    if (!p.rgb.empty() && !p.nir.empty()) {
      pairs.push_back(p);
    } else if (!quiet) {
      std::cerr << "notice: pair " << name << " in '" << dir << "' has no "
                << (p.rgb.empty() ? "RGB" : "NIR") << " image; left out\n";
    }
  }
  if (pairs.empty())
    throw InputError("process --pairs '" + dir +
                     "': no NNNNNN_rgb.png / NNNNNN_nir.png pairs (png, tiff or tif) in it");
  return pairs;
}

void showProgress(std::size_t done, std::size_t total, double seconds) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(1, total));
  const double fps = seconds > 0 ? done / seconds : 0.0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu frames, %.2f frames/s", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '-').c_str(), done, total, fps);
  std::fflush(stderr);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int runProcessPairs(const ProcessRequest& request, const std::string& pairs_dir) {
  const std::vector<PairFiles> pairs = listPairs(pairs_dir, request.quiet);
  const fs::path root = request.out_dir.empty() ? fs::path(pairs_dir) : fs::path(request.out_dir);
  // Made once the config is checked (the Pipeline, at the first frame), so a bad value leaves
  // no output folder behind.
  const auto makeFolders = [&] {
    std::error_code ec;
    fs::create_directories(root / "frames", ec);
    if (ec)
      throw InputError("output folder '" + (root / "frames").string() + "': cannot create (" +
                       ec.message() + ")");
  };

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const InterruptFlag interrupt;
  // Made with the first frame: the calibration may carry the gray card's rows (makeRectifier).
  Config config = request.config;
  std::optional<Pipeline> pipeline;
  std::optional<Rectifier> rect;
  OutputWriter writer(request.outputs);
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> totals;
  bool interrupted = false;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (interrupt.raised()) {
      interrupted = true;
      break;
    }
    const auto frame_start = Clock::now();
    ProcessRequest frame_request = request;
    frame_request.rgb_path = pairs[i].rgb;
    frame_request.nir_path = pairs[i].nir;
    frame_request.repeat = 1;
    InputPair pair = readInputPair(pairs[i].rgb, pairs[i].nir, frame_request);
    const double read_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - frame_start).count();
    if (!rect && !request.calib_path.empty())
      rect = makeRectifier(request, pair.rgb.size(), &config);
    const bool first = !pipeline;
    if (first) {
      pipeline.emplace(makePipeline(request, config));  // the config's one check
      makeFolders();
    }
    checkMatchableArea(config, pair.rgb.size(), request.quiet);
    ProcessOutcome out;
    out.read_ms = read_ms;
    out.config = config;
    out.geometry = rectifyPair(request, rect, pair);
    // The working memory's page faults before the first frame, as in a single process call; a
    // later frame of another size reallocates inside run().
    if (first) pipeline->prepare(pair.rgb.size());
    out.result = pipeline->run(pair.rgb, pair.nir, out.geometry.rgb_is_left);
    addTraversability(out.result, out.geometry, config.traversability);
    out.median = out.result.timings;
    for (const auto& s : out.median) {
      out.median_total_ms += s.milliseconds;
      out.median_total_cpu_ms += s.cpu_milliseconds;
    }
    out.first_total_ms = out.median_total_ms;
    totals.push_back(out.median_total_ms);
    const std::string report = buildReport(frame_request, out);
    const fs::path frame_dir = root / "frames" / pairs[i].name;
    // Waits for the frame before (so at most one frame's result is held for writing).
    writer.submit(frame_dir.string(), std::move(out.result), out.geometry, config.max_disparity,
                  report);
    frames.push_back(
        {{"name", pairs[i].name},
         {"rgb", pairs[i].rgb},
         {"nir", pairs[i].nir},
         {"dir", (fs::path("frames") / pairs[i].name).string()},
         {"pipeline_ms", out.median_total_ms},
         {"read_and_pipeline_ms",
          std::chrono::duration<double, std::milli>(Clock::now() - frame_start).count()}});
    if (!request.quiet)
      showProgress(i + 1, pairs.size(),
                   std::chrono::duration<double>(Clock::now() - start).count());
  }
  writer.wait();
  makeFolders();  // interrupted before the first frame: the summary still goes to ROOT
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (!request.quiet) std::cerr << "\n";

  nlohmann::json summary;
  summary["msstereo_version"] = MSSTEREO_VERSION;
  summary["pairs_dir"] = pairs_dir;
  summary["backend"] = toString(request.config.backend);
  summary["pairs_found"] = pairs.size();
  summary["frames_processed"] = frames.size();
  summary["interrupted"] = interrupted;
  summary["wall_s"] = wall_s;
  summary["wall_ms_per_frame"] = frames.empty() ? 0.0 : 1000.0 * wall_s / frames.size();
  summary["frames_per_second"] = wall_s > 0 ? frames.size() / wall_s : 0.0;
  summary["first_frame_ms"] = totals.empty() ? 0.0 : totals.front();
  summary["pipeline_ms_median"] = median(totals);
  summary["peak_rss_mb"] = peakRssMb();
  summary["frames"] = frames;
  writeTextAtomic((root / "summary.json").string(), summary.dump(2) + "\n");
  if (!request.quiet)
    std::cout << "msstereo process --pairs: " << frames.size() << "/" << pairs.size()
              << " frames in " << wall_s << " s (" << summary["frames_per_second"].get<double>()
              << " frames/s), outputs in " << (root / "frames").string() << "/\n";
  return interrupted ? 130 : 0;
}

}  // namespace msstereo::cli
