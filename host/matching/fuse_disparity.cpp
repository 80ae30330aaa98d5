// Matcher v2's fusion of per-pixel winners with the superpixel stage. A pixel whose own winner is
// reliable keeps it, so a 3-7 px post that has no superpixel of its own survives; only the
// unreliable pixels take a value from their superpixel, and that value is a plane fitted to the
// superpixel's reliable pixels, so slanted ground is not flattened to one disparity.
//
// Three passes, two of them parallel over bands of rows: every pixel's own value (and, counted
// per band and superpixel, where its reliable pixels are), the plane of each superpixel from its
// reliable pixels gathered in raster order (a counting sort, each band writing its own slots),
// then every unreliable pixel from its superpixel's plane or value. Each output pixel is written
// once, by the thread of its band. The same planes and values as fuseDisparityReference, bit for
// bit (tests/test_pixel_stages_speed.cpp): the samples reach the RANSAC in the same order, and its
// arithmetic is unchanged.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "matching/plane_fit.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

using fusion::fitLeastSquares;
using fusion::Plane;
using fusion::Sample;

// One superpixel's samples, contiguous in the gathered arrays (one per coordinate, so that the
// inlier counts, the RANSAC's whole cost, vectorise).
struct SampleSpan {
  const int *x, *y;
  const float* d;
  int n;
  std::size_t size() const { return static_cast<std::size_t>(n); }
  Sample operator[](std::size_t i) const { return {x[i], y[i], d[i]}; }
};

// The samples within `inlier` of the plane h.
int countInliers(const Plane& h, const SampleSpan& s, double inlier) {
  int count = 0;
  for (int i = 0; i < s.n; ++i) count += std::fabs(h.at(s.x[i], s.y[i]) - s.d[i]) <= inlier;
  return count;
}

// RANSAC with a fixed-seed generator per superpixel (same result on every run and thread count),
// then least squares on the inliers of the best hypothesis.
Plane fitPlane(const SampleSpan& s, double inlier, unsigned seed) {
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
    const Sample p0 = s[next() % n];
    const Sample p1 = s[next() % n];
    const Sample p2 = s[next() % n];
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
    const int count = countInliers(h, s, inlier);
    if (count > best_inliers) best_inliers = count, best = h;
  }
  std::vector<Sample> in;
  in.reserve(best_inliers);
  for (int i = 0; i < n; ++i)
    if (std::fabs(best.at(s.x[i], s.y[i]) - s.d[i]) <= inlier) in.push_back(s[i]);
  Plane refined;
  if (!fitLeastSquares(in, refined)) return best;
  int count = countInliers(refined, s, inlier);
  if (count < best_inliers) refined = best, count = best_inliers;
  refined.support = static_cast<double>(count) / n;
  refined.valid = true;
  return refined;
}

}  // namespace

