// Small islands of disparity that differ from everything around them are almost always wrong
// matches (a patch of repeated texture, a glint); real surfaces, a thin post included, are
// connected over many pixels. Removed here, they are filled from their surroundings afterwards.
//
// Bands of rows in parallel: each band floods its regions over its own rows (one bit per pixel
// for "visited", the coordinates carried on the stack, only the first max_size pixels of a region
// remembered). A region that stays inside its band is decided there. A region joined to a pixel
// of a neighbouring band is decided afterwards, from one of its pixels, by a flood over the whole
// image that stops as soon as it has found max_size pixels: such regions are few (at most one
// per border pixel), and the large ones, most of them, stop after max_size pixels. The removals
// are written once every band has read the map. Bit-exact with removeSpecklesReference
// (tests/test_pixel_stages_speed.cpp): which pixels form a region does not depend on the order
// or the band they are visited in.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

struct Pixel {
  int x, y;
};

// One bit per pixel of rows [y0, y1).
class Bits {
 public:
  Bits(int w, int y0, int y1)
      : w_(w), y0_(y0), bits_((static_cast<std::size_t>(w) * (y1 - y0) + 63) / 64, 0) {}
  bool test(int x, int y) const {
    const std::size_t i = index(x, y);
    return (bits_[i >> 6] >> (i & 63)) & 1;
  }
  void set(int x, int y) {
    const std::size_t i = index(x, y);
    bits_[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
  void clear(int x, int y) {
    const std::size_t i = index(x, y);
    bits_[i >> 6] &= ~(std::uint64_t{1} << (i & 63));
  }

 private:
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y - y0_) * w_ + x; }
  int w_, y0_;
  std::vector<std::uint64_t> bits_;
};

class SpeckleMap {
 public:
  SpeckleMap(const cv::Mat& disparity, float max_step) : d_(disparity), step_(max_step) {}
  int width() const { return d_.cols; }
  int height() const { return d_.rows; }
  float at(int x, int y) const { return d_.ptr<float>(y)[x]; }
  // Whether (x, y), of disparity v, and its neighbour (nx, ny) lie on one surface.
  bool joined(float v, int nx, int ny) const {
    const float u = at(nx, ny);
    return std::isfinite(u) && std::fabs(u - v) <= step_;
  }

 private:
  const cv::Mat& d_;
  float step_;
};

// What one band decided: the pixels of its small regions, and one pixel of each region it shares
// with a neighbouring band.
struct BandResult {
  std::vector<Pixel> removed;
  std::vector<Pixel> shared;
};

// How a flood from one pixel ended.
struct Flood {
  int size = 0;              // pixels taken from the stack
  bool beyond_rows = false;  // a pixel joins one outside rows [y0, y1)
  bool whole = false;        // the stack ran empty: `size` is the region's size
};

// The 4-connected region of (sx, sy) within rows [y0, y1), marked in `visited` as it is walked,
// until `stop_after` pixels have been taken. The first `keep` of them go into `region`; every
// pixel marked also goes into `marked` when it is given (to clear the marks afterwards).
Flood floodRegion(const SpeckleMap& map, int sx, int sy, int y0, int y1, int stop_after, int keep,
                  Bits& visited, std::vector<Pixel>& stack, std::vector<Pixel>& region,
                  std::vector<Pixel>* marked) {
  const int w = map.width(), h = map.height();
  Flood f;
  region.clear();
  stack.assign(1, {sx, sy});
  visited.set(sx, sy);
  if (marked) marked->assign(1, {sx, sy});
  while (!stack.empty() && f.size < stop_after) {
    const Pixel p = stack.back();
    stack.pop_back();
    if (f.size++ < keep) region.push_back(p);
    const float v = map.at(p.x, p.y);
    auto visit = [&](int x, int y) {
      if (visited.test(x, y) || !map.joined(v, x, y)) return;
      visited.set(x, y);
      stack.push_back({x, y});
      if (marked) marked->push_back({x, y});
    };
    if (p.x > 0) visit(p.x - 1, p.y);
    if (p.x < w - 1) visit(p.x + 1, p.y);
    if (p.y > y0) visit(p.x, p.y - 1);
    if (p.y < y1 - 1) visit(p.x, p.y + 1);
    // Beyond the rows only looked at (in a band, the other band's pixels are its own).
    if ((p.y == y0 && p.y > 0 && map.joined(v, p.x, p.y - 1)) ||
        (p.y == y1 - 1 && p.y < h - 1 && map.joined(v, p.x, p.y + 1)))
      f.beyond_rows = true;
  }
  f.whole = stack.empty();
  return f;
}

