// Matcher v2's last filling step: pixels that end without a disparity (the descriptor border,
// rejected pixels whose superpixel had no plane, subpixel searches that found only invalid costs)
// take a value from the nearest disparities around them. A missing value is always wrong for the
// consumer of a dense map; a guess from the neighbours is often right and is marked as a guess by
// its low confidence, so --min-confidence removes it again.
//
// One sweep down the image in bands of rows (parallel), with no image-sized scratch: the walks
// up (and to the left) are carried from the row above, the walks down and to the right are made
// only from the holes, each remembering where it ended, so that the next hole on the same line
// reuses it (every pixel is walked over at most once per direction and band). The filled values
// are written after all bands have read the map, as the definition reads the map before filling.
// Bit-exact with fillMissingDisparityReference (tests/test_pixel_stages_speed.cpp).
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kDirections = 8;

struct Filled {
  int x, y;
  float disparity, confidence;
};

// Where a walk along one line of the image ended: the value found (NaN: a pixel that must stay
// empty, or the image edge) and the row (or, along a row, the column) at which it ended. A hole
// on the same line before that point, met later by the sweep, sees the same value: everything
// between is an empty fillable pixel, which the walk passes.
struct WalkEnd {
  int at = -1;
  float value = 0.f;
};

class Map {
 public:
  Map(const cv::Mat& disparity, const cv::Mat& fillable) : d_(disparity), f_(fillable) {}
  int width() const { return d_.cols; }
  int height() const { return d_.rows; }
  // What a walk meets at (x, y): true and the value (NaN where it must stay empty) where it
  // stops, false where it passes (an empty fillable pixel).
  bool stopsAt(int x, int y, float& value) const {
    const float v = d_.ptr<float>(y)[x];
    if (std::isfinite(v)) {
      value = v;
      return true;
    }
    value = std::numeric_limits<float>::quiet_NaN();
    return !f_.ptr<std::uint8_t>(y)[x];
  }
  // The first stop from (x, y) on, stepping (sx, sy); NaN where the walk leaves the image. `end`
  // (optional): the row (sy != 0) or column where it stopped or left.
  float walk(int x, int y, int sx, int sy, int* end = nullptr) const {
    float v = std::numeric_limits<float>::quiet_NaN();
    const int w = width(), h = height();
    while (x >= 0 && x < w && y >= 0 && y < h && !stopsAt(x, y, v)) x += sx, y += sy;
    if (end) *end = sy != 0 ? y : x;
    return v;
  }

 private:
  const cv::Mat& d_;
  const cv::Mat& f_;
};

// Sorts 8 values ascending with Batcher's network (19 compare-exchanges, no branches). A hole's
// 8 directions go in with kAfterAll where a direction found nothing, so the first n values out
// are the n found ones in the order std::sort gave them (equal floats could differ only as -0
// and +0, and no stage writes a disparity of -0). std::sort took a third of the fill's time,
// most of it in mispredicted branches.
constexpr float kAfterAll = std::numeric_limits<float>::infinity();
inline void sortEight(std::array<float, kDirections>& v) {
  auto exchange = [&](int i, int j) {
    const float a = v[i], b = v[j];
    v[i] = std::min(a, b);
    v[j] = std::max(a, b);
  };
  exchange(0, 1), exchange(2, 3), exchange(4, 5), exchange(6, 7);
  exchange(0, 2), exchange(1, 3), exchange(4, 6), exchange(5, 7);
  exchange(1, 2), exchange(5, 6), exchange(0, 4), exchange(3, 7);
  exchange(1, 5), exchange(2, 6);
  exchange(1, 4), exchange(3, 6);
  exchange(2, 4), exchange(3, 5);
  exchange(3, 4);
}

// The walk from (x, y) on along (sx, sy), from the line's remembered end when (x, y) lies before
// it. `pos`: y for the walks down, x for the walk along the row.
inline float walkWithEnd(const Map& map, WalkEnd& e, int x, int y, int sx, int sy, int pos) {
  if (e.at <= pos) e.value = map.walk(x, y, sx, sy, &e.at);
  return e.value;
}

