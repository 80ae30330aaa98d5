// Small islands of disparity that differ from everything around them are almost always wrong
// matches (a patch of repeated texture, a glint); real surfaces, a thin post included, are
// connected over many pixels. Removed here, they are filled from their surroundings afterwards.
//
// Connected components of runs: a run is a maximal piece of a row whose neighbours are joined
// (both finite, a step of at most max_step). Rows are cut into runs in parallel; the runs of
// two rows that touch at a joined pair of pixels are united (union-find over the runs, the row
// pairs inside each band of rows in parallel, as those unite only the band's own runs, then the
// pairs across the bands' borders); a component's size is the sum of its runs' lengths, and the
// runs of the small ones are cleared in parallel. Which pixels form a region does not depend on
// the order in which runs are united, so the result is removeSpecklesReference's bit for bit
// (tests/test_matching_pixel_stages_speed.cpp). A flood fill per region, pixel by pixel, took
// 10 ms at 1280x1024 on two cores; this takes about a third of it.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

struct Run {
  int x0, x1;  // columns [x0, x1)
};

// Whether two neighbouring pixels, of disparities a (finite) and b, lie on one surface.
inline bool joined(float a, float b, float step) {
  return std::isfinite(b) && std::fabs(b - a) <= step;
}

// The runs of row d (w pixels), passed to emit(x0, x1) from left to right; returns their number.
template <class Emit>
int rowRuns(const float* d, int w, float step, Emit emit) {
  int n = 0;
  for (int x = 0; x < w;) {
    if (!std::isfinite(d[x])) {
      ++x;
      continue;
    }
    const int x0 = x;
    while (x + 1 < w && joined(d[x], d[x + 1], step)) ++x;
    emit(x0, ++x);
    ++n;
  }
  return n;
}

// Union-find over run indices; a root is the smallest index of its set.
struct RunSets {
  std::vector<int> parent;
  int find(int i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;
  }
};

// Unites the runs of rows y and y + 1 (run indices [a0, a1) and [b0, b1)) that touch at a joined
// pair of pixels.
void uniteRows(const cv::Mat& disparity, int y, const Run* runs, int a0, int a1, int b0, int b1,
               float step, RunSets& sets) {
  const float* up = disparity.ptr<float>(y);
  const float* down = disparity.ptr<float>(y + 1);
  for (int a = a0, b = b0; a < a1 && b < b1;) {
    const int lo = std::max(runs[a].x0, runs[b].x0), hi = std::min(runs[a].x1, runs[b].x1);
    for (int x = lo; x < hi; ++x)
      if (joined(up[x], down[x], step)) {
        sets.unite(a, b);
        break;
      }
    if (runs[a].x1 < runs[b].x1)
      ++a;
    else
      ++b;
  }
}

}  // namespace

int removeSpeckles(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            disparity.size() == confidence.size() && max_size >= 0);
  const int w = disparity.cols, h = disparity.rows;
  // Every region has at least one pixel: none is smaller than 0 or 1.
  if (w == 0 || h == 0 || max_size <= 1) return 0;
  // Kept from call to call on the calling thread: made afresh, the page faults of these (up to
  // 8 bytes a pixel) would cost about as much as the stage (the worker threads see them through
  // the references).
  thread_local std::vector<Run> kept_runs;
  thread_local RunSets kept_sets;
  thread_local std::vector<int> kept_size;
  std::vector<Run>& runs = kept_runs;
  RunSets& sets = kept_sets;
  std::vector<int>& size = kept_size;

  // Runs of row y: [first[y], first[y + 1]). Counted first, then written in place: the scan is
  // cheap beside per-row lists joined afterwards.
  std::vector<int> first(static_cast<std::size_t>(h) + 1, 0);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y)
      first[y + 1] = rowRuns(disparity.ptr<float>(y), w, max_step, [](int, int) {});
  });
  for (int y = 0; y < h; ++y) first[y + 1] += first[y];
  const int count = first[h];
  if (runs.size() < static_cast<std::size_t>(count)) runs.resize(count);
  sets.parent.resize(count);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y) {
      int i = first[y];
      rowRuns(disparity.ptr<float>(y), w, max_step, [&](int x0, int x1) {
        runs[i] = {x0, x1};
        sets.parent[i] = i;
        ++i;
      });
    }
  });

  // Bands of rows: the pairs inside a band unite only that band's runs, so bands run side by
  // side; then the pairs across bands.
  const int bands = std::min(h, std::max(1, cv::getNumThreads()) * 4);
  auto bandStart = [&](int b) { return static_cast<int>(static_cast<long>(h) * b / bands); };
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b)
      for (int y = bandStart(b); y + 1 < bandStart(b + 1); ++y)
        uniteRows(disparity, y, runs.data(), first[y], first[y + 1], first[y + 1], first[y + 2],
                  max_step, sets);
  });
  for (int b = 1; b < bands; ++b) {
    const int y = bandStart(b) - 1;
    if (y >= 0)
      uniteRows(disparity, y, runs.data(), first[y], first[y + 1], first[y + 1], first[y + 2],
                max_step, sets);
  }

  // Sizes at the roots, then every run of a small component cleared.
  size.assign(count, 0);
  for (int i = 0; i < count; ++i) {
    const int root = sets.find(i);
    sets.parent[i] = root;
    size[root] += runs[i].x1 - runs[i].x0;
  }
  int removed = 0;
  for (int i = 0; i < count; ++i)
    if (sets.parent[i] == i && size[i] < max_size) removed += size[i];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      for (int i = first[y]; i < first[y + 1]; ++i) {
        if (size[sets.parent[i]] >= max_size) continue;
        std::fill(d + runs[i].x0, d + runs[i].x1, nan);
        std::fill(c + runs[i].x0, c + runs[i].x1, nan);
      }
    }
  });
  return removed;
}

}  // namespace msstereo
