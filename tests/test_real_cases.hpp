// One scored case of ../shared/data (rgb.png, nir.png, gt.pfm, nonocc.png where there is one),
// read the way dev_suite.sh reads it, for the real-data matcher tests.
#pragma once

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

}  // namespace msstereo::test
