// `msstereo demo`: the README's first command. Renders the built-in scene, runs `process` on it
// exactly as a user would, and scores the result against the scene's ground truth.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/process_command.hpp"
#include "cli/usage.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/synth.hpp"

namespace fs = std::filesystem;

namespace msstereo::cli {

int demoCommand(const std::vector<std::string>& args) {
  for (const auto& s : args)
    if (s == "--help") return std::cout << demoUsage(), 0;
  Arguments a("demo", args, {"--out", "--seed", "--threads"}, {});
  const std::string out = a.get("--out", "msstereo-demo");
  SynthOptions opt;
  const int seed = a.getInt("--seed", 1);
  if (seed < 0) throw InputError("demo: --seed must be >= 0");
  opt.seed = static_cast<std::uint32_t>(seed);

  std::cout << "rendering demo scene " << opt.width << "x" << opt.height << " (seed " << opt.seed
            << ") ...\n";
  const SynthScene scene = renderDemoScene(opt);
  const std::string in_dir = (fs::path(out) / "input").string();
  std::error_code ec;
  fs::create_directories(in_dir, ec);
  if (ec) throw InputError("demo: cannot create '" + in_dir + "' (" + ec.message() + ")");
  const std::string rgb = in_dir + "/rgb.png", nir = in_dir + "/nir.png";
  writeImageAtomic(rgb, scene.rgb);
  writeImageAtomic(nir, scene.nir);
  writePfm(in_dir + "/gt.pfm", scene.gt_disparity);
  writeImageAtomic(in_dir + "/gt_classes.png", scene.gt_classes);

  ProcessRequest req;
  req.rgb_path = rgb;
  req.nir_path = nir;
  req.out_dir = (fs::path(out) / "output").string();
  req.geometry = scene.geometry;
  req.config.max_disparity = 64;
  req.config.threads = a.getInt("--threads", 0);
  std::cout << "running: msstereo process --rgb " << rgb << " --nir " << nir << " --out "
            << req.out_dir << " --rectified --focal " << scene.geometry.focal_px << " --baseline "
            << scene.geometry.baseline_m << " --max-disparity 64\n";
  const ProcessOutcome res = runProcess(req);

  const DisparityScores s = scoreDisparity(res.result.disparity, scene.gt_disparity);
  long inter = 0, uni = 0, agree = 0, both = 0;
  const cv::Mat& cls = res.result.classes;
  for (int y = 0; y < cls.rows; ++y)
    for (int x = 0; x < cls.cols; ++x) {
      const int c = cls.at<std::uint8_t>(y, x), g = scene.gt_classes.at<std::uint8_t>(y, x);
      const bool pv = c == kClassVegetation, gv = g == kClassVegetation;
      inter += pv && gv;
      uni += pv || gv;
      if ((c == kClassVegetation || c == kClassNonVegetation) && g != kClassSky) {
        ++both;
        agree += c == g;
      }
    }
  std::printf("\ndisparity vs ground truth (%ld known pixels):\n", s.known);
  std::printf("  bad-1 %.1f %%  bad-2 %.1f %%  bad-4 %.1f %%  mean error %.2f px  density %.1f %%\n",
              s.bad1, s.bad2, s.bad4, s.mean_error, s.density);
  std::printf("vegetation: IoU %.1f %%, class accuracy %.1f %% over %ld classified pixels\n",
              uni ? 100.0 * inter / uni : 0.0, both ? 100.0 * agree / both : 0.0, both);
  std::printf("frame time %.0f ms (%d superpixels)\n", res.median_total_ms, res.result.superpixels);
  std::cout << "inputs:  " << in_dir << "/ (rgb.png nir.png gt.pfm gt_classes.png)\n";
  std::cout << "outputs: " << req.out_dir << "/ (overlay.png disparity.png clouds report.json ...)\n";
  return 0;
}

}  // namespace msstereo::cli
