// Runs msstereo's Pipeline on one rectified RGB + NIR pair through the installed headers and
// msstereo::core, and prints what a caller would check: size, valid share, NDVI range.
// Usage: consumer RGB NIR MAX_DISPARITY
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <opencv2/imgcodecs.hpp>

#include "msstereo/config.hpp"
#include "msstereo/pipeline.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer RGB NIR MAX_DISPARITY\n");
    return 2;
  }
  const cv::Mat rgb = cv::imread(argv[1], cv::IMREAD_COLOR);
  const cv::Mat nir = cv::imread(argv[2], cv::IMREAD_GRAYSCALE);
  if (rgb.empty() || nir.empty()) {
    std::fprintf(stderr, "consumer: cannot read %s or %s\n", argv[1], argv[2]);
    return 2;
  }
  try {
    msstereo::Config config;
    config.max_disparity = std::atoi(argv[3]);
    msstereo::validateConfig(config);
    msstereo::Pipeline pipeline(config);
    const msstereo::PipelineResult r = pipeline.run(rgb, nir, /*rgb_is_left=*/true);
    long valid = 0;
    double ndvi_min = 1, ndvi_max = -1;
    for (int y = 0; y < r.disparity.rows; ++y)
      for (int x = 0; x < r.disparity.cols; ++x) {
        const float d = r.disparity.at<float>(y, x);
        if (std::isnan(d)) continue;
        ++valid;
        const float v = r.ndvi.at<float>(y, x);
        if (!std::isnan(v)) {
          ndvi_min = std::fmin(ndvi_min, v);
          ndvi_max = std::fmax(ndvi_max, v);
        }
      }
    std::printf("size %dx%d valid %.1f %% ndvi %.3f..%.3f\n", r.disparity.cols, r.disparity.rows,
                100.0 * valid / r.disparity.total(), ndvi_min, ndvi_max);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
