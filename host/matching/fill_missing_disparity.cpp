// Matcher v2's last filling step: pixels that end without a disparity (the descriptor border,
// rejected pixels whose superpixel had no plane, subpixel searches that found only invalid costs)
// take a value from the nearest disparities around them. A missing value is always wrong for the
// consumer of a dense map; a guess from the neighbours is often right and is marked as a guess by
// its low confidence, so --min-confidence removes it again.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "msstereo/matching.hpp"

namespace msstereo {

void fillMissingDisparity(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                          const cv::Mat& background, float max_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            fillable.type() == CV_8UC1 && disparity.size() == confidence.size() &&
            disparity.size() == fillable.size());
  CV_Assert(background.empty() ||
            (background.type() == CV_8UC1 && background.size() == disparity.size()));

  const int w = disparity.cols, h = disparity.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  constexpr int kDirections = 8;
  static constexpr std::array<int, kDirections> kDx = {1, -1, 0, 0, 1, -1, 1, -1};
  static constexpr std::array<int, kDirections> kDy = {0, 0, 1, -1, 1, 1, -1, -1};
  // nearest[k](p): the first disparity met walking from p against direction k, NaN where the walk
  // leaves the image or meets a pixel that must stay empty (sky, gray card) first. One pass per
  // direction in the order that visits p - step before p.
  std::array<cv::Mat, kDirections> nearest;
  cv::parallel_for_(cv::Range(0, kDirections), [&](const cv::Range& dirs) {
    for (int k = dirs.start; k < dirs.end; ++k) {
      const int dx = kDx[k], dy = kDy[k];
      cv::Mat& n = nearest[k];
      n.create(h, w, CV_32FC1);
      for (int i = 0; i < h; ++i) {
        const int y = dy >= 0 ? i : h - 1 - i;
        for (int j = 0; j < w; ++j) {
          const int x = dx >= 0 ? j : w - 1 - j;
          const int qx = x - dx, qy = y - dy;
          float v = nan;
          if (qx >= 0 && qx < w && qy >= 0 && qy < h) {
            const float dq = disparity.at<float>(qy, qx);
            if (std::isfinite(dq))
              v = dq;
            else if (fillable.at<std::uint8_t>(qy, qx))
              v = n.at<float>(qy, qx);
          }
          n.at<float>(y, x) = v;
        }
      }
    }
  });
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::array<float, kDirections> found{};
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      const std::uint8_t* f = fillable.ptr<std::uint8_t>(y);
      const std::uint8_t* bg = background.empty() ? nullptr : background.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (std::isfinite(d[x]) || !f[x]) continue;
        int n = 0;
        for (int k = 0; k < kDirections; ++k) {
          const float v = nearest[k].at<float>(y, x);
          if (std::isfinite(v)) found[n++] = v;
        }
        if (n == 0) continue;
        // The median of the directions: a hole inside one surface takes that surface's value,
        // and one stray neighbour (a thin post's edge, a wrong winner) does not decide it. An
        // occluded pixel belongs to the farther surface beside the occluder: the second lowest
        // (the lowest could be a stray value).
        std::sort(found.begin(), found.begin() + n);
        const float v = bg && bg[x] ? found[n > 1 ? 1 : 0] : found[(n - 1) / 2];
        int agree = 0;
        for (int i = 0; i < n; ++i) agree += std::fabs(found[i] - v) <= 1.f;
        d[x] = v;
        c[x] = max_confidence * static_cast<float>(agree) / kDirections;
      }
    }
  });
}

}  // namespace msstereo
