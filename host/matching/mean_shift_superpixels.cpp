// applyMeanShiftSegmentation of Algorithm 2. The paper segments the downsampled enhanced RGB
// image and upsamples the result to labelled superpixels; it does not say how filtered colours
// become regions. We join 4-neighbours whose filtered colours are close (union-find), then fold
// regions below a minimum size into their most similar neighbour, so every label is one
// connected region.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numeric>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The join test of colours a and b, sqrt(float squared distance) < tol, as squared distance <
// limit: the float square root is monotonic, so the least integer square failing the test is
// the limit.
int joinLimit(float tol) {
  int limit = 0;
  while (limit <= 3 * 255 * 255 && std::sqrt(static_cast<float>(limit)) < tol) ++limit;
  return limit;
}
inline bool joins(const std::uint8_t* a, const std::uint8_t* b, int limit) {
  const int d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2 < limit;
}

// Joins 4-neighbours of close filtered colour. Only the regions (the sets, each rooted at its
// smallest pixel) matter, not which unions made them, so: a row's runs of joined pixels are
// hung under the run's first pixel directly, and a vertical join is skipped where the one to its
// left, with both rows joined across, already connects the two pixels. Bands of rows in
// parallel, then the joins across the bands' borders: a band's unions touch only its own pixels.
void joinSimilarNeighbours(const cv::Mat& filtered, float tol, UnionFind& uf) {
  const int w = filtered.cols, h = filtered.rows, limit = joinLimit(tol);
  auto rightJoins = [&](int y, std::vector<std::uint8_t>& right) {
    const std::uint8_t* p = filtered.ptr<std::uint8_t>(y);
    for (int x = 0; x + 1 < w; ++x) right[x] = joins(p + 3 * x, p + 3 * x + 3, limit);
  };
  // The vertical joins between rows y and y + 1, given both rows' right joins.
  auto joinBelow = [&](int y, const std::vector<std::uint8_t>& right_above,
                       const std::vector<std::uint8_t>& right_below) {
    const std::uint8_t* p = filtered.ptr<std::uint8_t>(y);
    const std::uint8_t* q = filtered.ptr<std::uint8_t>(y + 1);
    bool left_joined = false;
    for (int x = 0; x < w; ++x) {
      const bool joined = joins(p + 3 * x, q + 3 * x, limit);
      if (joined && !(left_joined && right_above[x - 1] && right_below[x - 1]))
        uf.unite(y * w + x, (y + 1) * w + x);
      left_joined = joined;
    }
  };
  const int bands = std::max(1, std::min(h, cv::getNumThreads()));
  auto bandStart = [&](int b) { return static_cast<int>(static_cast<long>(h) * b / bands); };
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    std::vector<std::uint8_t> above(w), current(w);
    for (int b = r.start; b < r.end; ++b)
      for (int y = bandStart(b); y < bandStart(b + 1); ++y) {
        rightJoins(y, current);
        // The row's pixels are still single, so each joined pixel takes its run's first pixel.
        int* parent = &uf.parent[static_cast<std::size_t>(y) * w];
        for (int x = 1; x < w; ++x)
          if (current[x - 1]) parent[x] = parent[x - 1];
        if (y > bandStart(b)) joinBelow(y - 1, above, current);
        above.swap(current);
      }
  });
  std::vector<std::uint8_t> above(w), below(w);
  for (int b = 1; b < bands; ++b) {
    const int y = bandStart(b) - 1;
    if (y < 0) continue;
    rightJoins(y, above);
    rightJoins(y + 1, below);
    joinBelow(y, above, below);
  }
}

// Each pixel's region as a dense index, numbered in the order of the regions' roots (their
// smallest pixel index), which is the order in which a raster scan first meets them. A parent
// is never after its child (unite hangs the larger root under the smaller, find shortens
// paths towards the root), so one forward pass finds every pixel's region at its parent's.
std::vector<int> regionIndices(const UnionFind& uf, int& count) {
  const int n = static_cast<int>(uf.parent.size());
  std::vector<int> label(n);
  count = 0;
  for (int i = 0; i < n; ++i) {
    const int p = uf.parent[i];
    label[i] = p == i ? count++ : label[p];
  }
  return label;
}

