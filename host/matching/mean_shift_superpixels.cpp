// applyMeanShiftSegmentation of Algorithm 2. The paper segments the downsampled enhanced RGB
// image and upsamples the result to labelled superpixels; it does not say how filtered colours
// become regions. We join 4-neighbours whose filtered colours are close (union-find), then fold
// regions below a minimum size into their most similar neighbour, so every label is one
// connected region.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <numeric>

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

float colorDistance(const cv::Vec3b& a, const cv::Vec3b& b) {
  const float d0 = float(a[0]) - b[0], d1 = float(a[1]) - b[1], d2 = float(a[2]) - b[2];
  return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

// Folds regions smaller than min_pixels into the neighbour of closest mean colour. Each pass
// looks up every pixel's region once (the regions do not change until the pass's merges) and
// compares colours only across region borders where one side is small. The per-region tables
// are reset at the regions' roots only (a pass's first pixel of a region clears its sums), not
// over the whole image.
void mergeSmallRegions(const cv::Mat& image, UnionFind& uf, int min_pixels) {
  const int w = image.cols, h = image.rows, n = w * h;
  struct Region {
    int size;
    float sum[3], mean[3];  // float sums in raster order, as cv::Vec3f accumulated them
    int best;
    float best_dist;
  };
  std::vector<int> root(n), roots;
  std::vector<Region> region(n);
  roots.reserve(n);
  for (int pass = 0; pass < 4; ++pass) {
    roots.clear();
    for (int i = 0; i < n; ++i) region[i].size = 0;
    for (int y = 0, i = 0; y < h; ++y) {
      const std::uint8_t* row = image.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x, ++i) {
        const int r = root[i] = uf.find(i);
        Region& g = region[r];
        if (g.size++ == 0) {
          roots.push_back(r);
          g.sum[0] = g.sum[1] = g.sum[2] = 0.f;
        }
        for (int c = 0; c < 3; ++c) g.sum[c] += static_cast<float>(row[3 * x + c]);
      }
    }
    for (const int r : roots) {
      Region& g = region[r];
      // cv::Vec3f / int: a product with the double reciprocal, rounded to float.
      const double inv = 1. / g.size;
      for (int c = 0; c < 3; ++c) g.mean[c] = static_cast<float>(g.sum[c] * inv);
      g.best = -1;
      g.best_dist = 1e30f;
    }
    auto consider = [&](int ra, int rb) {
      if (ra == rb) return;
      Region &a = region[ra], &b = region[rb];
      if (a.size >= min_pixels && b.size >= min_pixels) return;
      // cv::norm of the float difference: squares summed in double, as OpenCV does.
      double sq = 0.;
      for (int c = 0; c < 3; ++c) {
        const double d = a.mean[c] - b.mean[c];  // the difference is a float
        sq += d * d;
      }
      const float dist = static_cast<float>(std::sqrt(sq));
      if (a.size < min_pixels && dist < a.best_dist) a.best_dist = dist, a.best = rb;
      if (b.size < min_pixels && dist < b.best_dist) b.best_dist = dist, b.best = ra;
    };
    for (int y = 0; y < h; ++y) {
      const int* r = &root[static_cast<std::size_t>(y) * w];
      for (int x = 0; x < w; ++x) {
        if (x + 1 < w) consider(r[x], r[x + 1]);
        if (y + 1 < h) consider(r[x], r[x + w]);
      }
    }
    // In increasing root order, as before (the order of the unions decides the new roots).
    std::sort(roots.begin(), roots.end());
    bool merged = false;
    for (const int r : roots)
      if (region[r].best >= 0) {
        uf.unite(r, region[r].best);
        merged = true;
      }
    if (!merged) break;
  }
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
  const float tol = static_cast<float>(config.merge_color_distance);
  // Joins pixel (x, y) with its right neighbour, and with the one below unless y is `last`.
  auto joinRow = [&](int y, int last) {
    const cv::Vec3b* row = filtered.ptr<cv::Vec3b>(y);
    const cv::Vec3b* below = y < last ? filtered.ptr<cv::Vec3b>(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w && colorDistance(row[x], row[x + 1]) < tol) uf.unite(y * w + x, y * w + x + 1);
      if (below && colorDistance(row[x], below[x]) < tol) uf.unite(y * w + x, (y + 1) * w + x);
    }
  };
  // Bands of rows in parallel, then the pairs across the bands' borders. A band's unions touch
  // only its own pixels, and the root of a set is always its smallest index whatever the order
  // of the unions, so the regions do not depend on the split.
  const int bands = std::max(1, std::min(h, cv::getNumThreads()));
  auto bandStart = [&](int b) { return static_cast<int>(static_cast<long>(h) * b / bands); };
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b)
      for (int y = bandStart(b); y < bandStart(b + 1); ++y) joinRow(y, bandStart(b + 1) - 1);
  });
  for (int b = 1; b < bands; ++b) {
    const int y = bandStart(b) - 1;
    if (y < 0) continue;
    const cv::Vec3b* row = filtered.ptr<cv::Vec3b>(y);
    const cv::Vec3b* below = filtered.ptr<cv::Vec3b>(y + 1);
    for (int x = 0; x < w; ++x)
      if (colorDistance(row[x], below[x]) < tol) uf.unite(y * w + x, (y + 1) * w + x);
  }
  if (config.min_region_pixels > 1) mergeSmallRegions(filtered, uf, config.min_region_pixels);

  cv::Mat small_labels(h, w, CV_32SC1);
  std::vector<int> compact(w * h, -1);
  int count = 0;
  for (int y = 0, i = 0; y < h; ++y) {
    int* out_row = small_labels.ptr<int>(y);
    for (int x = 0; x < w; ++x, ++i) {
      const int r = uf.find(i);
      if (compact[r] < 0) compact[r] = count++;
      out_row[x] = compact[r];
    }
  }
  Superpixels out;
  out.count = count;
  cv::resize(small_labels, out.labels, enhanced_rgb8.size(), 0, 0, cv::INTER_NEAREST);
  return out;
}

}  // namespace msstereo
