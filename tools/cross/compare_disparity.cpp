// msstereo_compare_disparity: how far two disparity maps of the same pair (tools/cross_test.sh:
// the x86-64 and the aarch64 build's) are apart, and whether that is within the given bounds.
//
//   msstereo_compare_disparity A.pfm B.pfm GT.pfm MAX_APART_PERCENT MAX_SCORE_DELTA
//
// Prints the pixels whose value differs (NaN equals NaN), those valid in one map only, those more
// than 1 px apart, and bad-2 and density of both against the ground truth. Exit 0 when at most
// MAX_APART_PERCENT of the pixels are valid in one map only or more than 1 px apart, and bad-2
// and density each differ by at most MAX_SCORE_DELTA percentage points; 1 otherwise; 2 for
// unusable input. Differences below 1 px are counted but not bounded: the matcher's per-frame
// colour model of the NIR band is fitted on the pre-match winners, so one 8-bit value rounded
// differently moves its weights slightly and with them most pixels' subpixel value.
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: msstereo_compare_disparity A.pfm B.pfm GT.pfm MAX_APART_PERCENT "
                 "MAX_SCORE_DELTA\n";
    return 2;
  }
  try {
    const cv::Mat a = msstereo::readPfm(argv[1]), b = msstereo::readPfm(argv[2]);
    const cv::Mat gt = msstereo::readPfm(argv[3]);
    const double max_apart = std::stod(argv[4]), max_delta = std::stod(argv[5]);
    if (a.size() != b.size() || a.size() != gt.size())
      throw msstereo::InputError("the three maps differ in size");
    long differing = 0, validity = 0, beyond_1px = 0;
    double largest = 0;
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        const float u = a.at<float>(y, x), v = b.at<float>(y, x);
        if (std::isnan(u) && std::isnan(v)) continue;
        if (std::isnan(u) != std::isnan(v)) {
          ++differing, ++validity;
        } else if (u != v) {
          ++differing;
          largest = std::max(largest, double(std::fabs(u - v)));
          beyond_1px += std::fabs(u - v) > 1.0f;
        }
      }
    const double differing_percent = 100.0 * differing / a.total();
    const double apart_percent = 100.0 * (validity + beyond_1px) / a.total();
    const msstereo::DisparityScores sa = msstereo::scoreDisparity(a, gt);
    const msstereo::DisparityScores sb = msstereo::scoreDisparity(b, gt);
    std::printf(
        "%ld of %zu pixels differ (%.2f %%): %ld valid in one map only, %ld more than 1 px "
        "apart (largest %.3f px)\n",
        differing, a.total(), differing_percent, validity, beyond_1px, largest);
    std::printf("bad-2 %.2f %% / %.2f %%, density %.2f %% / %.2f %%\n", sa.bad2, sb.bad2,
                sa.density, sb.density);
    const bool within = apart_percent <= max_apart && std::fabs(sa.bad2 - sb.bad2) <= max_delta &&
                        std::fabs(sa.density - sb.density) <= max_delta;
    std::printf(
        "%s (bounds: %.2f %% of the pixels valid in one map only or more than 1 px apart, here "
        "%.2f %%; %.2f percentage points of bad-2 and density)\n",
        within ? "within the bounds" : "OUTSIDE the bounds", max_apart, apart_percent, max_delta);
    return within ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "msstereo_compare_disparity: " << e.what() << "\n";
    return 2;
  }
}
