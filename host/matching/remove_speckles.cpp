// Small islands of disparity that differ from everything around them are almost always wrong
// matches (a patch of repeated texture, a glint); real surfaces, a thin post included, are
// connected over many pixels. Removed here, they are filled from their surroundings afterwards.
#include <cmath>
#include <limits>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {

int removeSpeckles(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            disparity.size() == confidence.size() && max_size >= 0);
  const int w = disparity.cols, h = disparity.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1), stack, region;
  int removed = 0, next = 0;
  auto value = [&](int i) { return disparity.at<float>(i / w, i % w); };
  for (int seed = 0; seed < w * h; ++seed) {
    if (label[seed] >= 0 || !std::isfinite(value(seed))) continue;
    // Flood fill over 4-neighbours whose disparity steps by at most max_step; the region is kept
    // whole (not stopped at max_size) so the labels stay one per region.
    region.clear();
    stack.assign(1, seed);
    label[seed] = next;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      region.push_back(i);
      const int x = i % w, y = i / w;
      const float v = value(i);
      const int nb[4] = {x > 0 ? i - 1 : -1, x < w - 1 ? i + 1 : -1, y > 0 ? i - w : -1,
                         y < h - 1 ? i + w : -1};
      for (int j : nb) {
        if (j < 0 || label[j] >= 0) continue;
        const float u = value(j);
        if (!std::isfinite(u) || std::fabs(u - v) > max_step) continue;
        label[j] = next;
        stack.push_back(j);
      }
    }
    ++next;
    if (static_cast<int>(region.size()) >= max_size) continue;
    for (int i : region) {
      disparity.at<float>(i / w, i % w) = nan;
      confidence.at<float>(i / w, i % w) = nan;
    }
    removed += static_cast<int>(region.size());
  }
  return removed;
}

}  // namespace msstereo
