// `msstereo eval`: scores from files, so every accuracy figure can be recomputed by anyone.
// Dense (--gt), sparse (--points) and classification (--classes/--labels) modes can be combined
// in one call; each adds its section to the table and the JSON.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "eval/score_traversability.hpp"
#include "eval/scores_json.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/scene_scores.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"

namespace msstereo::cli {
namespace {

// An 8-bit mask of the estimate's size; a 3-channel file is reduced to gray.
cv::Mat readMask(const std::string& path, const std::string& what, cv::Size size) {
  cv::Mat m = readImageChecked(path, what);
  if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3))
    throw InputError("eval: " + what + " '" + path + "' must be an 8-bit gray (or colour) image");
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  if (m.size() != size)
    throw InputError("eval: " + what + " '" + path + "' is " + std::to_string(m.cols) + "x" +
                     std::to_string(m.rows) + ", the disparity " + std::to_string(size.width) +
                     "x" + std::to_string(size.height));
  return m;
}

cv::Mat combine(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a & b;
}

void printScores(const char* title, const DisparityScores& s) {
  std::printf("%-14s %9ld %9ld %7.2f %7.2f %7.2f %7.2f %8.3f %8.3f %7.2f\n", title, s.known,
              s.estimated, s.bad05, s.bad1, s.bad2, s.bad4, s.mean_error, s.rms_error, s.density);
}

void printHeader() {
  std::printf("%-14s %9s %9s %7s %7s %7s %7s %8s %8s %7s\n", "pixels", "known", "estimated",
              "bad-0.5", "bad-1", "bad-2", "bad-4", "mean px", "RMS px", "dens %");
}

// Scores over no pixel at all would print a perfect 0 % bad: refuse them, naming what was empty.
void requireKnown(const DisparityScores& s, const std::string& what) {
  if (s.known == 0)
    throw InputError("eval: " + what + " leaves no pixel to score (no known ground truth there)");
}

void printClass(const char* name, const ClassScores::PerClass& c) {
  std::printf("%-15s %9ld %9ld %7.2f %9.2f %7.2f\n", name, c.truth, c.predicted, c.iou, c.precision,
              c.recall);
}

// Sparsification curve of a confidence map (confidence.pfm of 'msstereo process'), over the
// non-occluded pixels when an occlusion mask is given, else over all known pixels.
void addSparsification(const std::string& path, const cv::Mat& est, const cv::Mat& gt,
                       const cv::Mat& mask, const cv::Mat& visible, bool json, nlohmann::json& j) {
  const cv::Mat conf = readDisparityMap(path, DisparityFileOptions{}, "confidence file");
  if (conf.size() != est.size())
    throw InputError("eval: confidence '" + path + "' differs in size from the disparity");
  const auto curve =
      sparsificationCurve(est, gt, conf, visible.empty() ? mask : combine(mask, visible));
  nlohmann::json c = nlohmann::json::array();
  for (const auto& p : curve)
    c.push_back({{"percent", p.percent}, {"pixels", p.pixels}, {"bad2", p.bad2}});
  j["sparsification"] = c;
  if (json) return;
  std::printf("sparsification (bad-2 of the most confident k %% of %s pixels):\n",
              visible.empty() ? "known" : "non-occluded");
  for (const auto& p : curve) std::printf("  %3d %%  %6.2f %%\n", p.percent, p.bad2);
}

}  // namespace