// Folds regions smaller than min_pixels into the neighbour of closest mean colour, in up to
// four passes, each pass on the regions left by the one before; `label` holds each pixel's region
// (0..count-1, in the order of the regions' first pixels) and is renumbered the same way.
//
// The result is the one of the straightforward passes (tests/mean_shift_reference.hpp): per
// pass, every region's mean from float sums in raster order; for each small region the
// neighbour across its borders of least distance between means, the first such border in raster
// order (a pixel's right border before its lower one) on ties; then the unions in increasing
// region order. Faster, as:
// - the sums are integer and carried from pass to pass (a merged region's sums are its parts'
//   sums). While a channel's sum is at most 2^24 every partial float sum was exact, so the float
//   sum is that integer; the regions beyond it (a few very large ones) are summed again in
//   raster order as floats.
// - only the pixels of small regions are visited for their borders, and the first border of
//   least distance is found as the least (distance, position of the border) over the region's
//   pixels, in any order. A region small in a pass was made of regions small in the one before,
//   so each pass's list of small pixels is a part of the last one's.
void mergeSmallRegions(const cv::Mat& image, std::vector<int>& label, int& count, int min_pixels) {
  const int w = image.cols, h = image.rows, n = w * h;
  struct Region {
    int size;
    int sum[3];
    int best;  // the neighbour to fold into, -1 = none
  };
  std::vector<Region> region(count, Region{0, {0, 0, 0}, -1});
  // Per region of this pass, its least (distance, border) so far as one number: the distance's
  // float bits (a distance is >= 0, so its bits order as it does) above the border's key,
  // 2 * (the border's first pixel) + (1 for a lower border, 0 for a right one). So the least
  // pair is an atomic minimum, which the threads reach in any order.
  constexpr std::uint64_t kNone = ~std::uint64_t{0};
  std::unique_ptr<std::atomic<std::uint64_t>[]> least(new std::atomic<std::uint64_t>[count]);
  std::vector<float> mean(3 * static_cast<std::size_t>(count));  // apart: read per border
  for (int y = 0, i = 0; y < h; ++y) {
    const std::uint8_t* row = image.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x, ++i) {
      Region& g = region[label[i]];
      ++g.size;
      for (int c = 0; c < 3; ++c) g.sum[c] += row[3 * x + c];
    }
  }
  std::vector<int> small_pixels;
  small_pixels.reserve(n);
  for (int i = 0; i < n; ++i)
    if (region[label[i]].size < min_pixels) small_pixels.push_back(i);
  // The regions of a pass are the sets of this union-find over the first regions; `label` keeps
  // the first regions, and after each pass every entry of `parent` is made a root.
  UnionFind uf(count);
  std::vector<int>& parent = uf.parent;
  std::vector<int> roots(count);  // the regions of this pass, increasing
  std::iota(roots.begin(), roots.end(), 0);
  constexpr int kExactFloatSum = 1 << 24;
  std::vector<float> float_sum;  // raster-order float sums, for the regions beyond kExactFloatSum
  for (int pass = 0; pass < 4 && !small_pixels.empty(); ++pass) {
    bool any_inexact = false;
    for (const int r : roots) {
      const Region& g = region[r];
      any_inexact |= std::max({g.sum[0], g.sum[1], g.sum[2]}) > kExactFloatSum;
    }
    if (any_inexact) {
      float_sum.assign(3 * static_cast<std::size_t>(count), 0.f);
      for (int y = 0, i = 0; y < h; ++y) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x, ++i) {
          float* f = &float_sum[3 * static_cast<std::size_t>(parent[label[i]])];
          for (int c = 0; c < 3; ++c) f[c] += static_cast<float>(row[3 * x + c]);
        }
      }
    }
    for (const int r : roots) {
      Region& g = region[r];
      // cv::Vec3f / int: a product with the double reciprocal, rounded to float.
      const double inv = 1. / g.size;
      for (int c = 0; c < 3; ++c) {
        const float sum =
            g.sum[c] > kExactFloatSum ? float_sum[3 * r + c] : static_cast<float>(g.sum[c]);
        mean[3 * r + c] = static_cast<float>(sum * inv);
      }
      g.best = -1;
      least[r].store(kNone, std::memory_order_relaxed);
    }
    // The borders of the small regions: each region's least (distance, border position), its
    // pixels in parallel (measured at 1280x1024, the merge on the 640x512 image: 20 ms on one
    // core, mean_shift 56 -> 51 ms with this loop on two).
    auto regionAt = [&](int i) { return parent[label[i]]; };
    // One thread's walk: the least pair of the region it is on, handed to the shared minimum
    // when the walk moves to another region (consecutive small pixels mostly share one).
    struct Walk {
      int ra = -1, last_rb = -1;
      std::uint64_t last = 0, local = kNone;
    };
    auto handOver = [&](Walk& k) {
      if (k.ra < 0 || k.local == kNone) return;
      std::atomic<std::uint64_t>& a = least[k.ra];
      std::uint64_t seen = a.load(std::memory_order_relaxed);
      while (k.local < seen && !a.compare_exchange_weak(seen, k.local, std::memory_order_relaxed)) {
      }
    };
    auto consider = [&](Walk& k, int rb, std::uint32_t key) {
      std::uint64_t packed;
      if (rb == k.last_rb) {  // the same pair again: the same distance
        packed = (k.last & ~std::uint64_t{0xFFFFFFFFu}) | key;
      } else {
        // cv::norm of the float difference: squares summed in double, as OpenCV does.
        double sq = 0.;
        for (int c = 0; c < 3; ++c) {
          const double d = mean[3 * k.ra + c] - mean[3 * rb + c];  // the difference is a float
          sq += d * d;
        }
        const float dist = static_cast<float>(std::sqrt(sq));
        std::uint32_t bits;
        std::memcpy(&bits, &dist, sizeof bits);
        packed = static_cast<std::uint64_t>(bits) << 32 | key;
        k.last_rb = rb;
      }
      k.last = packed;
      k.local = std::min(k.local, packed);
    };
    cv::parallel_for_(cv::Range(0, static_cast<int>(small_pixels.size())), [&](const cv::Range& s) {
      Walk k;
      for (int j = s.start; j < s.end; ++j) {
        const int i = small_pixels[j];
        const int ra = regionAt(i), x = i % w;
        if (ra != k.ra) {
          handOver(k);
          k = Walk();
          k.ra = ra;
        }
        const auto key = static_cast<std::uint32_t>(2 * i);
        if (x + 1 < w && regionAt(i + 1) != ra) consider(k, regionAt(i + 1), key);
        if (i + w < n && regionAt(i + w) != ra) consider(k, regionAt(i + w), key + 1);
        if (x > 0 && regionAt(i - 1) != ra) consider(k, regionAt(i - 1), key - 2);
        if (i >= w && regionAt(i - w) != ra)
          consider(k, regionAt(i - w), static_cast<std::uint32_t>(2 * (i - w) + 1));
      }
      handOver(k);
    });
    // The neighbour across each small region's least border: the other side's region.
    for (const int r : roots) {
      const std::uint64_t packed = least[r].load(std::memory_order_relaxed);
      if (packed == kNone) continue;
      const int border = static_cast<int>(packed & 0xFFFFFFFFu), p = border / 2;
      const int q = border % 2 ? p + w : p + 1;
      region[r].best = regionAt(p) == r ? regionAt(q) : regionAt(p);
    }
    // In increasing region order, as the reference (with the smaller index as the root, the
    // order does not change the regions, but it is kept).
    bool merged = false;
    for (const int r : roots)
      if (region[r].best >= 0) {
        uf.unite(r, region[r].best);
        merged = true;
      }
    if (!merged) break;
    // Every entry a root: a parent is never after its child, so in increasing order each
    // entry's parent is already a root.
    for (int r = 0; r < count; ++r) parent[r] = parent[parent[r]];
    // A merged region's sums and size go to its root, the smallest of its parts.
    std::vector<int> next_roots;
    for (const int r : roots) {
      const int root = parent[r];
      if (root == r) {
        next_roots.push_back(r);
        continue;
      }
      Region &g = region[root], &part = region[r];
      g.size += part.size;
      for (int c = 0; c < 3; ++c) g.sum[c] += part.sum[c];
    }
    roots.swap(next_roots);
    std::vector<int> still_small;
    for (const int i : small_pixels)
      if (region[regionAt(i)].size < min_pixels) still_small.push_back(i);
    small_pixels.swap(still_small);
  }
  if (static_cast<int>(roots.size()) == count) return;
  // Renumbered 0..count-1 in the order of the regions' first pixels (their roots' order).
  std::vector<int> number(count);
  for (int k = 0; k < static_cast<int>(roots.size()); ++k) number[roots[k]] = k;
  for (int r = 0; r < count; ++r) number[r] = number[parent[r]];
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int i = rows.start * w; i < rows.end * w; ++i) label[i] = number[label[i]];
  });
  count = static_cast<int>(roots.size());
}

