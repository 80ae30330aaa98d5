// `msstereo eval`: scores from files, so every accuracy figure can be recomputed by anyone.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"

namespace msstereo::cli {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

cv::Mat readDisparityFile(const std::string& path, double scale, const std::string& what) {
  if (endsWith(path, ".pfm")) return readPfm(path);
  cv::Mat img = readImageChecked(path, what);
  if (img.channels() != 1) throw InputError(what + " '" + path + "': must have one channel");
  if (img.depth() == CV_16U && scale == 0) return readDisparity16(path);
  cv::Mat out;
  img.convertTo(out, CV_32F, 1.0 / (scale == 0 ? 1.0 : scale));
  out.setTo(std::numeric_limits<float>::quiet_NaN(), img == 0);
  return out;
}

}  // namespace

int evalCommand(const std::vector<std::string>& args) {
  for (const auto& s : args)
    if (s == "--help") return std::cout << evalUsage(), 0;
  Arguments a("eval", args, {"--disparity", "--gt", "--gt-scale", "--mask"}, {"--json"});
  const std::string dpath = a.require("--disparity"), gpath = a.require("--gt");
  const double scale = a.getDouble("--gt-scale", 1.0);
  if (scale <= 0) throw InputError("eval: --gt-scale must be > 0");
  const cv::Mat est = readDisparityFile(dpath, 0, "disparity file");
  const cv::Mat gt = readDisparityFile(gpath, scale, "ground-truth file");
  if (est.size() != gt.size())
    throw InputError("eval: disparity '" + dpath + "' and ground truth '" + gpath + "' differ in size");
  cv::Mat mask;
  if (a.has("--mask")) {
    mask = readImageChecked(a.get("--mask"), "mask");
    if (mask.type() != CV_8UC1 || mask.size() != est.size())
      throw InputError("eval: mask '" + a.get("--mask") + "' must be 8-bit, one channel, same size");
  }
  const DisparityScores s = scoreDisparity(est, gt, mask);
  if (a.has("--json")) {
    nlohmann::json j = {{"known", s.known},   {"estimated", s.estimated}, {"bad0.5", s.bad05},
                        {"bad1", s.bad1},     {"bad2", s.bad2},           {"bad4", s.bad4},
                        {"mean_error", s.mean_error}, {"rms_error", s.rms_error},
                        {"density", s.density}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("known %ld  estimated %ld\n", s.known, s.estimated);
    std::printf("bad-0.5 %6.2f %%  bad-1 %6.2f %%  bad-2 %6.2f %%  bad-4 %6.2f %%\n", s.bad05, s.bad1,
                s.bad2, s.bad4);
    std::printf("mean error %.3f px  RMS %.3f px  density %.2f %%\n", s.mean_error, s.rms_error,
                s.density);
  }
  return 0;
}

}  // namespace msstereo::cli