int evalCommand(const std::vector<std::string>& args) {
  for (const auto& s : args)
    if (s == "--help") return std::cout << evalUsage(), 0;
  Arguments a("eval", args, {"--disparity",    "--disparity-scale", "--gt",
                             "--gt-scale",     "--gt-right",        "--mask",
                             "--occlusion",    "--nonocc",          "--occluded",
                             "--lr-tolerance", "--max-error-image", "--thin-mask",
                             "--confidence",   "--points",          "--points-reference",
                             "--rgb-side",     "--classes",         "--labels",
                             "--scene",        "--traversability"},
              {"--json", "--gt-negate", "--gt-zero-unknown", "--disparity-negate"});
  const bool dense = a.has("--gt"), sparse = a.has("--points"),
             classes = a.has("--classes") || a.has("--labels"),
             traversability = a.has("--scene") || a.has("--traversability");
  for (const char* o : {"--gt-scale", "--gt-right", "--mask", "--occlusion", "--nonocc",
                        "--occluded", "--lr-tolerance", "--max-error-image", "--thin-mask",
                        "--confidence", "--gt-negate", "--gt-zero-unknown"})
    if (a.has(o) && !dense) throw InputError(std::string("eval: ") + o + " needs --gt");
  for (const char* o : {"--points-reference", "--rgb-side"})
    if (a.has(o) && !sparse) throw InputError(std::string("eval: ") + o + " needs --points");
  // Every option is checked before any file is read or written.
  const std::string ref = a.get("--points-reference", "first"), side = a.get("--rgb-side", "left");
  if (ref != "first" && ref != "second")
    throw InputError("eval: --points-reference must be first or second, got '" + ref + "'");
  if (side != "left" && side != "right")
    throw InputError("eval: --rgb-side must be left or right, got '" + side + "'");
  if (a.has("--lr-tolerance") && !a.has("--gt-right"))
    throw InputError("eval: --lr-tolerance needs --gt-right");
  const double lr_tolerance = a.getDouble("--lr-tolerance", 1.0);
  if (lr_tolerance < 0) throw InputError("eval: --lr-tolerance must be >= 0");
  if (traversability && !(a.has("--scene") && a.has("--traversability")))
    throw InputError("eval: --scene and --traversability go together");
  if (!dense && !sparse && !classes && !traversability)
    throw InputError(
        "eval: nothing to score: give --gt, --points, --classes/--labels or "
        "--scene/--traversability (see "
        "'msstereo eval --help')");
  if (int(a.has("--occlusion")) + a.has("--nonocc") + a.has("--occluded") + a.has("--gt-right") > 1)
    throw InputError("eval: give one of --nonocc, --occluded (--occlusion) or --gt-right");
  if (classes && !(a.has("--classes") && a.has("--labels")))
    throw InputError("eval: --classes and --labels go together");
  if ((dense || sparse) && !a.has("--disparity"))
    throw InputError("eval: missing required option --disparity");

  nlohmann::json j = nlohmann::json::object();
  const bool json = a.has("--json");
  cv::Mat est, error_image;  // the error image is written last, once every input has been read
  if (a.has("--disparity")) {
    DisparityFileOptions o;
    o.scale = a.getDouble("--disparity-scale", 0);
    if (a.has("--disparity-scale") && o.scale <= 0)
      throw InputError("eval: --disparity-scale must be > 0");
    o.negate = a.has("--disparity-negate");
    est = readDisparityMap(a.get("--disparity"), o, "disparity file");
  }

  if (dense) {
    const std::string gpath = a.get("--gt");
    DisparityFileOptions o;
    o.scale = a.getDouble("--gt-scale", 0);
    if (a.has("--gt-scale") && o.scale <= 0) throw InputError("eval: --gt-scale must be > 0");
    o.negate = a.has("--gt-negate");
    o.zero_is_unknown = a.has("--gt-zero-unknown");
    const cv::Mat gt = readDisparityMap(gpath, o, "ground-truth file");
    if (est.size() != gt.size())
      throw InputError("eval: disparity '" + a.get("--disparity") + "' (" +
                       std::to_string(est.cols) + "x" + std::to_string(est.rows) +
                       ") and ground truth '" + gpath + "' (" + std::to_string(gt.cols) + "x" +
                       std::to_string(gt.rows) + ") differ in size");
    const cv::Mat mask =
        a.has("--mask") ? readMask(a.get("--mask"), "mask", est.size()) : cv::Mat();
    cv::Mat visible;
    std::string visible_source;
    // One meaning per name (DESIGN.md): nonocc = 255 where visible in both views (Middlebury;
    // --occlusion is its older name), occluded = 255 where hidden from the other view (the other
    // convention, accepted only when asked for by name).
    const std::string nonocc_option = a.has("--nonocc") ? "--nonocc" : "--occlusion";
    if (a.has(nonocc_option)) {
      visible = readMask(a.get(nonocc_option), "non-occlusion mask", est.size()) == 255;
      visible_source = "non-occlusion mask (255 = visible in both views)";
    } else if (a.has("--occluded")) {
      visible = readMask(a.get("--occluded"), "occlusion mask", est.size()) != 255;
      visible_source = "occlusion mask (255 = occluded)";
    } else if (a.has("--gt-right")) {
      const double tol = lr_tolerance;
      const cv::Mat right =
          readDisparityMap(a.get("--gt-right"), o, "right-view ground-truth file");
      if (right.size() != gt.size())
        throw InputError("eval: right-view ground truth '" + a.get("--gt-right") +
                         "' differs in size from '" + gpath + "'");
      visible = nonOccludedFromRightView(gt, right, tol);
      visible_source = "left-right check of the two ground truths";
    }
    const DisparityScores all = scoreDisparity(est, gt, mask);
    requireKnown(all, "ground truth '" + gpath + "'" +
                          (mask.empty() ? "" : " inside mask '" + a.get("--mask") + "'"));
    j = toJson(all);  // top level = all known pixels (kept for older scripts)
    j["all"] = toJson(all);
    if (!json) {
      printHeader();
      printScores("all", all);
    }
    if (!visible.empty()) {
      const DisparityScores nonocc = scoreDisparity(est, gt, combine(mask, visible));
      requireKnown(nonocc, "the " + visible_source);
      j["nonocc"] = toJson(nonocc);
      j["nonocc_source"] = visible_source;
      if (!json) printScores("non-occluded", nonocc);
    }
    if (a.has("--thin-mask")) {
      // Thin objects: share of mask pixels within 2 px; a missing estimate is a miss.
      const cv::Mat thin = readMask(a.get("--thin-mask"), "thin-object mask", est.size());
      const DisparityScores t = scoreDisparity(est, gt, combine(mask, thin));
      requireKnown(t, "thin-object mask '" + a.get("--thin-mask") + "'");
      const double hit = 100.0 - t.bad2;
      j["thin"] = {{"pixels", t.known}, {"within_2px", hit}, {"scores", toJson(t)}};
      if (!json) {
        printScores("thin mask", t);
        std::printf("thin-object score: %.2f %% of %ld mask pixels within 2 px\n", hit, t.known);
      }
    }
    if (a.has("--confidence"))
      addSparsification(a.get("--confidence"), est, gt, mask, visible, json, j);
    if (a.has("--max-error-image")) {
      error_image = renderErrorMap(est, gt, mask);
      j["error_image"] = a.get("--max-error-image");
    }
  }

  if (sparse) {
    const auto points = readPointMatches(a.get("--points"), ref == "first");
    const PointScores p = scorePointMatches(est, points, side == "left");
    if (p.scores.known == 0)
      throw InputError("eval: points file '" + a.get("--points") + "': all " +
                       std::to_string(p.outside) + " points lie outside the " +
                       std::to_string(est.cols) + "x" + std::to_string(est.rows) + " disparity");
    j["points"] = toJson(p.scores);
    j["points"]["outside"] = p.outside;
    j["points"]["mean_abs_dy"] = p.mean_abs_dy;
    if (!json) {
      printHeader();
      printScores("points", p.scores);
      std::printf("points outside the image: %ld; mean |dy| of the matches %.2f px\n", p.outside,
                  p.mean_abs_dy);
    }
  }

  if (classes) {
    const cv::Mat labels = readClassMap(a.get("--labels"), "label file");
    const cv::Mat pred = readClassMap(a.get("--classes"), "class file", labels.size());
    const ClassScores c = scoreClasses(pred, labels);
    j["classes"] = toJson(c);
    if (!json) {
      std::printf("classes: %ld labelled pixels, %ld classified (%.2f %%), accuracy %.2f %%\n",
                  c.labelled, c.classified, c.labelled ? 100.0 * c.classified / c.labelled : 0.0,
                  c.accuracy);
      std::printf("%-15s %9s %9s %7s %9s %7s\n", "class", "labelled", "predicted", "IoU %",
                  "precision", "recall");
      printClass("vegetation", c.vegetation);
      printClass("non-vegetation", c.non_vegetation);
      printClass("sky", c.sky);
    }
  }
  if (traversability) {
    // Truth from the scene folder of `msstereo synth`, the map from a `process` output folder.
    const SceneSpec scene =
        loadSceneSpec((std::filesystem::path(a.get("--scene")) / "scene.yaml").string());
    const TraversabilityScores t =
        scoreTraversability(scene, readTraversabilityOutput(a.get("--traversability")));
    j["traversability"] = traversabilityScoresJson(t);
    if (!json) printTraversabilityScores(t);
  }
  if (!error_image.empty()) writeImageAtomic(a.get("--max-error-image"), error_image);
  if (json) std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace msstereo::cli
