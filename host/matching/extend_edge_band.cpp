// The band at the NIR-facing image edge (matcher v2's filling, after fillMissingDisparity). With
// RGB left, a pixel at column x < d has its match outside the NIR image, so neither the cost
// volume nor the left-right check knows its disparity: its winner is some smaller d that lands
// inside, usually rejected, and the fill from 8 directions sees mostly other band pixels and
// takes the far side where the rejected winner looked occluded. Measured on xspectral-middlebury
// (2005 sets, ground truth of both views): 8-10 % of the known pixels lie in this band, and 87-100
// % of them were wrong, most by 20-60 px too small. A surface that crosses the image edge keeps
// its disparity along the row (exactly so for a fronto-parallel surface, and for the ground plane
// of a level camera, whose disparity depends on the row only), so the band takes the disparity of
// the row's first reliable pixel whose match lies inside.
#include <opencv2/core/utility.hpp>

#include <cmath>

#include "msstereo/matching.hpp"

namespace msstereo {

void extendEdgeBand(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                    bool rgb_is_left, int band, float reliable_confidence, float max_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            confidence.size() == disparity.size());
  CV_Assert(fillable.empty() ||
            (fillable.type() == CV_8UC1 && fillable.size() == disparity.size()));
  const int w = disparity.cols;
  const int width = std::min(std::max(band, 0), w);
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      const std::uint8_t* f = fillable.empty() ? nullptr : fillable.ptr<std::uint8_t>(y);
      // Column i from the NIR-facing edge.
      auto column = [&](int i) { return rgb_is_left ? i : w - 1 - i; };
      // The first reliable pixel, from that edge, whose match lies inside the NIR image.
      int first = -1;
      for (int i = 0; i < w; ++i) {
        const int x = column(i);
        if (std::isfinite(d[x]) && c[x] >= reliable_confidence && i >= d[x]) {
          first = i;
          break;
        }
      }
      if (first < 0) continue;
      const float value = d[column(first)];
      for (int i = 0; i < std::min(first, width); ++i) {
        const int x = column(i);
        // Only guesses are replaced: a pixel with a disparity below the reliable confidence that
        // may be filled (never the sky or the gray card).
        if (!std::isfinite(d[x]) || c[x] >= reliable_confidence || (f && !f[x])) continue;
        d[x] = value;
        c[x] = max_confidence;
      }
    }
  });
}

}  // namespace msstereo
