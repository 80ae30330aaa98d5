// Pixel indices grouped by superpixel label (counting sort), so each superpixel is processed on
// its own; shared by the stages that work per superpixel.
#pragma once

#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {

/// order[start[k] .. start[k+1]) are the indices y * width + x of superpixel k's pixels where
/// invalid (CV_8UC1, may be empty) is 0, in raster order.
inline void groupPixels(const Superpixels& sp, const cv::Mat& invalid, std::vector<int>& start,
                        std::vector<int>& order) {
  const int w = sp.labels.cols, h = sp.labels.rows;
  start.assign(sp.count + 1, 0);
  for (int y = 0; y < h; ++y) {
    const int* l = sp.labels.ptr<int>(y);
    const std::uint8_t* inv = invalid.empty() ? nullptr : invalid.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (!inv || !inv[x]) ++start[l[x] + 1];
  }
  for (int k = 0; k < sp.count; ++k) start[k + 1] += start[k];
  order.resize(start[sp.count]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int y = 0; y < h; ++y) {
    const int* l = sp.labels.ptr<int>(y);
    const std::uint8_t* inv = invalid.empty() ? nullptr : invalid.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (!inv || !inv[x]) order[fill[l[x]]++] = y * w + x;
  }
}

}  // namespace msstereo
