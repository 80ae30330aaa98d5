// One scored case of ../shared/data (rgb.png, nir.png, gt.pfm, nonocc.png where there is one),
// read the way dev_suite.sh reads it, for the real-data matcher tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "msstereo/evaluate.hpp"

namespace msstereo::test {

struct RealCase {
  cv::Mat rgb, nir, gt;
  cv::Mat nonocc;  ///< empty where the case has none (xspectral-middlebury)
};

/// Reads the case in `dir`; false (and nothing read) where its gt.pfm is missing.
inline bool readRealCase(const std::filesystem::path& dir, RealCase& c) {
  if (!std::filesystem::exists(dir / "gt.pfm")) return false;
  c.rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
  c.nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
  c.gt = readDisparityMap((dir / "gt.pfm").string(), {}, "gt");
  if (std::filesystem::exists(dir / "nonocc.png"))
    c.nonocc = cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
  return true;
}

/// The case's `max_disparity` from its meta.txt; 0 where it has none.
inline int maxDisparityOf(const std::filesystem::path& dir) {
  std::ifstream meta(dir / "meta.txt");
  std::string line;
  while (std::getline(meta, line))
    if (line.rfind("max_disparity ", 0) == 0) return std::stoi(line.substr(14));
  return 0;
}

/// What a change of the disparity did to a case's scored pixels (its known ones; the non-occluded
/// ones where it has a mask): turned right (within 2 px) or wrong, and, where `thin` (CV_8UC1) is
/// given, how many of its scored pixels were right before and after.
struct ChangeCounts {
  long made_right = 0, made_wrong = 0, thin_before = 0, thin_after = 0;
};

inline ChangeCounts countChanges(const RealCase& c, const cv::Mat& before, const cv::Mat& after,
                                 const cv::Mat& thin = cv::Mat()) {
  ChangeCounts n;
  for (int y = 0; y < c.gt.rows; ++y)
    for (int x = 0; x < c.gt.cols; ++x) {
      const float g = c.gt.at<float>(y, x);
      if (!std::isfinite(g) || (!c.nonocc.empty() && !c.nonocc.at<std::uint8_t>(y, x))) continue;
      const bool right_before = std::fabs(before.at<float>(y, x) - g) <= 2.f,
                 right_after = std::fabs(after.at<float>(y, x) - g) <= 2.f;
      n.made_right += right_after && !right_before;
      n.made_wrong += right_before && !right_after;
      if (!thin.empty() && thin.at<std::uint8_t>(y, x))
        n.thin_before += right_before, n.thin_after += right_after;
    }
  return n;
}

}  // namespace msstereo::test
