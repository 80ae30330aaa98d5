// The frame the pipeline benchmarks run on: the xspectral-middlebury teddy pair scaled to the
// paper's 1280x1024 when the shared data is present, otherwise the built-in post-hedge scene
// rendered at that size (the rig's own).
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string>

#include "msstereo/scene.hpp"

namespace msstereo::bench {

struct Frame {
  cv::Mat rgb, nir;  ///< 8-bit BGR and gray, RGB left
  std::string source;
};

inline const Frame& paperSizeFrame() {
  static const Frame f = [] {
    Frame fr;
    const std::string dir = std::string(MSSTEREO_BENCH_DATA_DIR) + "/xspectral-middlebury/teddy/";
    fr.rgb = cv::imread(dir + "rgb.png", cv::IMREAD_COLOR);
    fr.nir = cv::imread(dir + "nir.png", cv::IMREAD_GRAYSCALE);
    fr.source = "xspectral-middlebury/teddy";
    if (fr.rgb.empty() || fr.nir.empty()) {
      const RenderedScene s = renderScene(namedScene("post-hedge"));
      fr.rgb = s.rgb, fr.nir = s.nir, fr.source = "scene post-hedge";
    }
    cv::resize(fr.rgb, fr.rgb, cv::Size(1280, 1024), 0, 0, cv::INTER_CUBIC);
    cv::resize(fr.nir, fr.nir, cv::Size(1280, 1024), 0, 0, cv::INTER_CUBIC);
    if (fr.rgb.depth() != CV_8U) fr.rgb.convertTo(fr.rgb, CV_8U, 1.0 / 257);
    if (fr.nir.depth() != CV_8U) fr.nir.convertTo(fr.nir, CV_8U, 1.0 / 257);
    return fr;
  }();
  return f;
}

}  // namespace msstereo::bench