// cv::resize(small, out, size, 0, 0, cv::INTER_NEAREST) of the int labels, by its formula
// (OpenCV's resizeNN: source column min(floor(x / (width / small width)), small width - 1), the
// ratio in double, rows alike), in parallel over rows.
cv::Mat upsampleNearest(const int* small, int sw, int sh, cv::Size size) {
  cv::Mat out(size, CV_32SC1);
  const double ifx = 1. / (static_cast<double>(size.width) / sw);
  const double ify = 1. / (static_cast<double>(size.height) / sh);
  std::vector<int> column(size.width);
  for (int x = 0; x < size.width; ++x) column[x] = std::min(cvFloor(x * ifx), sw - 1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const int* src = small + static_cast<std::size_t>(std::min(cvFloor(y * ify), sh - 1)) * sw;
      int* dst = out.ptr<int>(y);
      for (int x = 0; x < size.width; ++x) dst[x] = src[column[x]];
    }
  });
  return out;
}

}  // namespace

Superpixels meanShiftSuperpixels(const cv::Mat& enhanced_rgb8, const SegmentationConfig& config) {
  CV_Assert(enhanced_rgb8.type() == CV_8UC3);
  const int factor = std::max(1, config.downsample);
  cv::Mat small;
  cv::resize(
      enhanced_rgb8, small,
      cv::Size(std::max(1, enhanced_rgb8.cols / factor), std::max(1, enhanced_rgb8.rows / factor)),
      0, 0, cv::INTER_AREA);
  cv::Mat filtered;
  meanShiftFilter(small, filtered, config.spatial_radius, config.color_radius, 1);

  const int w = filtered.cols, h = filtered.rows;
  UnionFind uf(w * h);
  joinSimilarNeighbours(filtered, static_cast<float>(config.merge_color_distance), uf);
  Superpixels out;
  std::vector<int> label = regionIndices(uf, out.count);
  if (config.min_region_pixels > 1)
    mergeSmallRegions(filtered, label, out.count, config.min_region_pixels);
  out.labels = upsampleNearest(label.data(), w, h, enhanced_rgb8.size());
  return out;
}

}  // namespace msstereo
