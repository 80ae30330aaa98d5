// `msstereo calibrate`: target images -> calibration folder for `msstereo process --calib`.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "calib/calibrate.hpp"
#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"

namespace msstereo::cli {

int calibrateCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << calibrateUsage();
    return 0;
  }
  // --target may be repeated, which Arguments (one value per option) cannot hold, so those are
  // taken out first.
  std::vector<std::string> rest;
  std::vector<std::string> target_texts;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--target") {
      if (i + 1 >= args.size()) throw InputError("calibrate: option --target needs a value");
      target_texts.push_back(args[++i]);
    } else {
      rest.push_back(args[i]);
    }
  }
  Arguments a("calibrate", rest,
              {"--pattern", "--rows", "--cols", "--spacing", "--left", "--right", "--out",
               "--rgb-side", "--model", "--reference-intrinsics", "--reference-extrinsics"},
              {"--quiet"});

  calib::CalibrateRequest req;
  const bool single =
      a.has("--pattern") || a.has("--rows") || a.has("--cols") || a.has("--spacing");
  if (single && !target_texts.empty()) {
    throw InputError(
        "calibrate: give either --pattern/--rows/--cols/--spacing or one or more --target, not "
        "both");
  }
  if (single) {
    calib::TargetSpec spec;
    const std::string kind = a.require("--pattern");
    if (kind == "acircles") {
      spec.kind = calib::TargetKind::kAsymmetricCircles;
    } else if (kind == "chessboard") {
      spec.kind = calib::TargetKind::kChessboard;
    } else {
      throw InputError("calibrate: --pattern must be 'acircles' or 'chessboard', got '" + kind +
                       "'");
    }
    a.require("--rows");
    a.require("--cols");
    a.require("--spacing");
    spec.grid = cv::Size(a.getInt("--cols", 0), a.getInt("--rows", 0));
    spec.spacing_m = a.getDouble("--spacing", 0);
    calib::validateTargetSpec(spec, "calibrate: --pattern/--rows/--cols/--spacing");
    req.targets.push_back(spec);
  } else if (target_texts.empty()) {
    throw InputError("calibrate: missing required option --pattern (or --target KIND:COLSxROWS:S)");
  }
  for (const std::string& t : target_texts)
    req.targets.push_back(calib::parseTargetSpec(t, "--target"));

  req.left_glob = a.require("--left");
  req.right_glob = a.require("--right");
  req.out_dir = a.require("--out");
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right") {
    throw InputError("calibrate: --rgb-side must be 'left' or 'right', got '" + side + "'");
  }
  req.rgb_is_left = side == "left";
  if (a.has("--model")) req.model = calib::parseModel(a.get("--model"), "calibrate: --model");
  req.reference_intrinsics = a.get("--reference-intrinsics");
  req.reference_extrinsics = a.get("--reference-extrinsics");
  req.quiet = a.has("--quiet");

  const calib::CalibrateOutcome out = calib::runCalibrate(req);
  if (!req.quiet) {
    const calib::StereoFit& f = out.fit;
    std::printf("msstereo calibrate: %zu usable pairs, %zu rejected, model %s\n",
                out.detections.pairs.size(), out.detections.rejected.size(),
                calib::modelName(f.model).c_str());
    std::printf("  RMS reprojection error: left %.3f px, right %.3f px, pair %.3f px\n",
                f.eval.left_rms, f.eval.right_rms, f.eval.pair_rms);
    std::printf("  rectified epipolar error (RMS of row differences): %.3f px\n",
                f.eval.epipolar_rms);
    std::printf("  baseline %.2f mm\n", cv::norm(f.calib.T) * 1000.0);
    if (out.has_reference) {
      std::printf("  reference: left %.3f px, right %.3f px, epipolar %.3f px, baseline %.2f mm\n",
                  out.reference_eval.left_rms, out.reference_eval.right_rms,
                  out.reference_eval.epipolar_rms, cv::norm(out.reference.T) * 1000.0);
    }
    std::cout << "calibration written to " << req.out_dir << "/\n";
  }
  return 0;
}

}  // namespace msstereo::cli
