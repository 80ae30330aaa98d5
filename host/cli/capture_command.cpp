// `msstereo capture`: options -> CaptureRequest -> runCapture.
#include <algorithm>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/acquisition.hpp"

namespace msstereo::cli {

int captureCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << captureUsage();
    return 0;
  }
  const Arguments a("capture", args,
                    {"--rgb-camera", "--nir-camera", "--out", "--frames", "--config", "--trigger",
                     "--on-camera-lost", "--format", "--calib", "--focal", "--baseline",
                     "--pipeline-config", "--max-disparity", "--rgb-side"},
                    {"--fake", "--process", "--quiet"});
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
  request.frames = a.getInt("--frames", 0);
  request.process = a.has("--process");
  request.calib_path = a.get("--calib");
  request.focal_px = a.getDouble("--focal", 0);
  request.baseline_m = a.getDouble("--baseline", 0);
  request.pipeline_config = a.get("--pipeline-config");
  request.max_disparity = a.getInt("--max-disparity", 0);
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right")
    throw InputError("--rgb-side must be 'left' or 'right', not '" + side + "'");
  request.rgb_is_left = side == "left";
  request.quiet = a.has("--quiet");
  const CaptureResult result = runCapture(request);
  return result.camera_lost ? 3 : 0;
}

}  // namespace msstereo::cli
