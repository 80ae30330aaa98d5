// The per-pixel stages of matcher v2 as they were before their fast forms (pixel_winners.cpp,
// remove_speckles.cpp, fill_missing_disparity.cpp, fuse_disparity.cpp, dropUnconfident): the
// obvious scalar loops, unchanged (the plane model and its least squares, which the fast
// fusion kept as they were, are shared: matching/plane_fit.hpp). Slow; kept so that tests hold
// the fast forms bit-exact with them and the benchmarks have their baseline.
#include "matching/pixel_stages_reference.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "matching/group_pixels.hpp"
#include "matching/plane_fit.hpp"

namespace msstereo {

PixelWinners pixelWinnersReference(const CostVolume& costs, bool rgb_is_left) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  PixelWinners out;
  out.disparity.create(h, w, CV_16SC1);
  out.margin.create(h, w, CV_32FC1);
  out.other_disparity.create(h, w, CV_16SC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<int> row_best;
    for (int y = rows.start; y < rows.end; ++y) {
      short* dref = out.disparity.ptr<short>(y);
      float* mref = out.margin.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        int best = 0;
        for (int d = 1; d < nd; ++d)
          if (c[d] < c[best]) best = d;
        if (c[best] >= CostVolume::kMaxCost) {
          dref[x] = -1;
          mref[x] = 0.f;
          continue;
        }
        // The second candidate must be a different match, not the winner's own slope.
        int second = CostVolume::kMaxCost;
        for (int d = 0; d < nd; ++d)
          if (d < best - 1 || d > best + 1) second = std::min<int>(second, c[d]);
        dref[x] = static_cast<short>(best);
        mref[x] = static_cast<float>(second - c[best]) / static_cast<float>(std::max(second, 1));
      }
      // Other view: pixel xo sees reference pixel xo + d (RGB left) or xo - d. Scattered from
      // the reference pixels in memory order (one sequential pass over the row's costs); the
      // first of equal costs in d wins, as in the reference view: with RGB left a given xo
      // meets its candidates in increasing d (strict <), with RGB right in decreasing d (<=).
      short* doth = out.other_disparity.ptr<short>(y);
      std::vector<int>& best_cost = row_best;
      best_cost.assign(w, CostVolume::kMaxCost);
      std::fill(doth, doth + w, static_cast<short>(-1));
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        for (int d = 0; d < nd; ++d) {
          const int xo = rgb_is_left ? x - d : x + d;
          if (xo < 0 || xo >= w) break;
          const int v = c[d];
          if (v < best_cost[xo] || (!rgb_is_left && v == best_cost[xo] && doth[xo] >= 0)) {
            best_cost[xo] = v;
            doth[xo] = static_cast<short>(d);
          }
        }
      }
    }
  });
  return out;
}

cv::Mat leftRightConsistentReference(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const short* d = winners.disparity.ptr<short>(y);
    const short* o = winners.other_disparity.ptr<short>(y);
    std::uint8_t* m = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      m[x] = 0;
      if (d[x] < 0) continue;
      const int xo = rgb_is_left ? x - d[x] : x + d[x];
      if (xo < 0 || xo >= w || o[xo] < 0) continue;
      if (std::abs(o[xo] - d[x]) <= tolerance) m[x] = 255;
    }
  }
  return out;
}

cv::Mat occludedInOtherViewReference(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out = cv::Mat::zeros(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const short* d = winners.disparity.ptr<short>(y);
    const short* o = winners.other_disparity.ptr<short>(y);
    std::uint8_t* m = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (d[x] < 0) continue;
      const int xo = rgb_is_left ? x - d[x] : x + d[x];
      if (xo >= 0 && xo < w && o[xo] > d[x] + tolerance) m[x] = 255;
    }
  }
  return out;
}