void floodBand(const SpeckleMap& map, int y0, int y1, int max_size, BandResult& out) {
  const int w = map.width();
  Bits visited(w, y0, y1);
  std::vector<Pixel> stack, region;
  region.reserve(static_cast<std::size_t>(max_size));
  for (int sy = y0; sy < y1; ++sy)
    for (int sx = 0; sx < w; ++sx) {
      if (visited.test(sx, sy) || !std::isfinite(map.at(sx, sy))) continue;
      // The region is walked whole (not stopped at max_size) so that each pixel is visited once.
      const Flood f = floodRegion(map, sx, sy, y0, y1, std::numeric_limits<int>::max(), max_size,
                                  visited, stack, region, nullptr);
      if (f.beyond_rows)
        out.shared.push_back({sx, sy});
      else if (f.size < max_size)
        out.removed.insert(out.removed.end(), region.begin(), region.end());
    }
}

// The region of (sx, sy) over the whole image, walked until it has max_size pixels: into
// `region` (all of it when it is smaller; then `done` marks it). `seen` is left clear.
bool smallRegion(const SpeckleMap& map, int sx, int sy, int max_size, Bits& seen, Bits& done,
                 std::vector<Pixel>& stack, std::vector<Pixel>& region) {
  std::vector<Pixel> marked;
  const Flood f =
      floodRegion(map, sx, sy, 0, map.height(), max_size, max_size, seen, stack, region, &marked);
  const bool small = f.whole && f.size < max_size;
  for (const Pixel& p : marked) {
    seen.clear(p.x, p.y);
    if (small) done.set(p.x, p.y);
  }
  return small;
}

}  // namespace

int removeSpeckles(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            disparity.size() == confidence.size() && max_size >= 0);
  const int w = disparity.cols, h = disparity.rows;
  // Every region has at least one pixel: none is smaller than 0 or 1.
  if (w == 0 || h == 0 || max_size <= 1) return 0;
  const SpeckleMap map(disparity, max_step);
  // A few bands per thread, as the regions make some bands slower than others.
  const int bands = std::min(h, std::max(1, cv::getNumThreads()) * 4);
  std::vector<BandResult> result(static_cast<std::size_t>(bands));
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b)
      floodBand(map, h * b / bands, h * (b + 1) / bands, max_size, result[b]);
  });
  std::vector<Pixel> removed;
  for (const BandResult& band : result)
    removed.insert(removed.end(), band.removed.begin(), band.removed.end());
  Bits seen(w, 0, h), done(w, 0, h);
  std::vector<Pixel> stack, region;
  for (const BandResult& band : result)
    for (const Pixel& s : band.shared) {
      // Another band's pixel of a small region already removed it whole.
      if (done.test(s.x, s.y)) continue;
      if (smallRegion(map, s.x, s.y, max_size, seen, done, stack, region))
        removed.insert(removed.end(), region.begin(), region.end());
    }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const Pixel& p : removed) {
    disparity.ptr<float>(p.y)[p.x] = nan;
    confidence.ptr<float>(p.y)[p.x] = nan;
  }
  return static_cast<int>(removed.size());
}

}  // namespace msstereo
