// The capture loop of `msstereo capture`: pairs -> gray-card gains -> recording -> exposure
// update, optionally rectification and the pipeline per pair; status line; capture.json.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "msstereo/acquisition.hpp"
#include "msstereo/calibration.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

using Clock = std::chrono::steady_clock;

void onStopSignal(int) {
  captureStopRequested().store(true);
}

/// Installs the SIGINT/SIGTERM handler for the lifetime of the object and restores the old one.
class SignalScope {
 public:
  explicit SignalScope(bool active) : active_(active) {
    if (!active_) return;
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalScope() {
    if (!active_) return;
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  bool active_;
  struct sigaction old_int_ {
  }, old_term_{};
};

nlohmann::json statsJson(const AcquisitionStats& s) {
  return {{"pairs", s.pairs},
          {"frames", {{"rgb", s.frames_rgb}, {"nir", s.frames_nir}}},
          {"dropped", {{"rgb", s.dropped_rgb}, {"nir", s.dropped_nir}}},
          {"unpaired", {{"rgb", s.unpaired_rgb}, {"nir", s.unpaired_nir}}}};
}

/// Rectification and the pipeline for --process, set up on the first pair (its size).
struct Processor {
  const CaptureRequest& request;
  Config config;
  std::optional<Rectifier> rectifier;
  std::optional<Pipeline> pipeline;
  StereoGeometry geometry;

  explicit Processor(const CaptureRequest& r) : request(r) {
    if (!r.pipeline_config.empty()) config = readConfigFile(r.pipeline_config);
    if (r.max_disparity > 0) config.max_disparity = r.max_disparity;
    // Checked before the cameras start (the Pipeline, made with the first pair, checks again).
    validateConfig(config);
    if (!r.process && !r.calib_path.empty())
      throw InputError(
          "--calib rectifies the pairs for --process; the recording keeps the raw "
          "frames (add --process, or leave --calib out)");
    if (r.process && r.calib_path.empty() && !(r.focal_px > 0 && r.baseline_m > 0))
      throw InputError("--process needs --calib, or --focal and --baseline for rectified cameras");
  }

  void setUp(cv::Size size) {
    geometry = StereoGeometry{request.focal_px, request.baseline_m, -1, -1, request.rgb_is_left};
    if (!request.calib_path.empty()) {
      const StereoCalibration calib = loadCalibrationPath(request.calib_path, size);
      if (calib.image_size != size)
        throw InputError("calibration '" + request.calib_path + "' is for " +
                         std::to_string(calib.image_size.width) + "x" +
                         std::to_string(calib.image_size.height) + " images, the cameras give " +
                         std::to_string(size.width) + "x" + std::to_string(size.height));
      applyCalibrationGrayCard(calib, config);  // as `process --calib`
      rectifier = Rectifier::create(calib, request.rgb_is_left);
      geometry = rectifier->geometry;
      geometry.rgb_is_left = request.rgb_is_left;
    }
    if (config.max_disparity >= size.width)
      throw InputError("--max-disparity " + std::to_string(config.max_disparity) +
                       " must be smaller than the image width " + std::to_string(size.width));
    if (request.process) pipeline.emplace(config);
  }

  /// The pair as the matcher sees it: rectified (with --calib), gray-card gains applied.
  void run(const FramePair& pair, const std::vector<double>& rgb_gains, double nir_gain,
           const std::string& dir, std::uint64_t index) {
    cv::Mat rgb = applyChannelGains(pair.rgb.image, rgb_gains);
    cv::Mat nir = applyChannelGains(pair.nir.image, {nir_gain});
    if (rgb.channels() != 3)
      throw InputError("--process needs a colour RGB camera; it delivers " +
                       std::to_string(rgb.channels()) + " channel(s) (" + pair.rgb.pixel_format +
                       ")");
    if (nir.channels() == 3) nir = toGray(to8Bit(nir));
    if (rectifier) {
      if (request.rgb_is_left)
        rectifier->rectify(rgb, nir, rgb, nir);
      else
        rectifier->rectify(nir, rgb, nir, rgb);
    }
    PipelineResult result = pipeline->run(rgb, nir, request.rgb_is_left);
    addTraversability(result, geometry, config.traversability);
    nlohmann::json report = {{"pair", index},
                             {"image", {{"width", rgb.cols}, {"height", rgb.rows}}},
                             {"rectified_with", request.calib_path},
                             {"focal_px", geometry.focal_px},
                             {"baseline_m", geometry.baseline_m},
                             {"max_disparity", config.max_disparity},
                             {"gray_card_rows", config.exclusion.gray_card_rows}};
    for (const auto& t : result.timings) report["timings_ms"][t.stage] = t.milliseconds;
    writeOutputs(dir, result, geometry, config.max_disparity, report.dump(2) + "\n", {},
                 request.outputs);
  }
};

std::string frameName(std::uint64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06llu", static_cast<unsigned long long>(index));
  return name;
}

}  // namespace

std::atomic<bool>& captureStopRequested() {
  static std::atomic<bool> flag{false};
  return flag;
}

CaptureResult runCapture(const CaptureRequest& request) {
  const AcquisitionConfig& config = request.config;
  if (request.out_dir.empty()) throw InputError("--out DIR is required");
  if (request.frames < 0) throw InputError("--frames must be 0 (until stopped) or positive");
  if (config.on_camera_lost != "stop" && config.on_camera_lost != "wait")
    throw InputError("on_camera_lost must be 'stop' or 'wait', not '" + config.on_camera_lost +
                     "'");
  if (config.image_format != "png" && config.image_format != "tiff")
    throw InputError("image_format must be 'png' or 'tiff', not '" + config.image_format + "'");
  exposureWeights(config.exposure);
  Processor processor(request);

  captureStopRequested().store(false);
  const SignalScope signals(request.handle_signals);
  const bool tty = isatty(STDERR_FILENO);
  std::vector<std::string> notices;
  CameraPair cameras(config, &notices);
  for (const auto& n : notices)
    if (!request.quiet) std::cerr << "notice: " << n << "\n";

  std::optional<PidController> pid_rgb, pid_nir;
  const auto makeControllers = [&] {
    if (!config.exposure.enabled) return;
    const auto [rlo, rhi] = cameras.exposureRange(true);
    const auto [nlo, nhi] = cameras.exposureRange(false);
    pid_rgb.emplace(config.exposure, cameras.exposure(true), rlo, rhi);
    pid_nir.emplace(config.exposure, cameras.exposure(false), nlo, nhi);
  };
  makeControllers();

  const std::string pairs_dir = (std::filesystem::path(request.out_dir) / "pairs").string();
  CaptureResult result;
  std::vector<double> rgb_gains = {1.0, 1.0, 1.0};
  double nir_gain = 1.0;
  bool set_up = false;
  const auto start = Clock::now();
  std::uint64_t lost_events = 0;
  // A camera stopped answering: true = reconnected (go on), false = the capture ends.
  const auto handleLost = [&](const CameraLostError& e) {
    ++lost_events;
    if (!request.quiet) std::cerr << (tty ? "\n" : "") << "capture: " << e.what() << "\n";
    if (config.on_camera_lost == "stop") {
      result.camera_lost = true;
      result.end_reason = std::string("camera lost: ") + e.what();
      return false;
    }
    // wait: reopen both cameras until they answer again or the time is up.
    const auto deadline =
        Clock::now() + std::chrono::milliseconds(int64_t(config.reconnect_timeout_s * 1000));
    std::string last = e.what();
    while (Clock::now() < deadline && !captureStopRequested()) {
      try {
        cameras.reopen();
        if (!request.quiet) std::cerr << "capture: cameras back, continuing\n";
        makeControllers();
        return true;
      } catch (const std::exception& again) {
        last = again.what();
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    }
    result.camera_lost = !captureStopRequested();
    result.end_reason = captureStopRequested()
                            ? "interrupted"
                            : "camera lost: " + std::string(e.what()) + "; not back within " +
                                  std::to_string(config.reconnect_timeout_s) + " s (" + last + ")";
    return false;
  };
  while (request.frames == 0 || result.recorded < std::uint64_t(request.frames)) {
    if (captureStopRequested()) {
      result.end_reason = "interrupted";
      break;
    }
    FramePair pair;
    try {
      pair = cameras.next();
    } catch (const CameraLostError& e) {
      if (handleLost(e)) continue;
      break;
    }
    if (!set_up) {
      // Everything that can reject the input happens before the first file is written.
      if (pair.rgb.image.size() != pair.nir.image.size() && request.process)
        throw InputError("RGB camera gives " + std::to_string(pair.rgb.image.cols) + "x" +
                         std::to_string(pair.rgb.image.rows) + " images, NIR camera " +
                         std::to_string(pair.nir.image.cols) + "x" +
                         std::to_string(pair.nir.image.rows) + "; --process needs equal sizes");
      if (request.process) processor.setUp(pair.rgb.image.size());
      set_up = true;
    }
    if (config.gray_card.enabled) {
      try {
        rgb_gains =
            grayCardGains(pair.rgb.image, grayCardRect(config.gray_card, pair.rgb.image.size()),
                          pair.rgb.image.channels() == 3
                              ? config.gray_card.rgb_reference
                              : std::vector<double>{config.gray_card.rgb_reference[1]});
        nir_gain =
            grayCardGains(pair.nir.image, grayCardRect(config.gray_card, pair.nir.image.size()),
                          {config.gray_card.nir_reference})[0];
      } catch (const InputError& e) {
        // Keep the last good gains: one badly exposed frame must not stop a run.
        if (!request.quiet) std::cerr << (tty ? "\n" : "") << "notice: " << e.what() << "\n";
      }
    }
    const std::uint64_t index = result.recorded;
    recordPair(pairs_dir, index, pair, rgb_gains, nir_gain, config.image_format);
    ++result.recorded;
    if (request.process)
      processor.run(pair, rgb_gains, nir_gain,
                    (std::filesystem::path(request.out_dir) / "frames" / frameName(index)).string(),
                    index);
    if (pid_rgb) {
      const cv::Mat rgb8 = to8Bit(pair.rgb.image);
      cv::Mat sky;
      if (rgb8.channels() == 3 && processor.config.sky.enabled)
        sky = exposureSkyMask(rgb8, processor.config.sky);
      const double l_rgb = weightedLuminance(rgb8, sky, config.exposure);
      if (!sky.empty() && sky.size() != pair.nir.image.size())
        cv::resize(sky, sky, pair.nir.image.size(), 0, 0, cv::INTER_NEAREST);
      const double l_nir = weightedLuminance(to8Bit(pair.nir.image), sky, config.exposure);
      try {
        cameras.setExposure(true, pid_rgb->update(l_rgb));
        cameras.setExposure(false, pid_nir->update(l_nir));
      } catch (const CameraLostError& e) {
        if (!handleLost(e)) break;
      }
    }
    if (!request.quiet && (tty || result.recorded % 10 == 0)) {
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      const auto& s = cameras.stats();
      char line[256];
      std::snprintf(line, sizeof line,
                    "pairs %llu  %.1f fps  dropped %llu/%llu  unpaired %llu/%llu  exposure "
                    "%.0f/%.0f us",
                    static_cast<unsigned long long>(result.recorded), result.recorded / seconds,
                    static_cast<unsigned long long>(s.dropped_rgb),
                    static_cast<unsigned long long>(s.dropped_nir),
                    static_cast<unsigned long long>(s.unpaired_rgb),
                    static_cast<unsigned long long>(s.unpaired_nir), pair.rgb.exposure_us,
                    pair.nir.exposure_us);
      std::cerr << (tty ? "\r" : "") << line << (tty ? "" : "\n") << std::flush;
    }
  }
  if (result.end_reason.empty()) result.end_reason = "frames";
  cameras.finish();
  result.stats = cameras.stats();
  if (!request.quiet) {
    if (tty) std::cerr << "\n";
    std::cerr << "capture: " << result.recorded << " pairs recorded in " << pairs_dir << " ("
              << result.end_reason << "); dropped " << result.stats.dropped_rgb << "/"
              << result.stats.dropped_nir << ", unpaired " << result.stats.unpaired_rgb << "/"
              << result.stats.unpaired_nir << " (RGB/NIR)\n";
  }
  const nlohmann::json summary = {{"recorded_pairs", result.recorded},
                                  {"end_reason", result.end_reason},
                                  {"camera_lost", result.camera_lost},
                                  {"camera_lost_events", lost_events},
                                  {"rgb_camera", config.rgb.id},
                                  {"nir_camera", config.nir.id},
                                  {"trigger", config.trigger},
                                  {"pair_tolerance_ms", config.pair_tolerance_ms},
                                  {"notices", notices},
                                  {"stats", statsJson(result.stats)}};
  std::error_code ec;  // no pair recorded: the folder may not exist yet
  std::filesystem::create_directories(request.out_dir, ec);
  if (ec)
    throw InputError("output folder '" + request.out_dir + "': cannot create (" + ec.message() +
                     ")");
  writeTextAtomic((std::filesystem::path(request.out_dir) / "capture.json").string(),
                  summary.dump(2) + "\n");
  return result;
}

}  // namespace msstereo