int removeSpecklesReference(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step) {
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

void fillMissingDisparityReference(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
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

namespace {

using fusion::fitLeastSquares;
using fusion::Plane;
using fusion::Sample;

// RANSAC with a fixed-seed generator per superpixel (same result on every run and thread count),
// then least squares on the inliers of the best hypothesis.
Plane fitPlane(const std::vector<Sample>& s, double inlier, unsigned seed) {
  Plane best;
  const int n = static_cast<int>(s.size());
  constexpr int kIterations = 24;
  std::uint32_t state = seed * 2654435761u + 12345u;
  auto next = [&]() {
    state ^= state << 13, state ^= state >> 17, state ^= state << 5;
    return state;
  };
  int best_inliers = -1;
  for (int it = 0; it < kIterations; ++it) {
    const Sample& p0 = s[next() % n];
    const Sample& p1 = s[next() % n];
    const Sample& p2 = s[next() % n];
    const double ux = p1.x - p0.x, uy = p1.y - p0.y, ud = p1.d - p0.d;
    const double vx = p2.x - p0.x, vy = p2.y - p0.y, vd = p2.d - p0.d;
    const double det = ux * vy - uy * vx;
    Plane h;
    if (std::fabs(det) < 1e-6) {
      h.c = p0.d;  // degenerate sample: try the fronto-parallel plane through p0
    } else {
      h.a = (ud * vy - vd * uy) / det;
      h.b = (vd * ux - ud * vx) / det;
      h.c = p0.d - h.a * p0.x - h.b * p0.y;
    }
    int count = 0;
    for (const auto& q : s) count += std::fabs(h.at(q.x, q.y) - q.d) <= inlier;
    if (count > best_inliers) best_inliers = count, best = h;
  }
  std::vector<Sample> in;
  in.reserve(best_inliers);
  for (const auto& q : s)
    if (std::fabs(best.at(q.x, q.y) - q.d) <= inlier) in.push_back(q);
  Plane refined;
  if (!fitLeastSquares(in, refined)) return best;
  int count = 0;
  for (const auto& q : s) count += std::fabs(refined.at(q.x, q.y) - q.d) <= inlier;
  if (count < best_inliers) refined = best, count = best_inliers;
  refined.support = static_cast<double>(count) / n;
  refined.valid = true;
  return refined;
}

}  // namespace

FusedDisparity fuseDisparityReference(const PixelWinners& winners, const cv::Mat& consistent,
                                      const Superpixels& superpixels,
                                      const SuperpixelDisparity& fallback,
                                      const cv::Mat& invalid_mask, const PixelMatchConfig& config) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  FusedDisparity out;
  out.disparity.create(h, w, CV_32FC1);
  out.confidence.create(h, w, CV_32FC1);
  out.own = cv::Mat::zeros(h, w, CV_8UC1);
  out.disparity.setTo(nan);
  out.confidence.setTo(nan);

  auto reliable = [&](int x, int y) {
    return consistent.at<std::uint8_t>(y, x) != 0 &&
           winners.margin.at<float>(y, x) >= static_cast<float>(config.uniqueness);
  };
  const bool fill = config.fill == "plane";
  const float margin_full = static_cast<float>(std::max(1e-6, config.margin_full));

  std::vector<int> start, order;
  groupPixels(superpixels, invalid_mask, start, order);
  cv::parallel_for_(cv::Range(0, superpixels.count), [&](const cv::Range& range) {
    std::vector<Sample> samples;
    for (int k = range.start; k < range.end; ++k) {
      const int b = start[k], e = start[k + 1];
      if (b == e) continue;
      samples.clear();
      for (int i = b; i < e; ++i) {
        const int x = order[i] % w, y = order[i] / w;
        if (!reliable(x, y)) continue;
        samples.push_back({x, y, static_cast<float>(winners.disparity.at<short>(y, x))});
      }
      Plane plane;
      if (fill && static_cast<int>(samples.size()) >= config.plane_min_pixels)
        plane = fitPlane(samples, config.plane_inlier, static_cast<unsigned>(k));
      const double coverage = static_cast<double>(samples.size()) / (e - b);
      const float plane_conf = static_cast<float>(0.5 * plane.support * std::sqrt(coverage));
      const float sp_value =
          k < static_cast<int>(fallback.disparity.size()) ? fallback.disparity[k] : nan;
      const float sp_conf = k < static_cast<int>(fallback.confidence.size())
                                ? 0.1f * std::min(1.f, std::max(0.f, fallback.confidence[k]))
                                : 0.f;
      for (int i = b; i < e; ++i) {
        const int x = order[i] % w, y = order[i] / w;
        float& d = out.disparity.at<float>(y, x);
        float& c = out.confidence.at<float>(y, x);
        if (reliable(x, y)) {
          d = winners.disparity.at<short>(y, x);
          c = 0.5f + 0.5f * std::min(1.f, winners.margin.at<float>(y, x) / margin_full);
          out.own.at<std::uint8_t>(y, x) = 255;
        } else if (!fill) {
          continue;
        } else if (plane.valid) {
          d = static_cast<float>(std::max(0.0, plane.at(x, y)));
          c = plane_conf;
        } else if (std::isfinite(sp_value)) {
          d = sp_value;
          c = sp_conf;
        }
      }
    }
  });
  return out;
}

void dropUnconfidentReference(cv::Mat& disparity, cv::Mat& confidence, float min_confidence) {
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    float* c = confidence.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (std::isnan(c[x])) c[x] = 0.f;  // a subpixel value without a confidence: the lowest
      if (!std::isfinite(d[x]) || c[x] < min_confidence) {
        d[x] = std::numeric_limits<float>::quiet_NaN();
        c[x] = std::numeric_limits<float>::quiet_NaN();
      }
    }
  }
}

}  // namespace msstereo