void fillBand(const Map& map, const cv::Mat& disparity, const cv::Mat& fillable,
              const cv::Mat& background, float max_confidence, const cv::Range& rows,
              std::vector<Filled>& out) {
  const int w = map.width(), h = map.height();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // The walks up: the carried value of each direction at the row above, per column: for the
  // walk straight up, up-left (from x - 1) and up-right (from x + 1). Slots 0 and w + 1 are the
  // image edge.
  std::array<std::vector<float>, 3> above, here;
  for (int k = 0; k < 3; ++k) above[k].assign(w + 2, nan), here[k].assign(w + 2, nan);
  if (rows.start > 0)
    for (int x = 0; x < w; ++x) {
      above[0][x + 1] = map.walk(x, rows.start - 1, 0, -1);
      above[1][x + 1] = map.walk(x, rows.start - 1, -1, -1);
      above[2][x + 1] = map.walk(x, rows.start - 1, 1, -1);
    }
  // The walks down (straight, down-left, down-right), one remembered end per line: columns,
  // and the diagonals x + y and x - y + h - 1.
  std::vector<WalkEnd> down(w), down_left(w + h), down_right(w + h);
  std::array<float, kDirections> found{};
  for (int y = rows.start; y < rows.end; ++y) {
    const float* d = disparity.ptr<float>(y);
    const std::uint8_t* f = fillable.ptr<std::uint8_t>(y);
    const std::uint8_t* bg = background.empty() ? nullptr : background.ptr<std::uint8_t>(y);
    float left = nan;  // the walk to the left, carried along the row
    WalkEnd right;
    for (int x = 0; x < w; ++x) {
      const bool finite = std::isfinite(d[x]);
      const float up = above[0][x + 1], up_left = above[1][x], up_right = above[2][x + 2];
      if (finite) {
        here[0][x + 1] = here[1][x + 1] = here[2][x + 1] = d[x];
      } else if (f[x]) {
        here[0][x + 1] = up, here[1][x + 1] = up_left, here[2][x + 1] = up_right;
      } else {
        here[0][x + 1] = here[1][x + 1] = here[2][x + 1] = nan;
      }
      if (!finite && f[x]) {
        // The 8 directions in the order of fillMissingDisparityReference's table (the sort
        // below then sees the same sequence).
        const float v8[kDirections] = {
            left,
            walkWithEnd(map, right, x + 1, y, 1, 0, x),
            up,
            walkWithEnd(map, down[x], x, y + 1, 0, 1, y),
            up_left,
            up_right,
            walkWithEnd(map, down_left[x + y], x - 1, y + 1, -1, 1, y),
            walkWithEnd(map, down_right[x - y + h - 1], x + 1, y + 1, 1, 1, y)};
        int n = 0;
        for (int k = 0; k < kDirections; ++k) {
          const bool keep = std::isfinite(v8[k]);
          found[k] = keep ? v8[k] : kAfterAll;
          n += keep;
        }
        if (n > 0) {
          // The median of the directions: a hole inside one surface takes that surface's value,
          // and one stray neighbour (a thin post's edge, a wrong winner) does not decide it. An
          // occluded pixel belongs to the farther surface beside the occluder: the second lowest
          // (the lowest could be a stray value).
          sortEight(found);
          const float v = bg && bg[x] ? found[n > 1 ? 1 : 0] : found[(n - 1) / 2];
          int agree = 0;
          for (int i = 0; i < n; ++i) agree += std::fabs(found[i] - v) <= 1.f;
          out.push_back({x, y, v, max_confidence * static_cast<float>(agree) / kDirections});
        }
      }
      left = finite ? d[x] : f[x] ? left : nan;
    }
    std::swap(above, here);
  }
}

}  // namespace

void fillMissingDisparity(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                          const cv::Mat& background, float max_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            fillable.type() == CV_8UC1 && disparity.size() == confidence.size() &&
            disparity.size() == fillable.size());
  CV_Assert(background.empty() ||
            (background.type() == CV_8UC1 && background.size() == disparity.size()));
  const int h = disparity.rows;
  if (h == 0 || disparity.cols == 0) return;
  const Map map(disparity, fillable);
  // A few bands per thread: each starts with walks up from its first row.
  const int bands = std::min(h, std::max(1, cv::getNumThreads()) * 4);
  // Kept from call to call on the calling thread (the pipeline's): fresh pages cost more than
  // the fill itself on the development VM where most pixels are holes.
  // (The reference, not the thread_local's name, is what the worker threads see.)
  thread_local std::vector<std::vector<Filled>> kept;
  std::vector<std::vector<Filled>>& filled = kept;
  filled.resize(static_cast<std::size_t>(bands));
  for (std::vector<Filled>& band : filled) band.clear();
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b)
      fillBand(map, disparity, fillable, background, max_confidence,
               cv::Range(h * b / bands, h * (b + 1) / bands), filled[b]);
  });
  for (const std::vector<Filled>& band : filled)
    for (const Filled& p : band) {
      disparity.at<float>(p.y, p.x) = p.disparity;
      confidence.at<float>(p.y, p.x) = p.confidence;
    }
}

}  // namespace msstereo
