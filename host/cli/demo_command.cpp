// `msstereo demo`: the README's first command. Renders a built-in simulated scene at reduced size,
// writes it as `msstereo synth` does, runs `process` on it exactly as a user would, and scores the
// result against the scene's ground truth.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/process_command.hpp"
#include "cli/usage.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/scene_scores.hpp"

namespace fs = std::filesystem;

namespace msstereo::cli {

int demoCommand(const std::vector<std::string>& args) {
  for (const auto& s : args)
    if (s == "--help") return std::cout << demoUsage(), 0;
  Arguments a("demo", args, {"--out", "--scene", "--seed", "--threads"}, {});
  const std::string out = a.get("--out", "msstereo-demo");
  SceneSpec spec = namedScene(a.get("--scene", "post-hedge"));
  spec.seed = a.getUint32("--seed", 1);
  // Every option is checked before anything is rendered or written (the scene files come before
  // runProcess, whose Pipeline checks the config again).
  ProcessRequest req;
  req.config.max_disparity = 64;
  req.config.threads = a.getInt("--threads", 0);
  validateConfig(req.config);
  // Half the rig's resolution keeps the demo to a few seconds; the focal length halves with it.
  resizeSceneRig(spec, 640, 512);
  // No gray card: the sky mask floods from the image's top row, which the card would cover (the
  // named scenes keep the card; their sky is then missed, see README "Scene simulator").
  spec.rig.gray_card_rows = 0;

  std::cout << "rendering scene " << spec.name << " " << spec.rig.width << "x" << spec.rig.height
            << " (seed " << spec.seed << ") ...\n";
  const RenderedScene scene = renderScene(spec);
  const std::string in_dir = (fs::path(out) / "input").string();
  writeSceneFiles(in_dir, spec, scene);
  const std::string rgb = in_dir + "/rgb.png", nir = in_dir + "/nir.png";

  req.rgb_path = rgb;
  req.nir_path = nir;
  req.out_dir = (fs::path(out) / "output").string();
  req.geometry = scene.geometry;
  std::cout << "running: msstereo process --rgb " << rgb << " --nir " << nir << " --out "
            << req.out_dir << " --rectified --focal " << scene.geometry.focal_px << " --baseline "
            << scene.geometry.baseline_m << " --max-disparity 64\n";
  const ProcessOutcome res = runProcess(req);

  const SceneScores s = scoreScene(res.result.disparity, res.result.classes, scene.gt_disparity,
                                   scene.classes, scene.thin_mask, scene.occlusion);
  const DisparityScores& d = s.disparity;
  std::printf("\ndisparity vs ground truth (%ld known pixels seen by both cameras):\n", d.known);
  std::printf(
      "  bad-1 %.1f %%  bad-2 %.1f %%  bad-4 %.1f %%  mean error %.2f px  density %.1f %%\n",
      d.bad1, d.bad2, d.bad4, d.mean_error, d.density);
  if (s.thin_pixels > 0) {
    std::printf("thin objects: %.1f %% of %ld pixels within 2 px\n", s.thin_recall, s.thin_pixels);
  }
  std::printf("classes (IoU): vegetation %.1f %%, non-vegetation %.1f %%, sky %.1f %%\n",
              s.iou_vegetation, s.iou_non_vegetation, s.iou_sky);
  std::printf("frame time %.0f ms (%d superpixels)\n", res.median_total_ms, res.result.superpixels);
  std::cout << "inputs:  " << in_dir << "/ (rgb.png nir.png gt.pfm gt_classes.png ...)\n";
  std::cout << "outputs: " << req.out_dir
            << "/ (overlay.png disparity.png clouds report.json ...)\n";
  return 0;
}

}  // namespace msstereo::cli
