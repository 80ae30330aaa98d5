// Small islands of disparity that differ from everything around them are almost always wrong
// matches (a patch of repeated texture, a glint); real surfaces, a thin post included, are
// connected over many pixels. Removed here, they are filled from their surroundings afterwards.
//
// A flood fill from every unvisited finite pixel in raster order, with one bit per pixel for
// "visited" (the regions' own labels are never needed), the coordinates carried on the stack
// (no division per pixel) and only the first max_size pixels of a region remembered: a larger
// region stays, so its members are not needed. Bit-exact with removeSpecklesReference
// (tests/test_pixel_stages_speed.cpp): which pixels form a region does not depend on the order
// they are visited in.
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
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<std::uint64_t> visited((n + 63) / 64, 0);
  auto seen = [&](std::size_t i) { return (visited[i >> 6] >> (i & 63)) & 1; };
  auto mark = [&](std::size_t i) { visited[i >> 6] |= std::uint64_t{1} << (i & 63); };
  struct Pixel {
    int x, y;
  };
  std::vector<Pixel> stack, region;
  region.reserve(static_cast<std::size_t>(max_size));
  int removed = 0;
  for (int sy = 0; sy < h; ++sy) {
    const float* srow = disparity.ptr<float>(sy);
    for (int sx = 0; sx < w; ++sx) {
      const std::size_t seed = static_cast<std::size_t>(sy) * w + sx;
      if (seen(seed) || !std::isfinite(srow[sx])) continue;
      // Flood fill over 4-neighbours whose disparity steps by at most max_step; the region is
      // walked whole (not stopped at max_size) so that each pixel is visited once.
      region.clear();
      int size = 0;
      stack.assign(1, {sx, sy});
      mark(seed);
      while (!stack.empty()) {
        const Pixel p = stack.back();
        stack.pop_back();
        if (size++ < max_size) region.push_back(p);
        const float v = disparity.ptr<float>(p.y)[p.x];
        auto visit = [&](int x, int y) {
          const std::size_t j = static_cast<std::size_t>(y) * w + x;
          if (seen(j)) return;
          const float u = disparity.ptr<float>(y)[x];
          if (!std::isfinite(u) || std::fabs(u - v) > max_step) return;
          mark(j);
          stack.push_back({x, y});
        };
        if (p.x > 0) visit(p.x - 1, p.y);
        if (p.x < w - 1) visit(p.x + 1, p.y);
        if (p.y > 0) visit(p.x, p.y - 1);
        if (p.y < h - 1) visit(p.x, p.y + 1);
      }
      if (size >= max_size) continue;
      for (const Pixel& p : region) {
        disparity.ptr<float>(p.y)[p.x] = nan;
        confidence.ptr<float>(p.y)[p.x] = nan;
      }
      removed += size;
    }
  }
  return removed;
}

}  // namespace msstereo
