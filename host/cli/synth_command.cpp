// `msstereo synth`: renders a named or file-described scene with its ground truth into a folder.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/scene.hpp"

namespace msstereo::cli {
namespace {

SceneSpec sceneFromArgument(const std::string& scene) {
  // A path (has a folder part, a YAML extension, or names an existing file) is a scene file.
  const std::filesystem::path p(scene);
  const std::string ext = p.extension().string();
  if (p.has_parent_path() || ext == ".yaml" || ext == ".yml" || std::filesystem::is_regular_file(p))
    return loadSceneSpec(scene);
  return namedScene(scene);
}

void applySizeOptions(const Arguments& a, const std::string& command, SceneSpec& spec) {
  if (!a.has("--width") && !a.has("--height")) return;
  const double aspect = static_cast<double>(spec.rig.height) / spec.rig.width;
  const int w = a.getInt(
      "--width", a.has("--height") ? static_cast<int>(std::lround(a.getInt("--height", 0) / aspect))
                                   : spec.rig.width);
  const int h = a.getInt("--height", static_cast<int>(std::lround(w * aspect)));
  if (w < 16 || w > 8192) throw InputError(command + ": --width must be in 16..8192");
  if (h < 16 || h > 8192) throw InputError(command + ": --height must be in 16..8192");
  resizeSceneRig(spec, w, h);
}

}  // namespace

int synthCommand(const std::vector<std::string>& args) {
  for (const auto& s : args)
    if (s == "--help") return std::cout << synthUsage(), 0;
  Arguments a("synth", args, {"--scene", "--out", "--seed", "--width", "--height"}, {"--list"});
  if (a.has("--list")) {
    for (const std::string& n : namedSceneNames())
      std::printf("%-22s %s\n", n.c_str(), namedScene(n).description.c_str());
    return 0;
  }
  SceneSpec spec = sceneFromArgument(a.require("--scene"));
  const std::string out = a.require("--out");
  if (a.has("--seed")) spec.seed = a.getUint32("--seed", spec.seed);
  applySizeOptions(a, "synth", spec);
  validateSceneSpec(spec, "synth: scene '" + spec.name + "'");

  const auto t0 = std::chrono::steady_clock::now();
  const RenderedScene scene = renderScene(spec);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  writeSceneFiles(out, spec, scene);

  double lo = 1e30, hi = -1e30;
  long known = 0, occluded = 0;
  for (int y = 0; y < scene.gt_disparity.rows; ++y)
    for (int x = 0; x < scene.gt_disparity.cols; ++x) {
      const float d = scene.gt_disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      ++known;
      occluded += scene.occlusion.at<std::uint8_t>(y, x) != 0;
      lo = std::min(lo, static_cast<double>(d));
      hi = std::max(hi, static_cast<double>(d));
    }
  std::printf("scene %s (seed %u): %dx%d, f = %g px, baseline %g m, rendered in %.0f ms\n",
              spec.name.c_str(), spec.seed, spec.rig.width, spec.rig.height, spec.rig.focal_px,
              spec.rig.baseline_m, ms);
  if (known > 0) {
    std::printf(
        "ground truth: disparity %.2f .. %.2f px on %ld pixels, %.1f %% occluded, "
        "%d thin-object pixels\n",
        lo, hi, known, 100.0 * occluded / known, cv::countNonZero(scene.thin_mask));
  }
  std::cout << "wrote " << out << "/ (";
  for (const std::string& n : sceneFileNames()) std::cout << (n == "rgb.png" ? "" : " ") << n;
  std::cout << ")\n";
  return 0;
}

}  // namespace msstereo::cli