FusedDisparity fuseDisparity(const PixelWinners& winners, const cv::Mat& consistent,
                             const Superpixels& superpixels, const SuperpixelDisparity& fallback,
                             const cv::Mat& invalid_mask, const PixelMatchConfig& config) {
  const int w = winners.disparity.cols, h = winners.disparity.rows, count = superpixels.count;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  FusedDisparity out;
  out.disparity.create(h, w, CV_32FC1);
  out.confidence.create(h, w, CV_32FC1);
  out.own.create(h, w, CV_8UC1);
  const float uniqueness = static_cast<float>(config.uniqueness);
  const bool fill = config.fill == "plane";
  const float margin_full = static_cast<float>(std::max(1e-6, config.margin_full));
  const int bands = std::max(1, std::min(h, std::max(1, cv::getNumThreads()) * 4));
  auto bandRows = [&](int b) { return cv::Range(h * b / bands, h * (b + 1) / bands); };

  // Pass 1: the own winners; per band and superpixel, the valid pixels and the reliable ones.
  std::vector<int> valid_count(static_cast<std::size_t>(bands) * count, 0);
  std::vector<int> slot(static_cast<std::size_t>(bands) * count, 0);
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b) {
      int* valid = valid_count.data() + static_cast<std::size_t>(b) * count;
      int* reliable = slot.data() + static_cast<std::size_t>(b) * count;
      const cv::Range rows = bandRows(b);
      for (int y = rows.start; y < rows.end; ++y) {
        const short* wd = winners.disparity.ptr<short>(y);
        const float* wm = winners.margin.ptr<float>(y);
        const std::uint8_t* cons = consistent.ptr<std::uint8_t>(y);
        const std::uint8_t* inv =
            invalid_mask.empty() ? nullptr : invalid_mask.ptr<std::uint8_t>(y);
        const int* label = superpixels.labels.ptr<int>(y);
        float* d = out.disparity.ptr<float>(y);
        float* c = out.confidence.ptr<float>(y);
        std::uint8_t* own = out.own.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) {
          const bool is_valid = !inv || !inv[x];
          const bool is_reliable = is_valid && cons[x] != 0 && wm[x] >= uniqueness;
          d[x] = is_reliable ? static_cast<float>(wd[x]) : nan;
          c[x] = is_reliable ? 0.5f + 0.5f * std::min(1.f, wm[x] / margin_full) : nan;
          own[x] = is_reliable ? 255 : 0;
          if (is_valid) ++valid[label[x]];
          if (is_reliable) ++reliable[label[x]];
        }
      }
    }
  });
  // Slots: superpixel k's reliable pixels are sample_*[start[k] .. start[k + 1]), band by band.
  std::vector<int> start(static_cast<std::size_t>(count) + 1, 0), valid_total(count, 0);
  for (int k = 0, next = 0; k < count; ++k) {
    start[k] = next;
    for (int b = 0; b < bands; ++b) {
      const std::size_t i = static_cast<std::size_t>(b) * count + k;
      const int n = slot[i];
      slot[i] = next;
      next += n;
      valid_total[k] += valid_count[i];
    }
    start[k + 1] = next;
  }
  // Kept from call to call on the calling thread (the pipeline's): a fresh 12 MB (1280x1024)
  // cost more in page faults than the whole fusion on the development VM (20 ms).
  // (References, not the thread_locals' names, are what the worker threads see.)
  thread_local std::vector<int> kept_x, kept_y;
  thread_local std::vector<float> kept_d;
  std::vector<int>&sample_x = kept_x, &sample_y = kept_y;
  std::vector<float>& sample_d = kept_d;
  const std::size_t samples = static_cast<std::size_t>(start[count]);
  if (sample_x.size() < samples) sample_x.resize(samples), sample_y.resize(samples);
  if (sample_d.size() < samples) sample_d.resize(samples);
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b) {
      int* next = slot.data() + static_cast<std::size_t>(b) * count;
      const cv::Range rows = bandRows(b);
      for (int y = rows.start; y < rows.end; ++y) {
        const std::uint8_t* own = out.own.ptr<std::uint8_t>(y);
        const short* wd = winners.disparity.ptr<short>(y);
        const int* label = superpixels.labels.ptr<int>(y);
        for (int x = 0; x < w; ++x)
          if (own[x]) {
            const int i = next[label[x]]++;
            sample_x[i] = x, sample_y[i] = y, sample_d[i] = static_cast<float>(wd[x]);
          }
      }
    }
  });

  // Pass 2: each superpixel's plane (or value) for its unreliable pixels.
  struct Fill {
    Plane plane;
    float plane_conf = 0.f, value = 0.f, value_conf = 0.f;
  };
  std::vector<Fill> fills(fill ? count : 0);
  if (fill)
    cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        if (valid_total[k] == 0) continue;
        const SampleSpan s{sample_x.data() + start[k], sample_y.data() + start[k],
                           sample_d.data() + start[k], start[k + 1] - start[k]};
        Fill& f = fills[k];
        if (s.size() >= static_cast<std::size_t>(config.plane_min_pixels))
          f.plane = fitPlane(s, config.plane_inlier, static_cast<unsigned>(k));
        const double coverage = static_cast<double>(s.size()) / valid_total[k];
        f.plane_conf = static_cast<float>(0.5 * f.plane.support * std::sqrt(coverage));
        f.value = k < static_cast<int>(fallback.disparity.size()) ? fallback.disparity[k] : nan;
        f.value_conf = k < static_cast<int>(fallback.confidence.size())
                           ? 0.1f * std::min(1.f, std::max(0.f, fallback.confidence[k]))
                           : 0.f;
      }
    });

  // Pass 3: the unreliable valid pixels from their superpixel.
  if (fill)
    cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
      for (int b = r.start; b < r.end; ++b) {
        const cv::Range rows = bandRows(b);
        for (int y = rows.start; y < rows.end; ++y) {
          const std::uint8_t* inv =
              invalid_mask.empty() ? nullptr : invalid_mask.ptr<std::uint8_t>(y);
          const std::uint8_t* own = out.own.ptr<std::uint8_t>(y);
          const int* label = superpixels.labels.ptr<int>(y);
          float* d = out.disparity.ptr<float>(y);
          float* c = out.confidence.ptr<float>(y);
          for (int x = 0; x < w; ++x) {
            if (own[x] || (inv && inv[x])) continue;
            const Fill& f = fills[label[x]];
            if (f.plane.valid) {
              d[x] = static_cast<float>(std::max(0.0, f.plane.at(x, y)));
              c[x] = f.plane_conf;
            } else if (std::isfinite(f.value)) {
              d[x] = f.value;
              c[x] = f.value_conf;
            }
          }
        }
      }
    });
  return out;
}

}  // namespace msstereo
