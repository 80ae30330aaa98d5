// `msstereo capture`: options -> CaptureRequest -> runCapture.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/acquisition.hpp"
#include "msstereo/outputs.hpp"

namespace msstereo::cli {
namespace {

// What a capture writes into its folder (run_capture): pairs/, frames/ (with --process) and
// capture.json.
const char* const kCaptureEntries[] = {"pairs", "frames", "capture.json"};

// The folder must be one we can write, and empty: a second capture into it would overwrite pairs
// 0..N-1, keep the rest and describe only itself in capture.json. --overwrite removes the
// earlier capture's entries (nothing else) first.
void prepareOutputFolder(const std::string& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) {
    // Created by the capture once the cameras are open; here only its nearest existing parent
    // must be a writable folder.
    fs::path parent = fs::absolute(dir, ec).parent_path();
    while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.root_path())
      parent = parent.parent_path();
    if (!fs::is_directory(parent, ec) || ::access(parent.c_str(), W_OK | X_OK) != 0)
      throw InputError("--out '" + dir + "': cannot create the folder ('" + parent.string() +
                       "' is not a writable folder)");
    return;
  }
  if (!fs::is_directory(st)) throw InputError("--out '" + dir + "': exists and is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError("--out '" + dir + "': the folder is not writable");
  if (fs::is_empty(dir, ec)) return;
  if (!overwrite)
    throw InputError("--out '" + dir +
                     "': the folder is not empty (an earlier capture?); choose a new folder, or "
                     "pass --overwrite to replace an earlier capture there");
  for (const char* entry : kCaptureEntries) {
    fs::remove_all(fs::path(dir) / entry, ec);
    if (ec)
      throw InputError("--out '" + dir + "': cannot remove the earlier '" + entry + "' (" +
                       ec.message() + ")");
  }
}

}  // namespace

int captureCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << captureUsage();
    return 0;
  }
  const Arguments a("capture", args,
                    {"--rgb-camera", "--nir-camera", "--out", "--frames", "--config", "--trigger",
                     "--on-camera-lost", "--format", "--calib", "--focal", "--baseline",
                     "--pipeline-config", "--max-disparity", "--rgb-side", "--outputs"},
                    {"--fake", "--process", "--quiet", "--overwrite"});
  CaptureRequest request;
  AcquisitionConfig& config = request.config;
  if (a.has("--config")) config = loadAcquisitionConfig(a.get("--config"));
  if (a.has("--fake")) {
    if (a.has("--rgb-camera") || a.has("--nir-camera"))
      throw InputError("--fake replaces --rgb-camera and --nir-camera; give one or the other");
    config.rgb.id = "fake:RGB";
    config.nir.id = "fake:NIR";
    for (CameraSettings* c : {&config.rgb, &config.nir}) {
      if (c->width <= 0) c->width = 320;
      if (c->height <= 0) c->height = 240;
    }
    if (config.rgb.pixel_format.empty()) config.rgb.pixel_format = "BayerRG8";
    if (config.nir.pixel_format.empty()) config.nir.pixel_format = "Mono8";
    if (config.software_trigger_frame_rate <= 0) config.software_trigger_frame_rate = 200;
  }
  if (a.has("--rgb-camera")) config.rgb.id = a.get("--rgb-camera");
  if (a.has("--nir-camera")) config.nir.id = a.get("--nir-camera");
  if (config.rgb.id.empty() || config.nir.id.empty())
    throw InputError(
        "give --rgb-camera ID and --nir-camera ID (see 'msstereo cameras'), or --fake");
  if (a.has("--trigger")) config.trigger = a.get("--trigger");
  if (a.has("--on-camera-lost")) config.on_camera_lost = a.get("--on-camera-lost");
  if (a.has("--format")) config.image_format = a.get("--format");
  request.out_dir = a.require("--out");
  request.frames = a.getInt("--frames", 0, 0, 1000000000);
  request.process = a.has("--process");
  if (a.has("--outputs")) {
    if (!request.process) throw InputError("capture: --outputs goes with --process");
    request.outputs = selectOutputs(a.get("--outputs"), "capture: --outputs");
  }
  request.calib_path = a.get("--calib");
  // The same ranges as `process` (a value out of them was silently replaced by the default).
  request.focal_px = a.getDouble("--focal", 0, 1e-3, 1e7);
  request.baseline_m = a.getDouble("--baseline", 0, 1e-3, 100.0);
  request.pipeline_config = a.get("--pipeline-config");
  request.max_disparity = a.getInt("--max-disparity", 0, 1, 4096);
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right")
    throw InputError("--rgb-side must be 'left' or 'right', not '" + side + "'");
  request.rgb_is_left = side == "left";
  request.quiet = a.has("--quiet");
  if (request.process && config.rgb.pixel_format.rfind("Mono", 0) == 0)
    throw InputError("--process needs a colour RGB camera; rgb_camera.pixel_format is '" +
                     config.rgb.pixel_format + "'");
  prepareOutputFolder(request.out_dir, a.has("--overwrite"));
  const CaptureResult result = runCapture(request);
  return result.camera_lost ? 3 : 0;
}

}  // namespace msstereo::cli
