// meanShiftSuperpixels as first written (a serial join, per-pixel cv::Vec3f tables over the whole
// image in every pass of the small-region merge, raster-order compaction, cv::resize for the
// upsampling), kept here, unchanged, as the reference of the parity tests.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"

namespace msstereo::test {
namespace reference {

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

inline float colorDistance(const cv::Vec3b& a, const cv::Vec3b& b) {
  const float d0 = float(a[0]) - b[0], d1 = float(a[1]) - b[1], d2 = float(a[2]) - b[2];
  return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

// Folds regions smaller than min_pixels into the neighbour of closest mean colour. Each pass
// looks up every pixel's region once (the regions do not change until the pass's merges) and
// compares colours only across region borders where one side is small.
inline void mergeSmallRegions(const cv::Mat& image, UnionFind& uf, int min_pixels) {
  const int w = image.cols, h = image.rows, n = w * h;
  std::vector<int> root(n), size(n), best(n);
  std::vector<cv::Vec3f> sum(n), mean(n);
  std::vector<float> best_dist(n);
  for (int pass = 0; pass < 4; ++pass) {
    std::fill(size.begin(), size.end(), 0);
    std::fill(sum.begin(), sum.end(), cv::Vec3f(0, 0, 0));
    for (int y = 0, i = 0; y < h; ++y) {
      const cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x, ++i) {
        const int r = root[i] = uf.find(i);
        ++size[r];
        sum[r] += cv::Vec3f(row[x][0], row[x][1], row[x][2]);
      }
    }
    for (int r = 0; r < n; ++r)
      if (size[r] > 0) mean[r] = sum[r] / size[r];
    std::fill(best.begin(), best.end(), -1);
    std::fill(best_dist.begin(), best_dist.end(), 1e30f);
    auto consider = [&](int ra, int rb) {
      if (ra == rb || (size[ra] >= min_pixels && size[rb] >= min_pixels)) return;
      const float dist = static_cast<float>(cv::norm(mean[ra] - mean[rb]));
      if (size[ra] < min_pixels && dist < best_dist[ra]) best_dist[ra] = dist, best[ra] = rb;
      if (size[rb] < min_pixels && dist < best_dist[rb]) best_dist[rb] = dist, best[rb] = ra;
    };
    for (int y = 0; y < h; ++y) {
      const int* r = &root[static_cast<std::size_t>(y) * w];
      for (int x = 0; x < w; ++x) {
        if (x + 1 < w) consider(r[x], r[x + 1]);
        if (y + 1 < h) consider(r[x], r[x + w]);
      }
    }
    bool merged = false;
    for (int r = 0; r < n; ++r)
      if (best[r] >= 0) {
        uf.unite(r, best[r]);
        merged = true;
      }
    if (!merged) break;
  }
}

}  // namespace reference

inline Superpixels referenceMeanShiftSuperpixels(const cv::Mat& enhanced_rgb8,
                                                 const SegmentationConfig& config) {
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
  reference::UnionFind uf(w * h);
  const float tol = static_cast<float>(config.merge_color_distance);
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b* row = filtered.ptr<cv::Vec3b>(y);
    const cv::Vec3b* below = y + 1 < h ? filtered.ptr<cv::Vec3b>(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w && reference::colorDistance(row[x], row[x + 1]) < tol)
        uf.unite(y * w + x, y * w + x + 1);
      if (below && reference::colorDistance(row[x], below[x]) < tol)
        uf.unite(y * w + x, (y + 1) * w + x);
    }
  }
  if (config.min_region_pixels > 1)
    reference::mergeSmallRegions(filtered, uf, config.min_region_pixels);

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

}  // namespace msstereo::test
