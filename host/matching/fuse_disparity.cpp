// Matcher v2's fusion of per-pixel winners with the superpixel stage. A pixel whose own winner is
// reliable keeps it, so a 3-7 px post that has no superpixel of its own survives; only the
// unreliable pixels take a value from their superpixel, and that value is a plane fitted to the
// superpixel's reliable pixels, so slanted ground is not flattened to one disparity.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <limits>

#include "matching/group_pixels.hpp"

namespace msstereo {
namespace {

struct Plane {
  double a = 0, b = 0, c = 0;  // d = a * x + b * y + c
  double support = 0;          // inlier share of the reliable pixels
  bool valid = false;
  double at(int x, int y) const { return a * x + b * y + c; }
};

struct Sample {
  int x, y;
  float d;
};

// Least squares through the given samples (centred coordinates keep the 3x3 system well
// conditioned); false when the samples are (nearly) collinear.
bool fitLeastSquares(const std::vector<Sample>& s, Plane& p) {
  if (s.size() < 3) return false;
  double mx = 0, my = 0, md = 0;
  for (const auto& q : s) mx += q.x, my += q.y, md += q.d;
  const double n = static_cast<double>(s.size());
  mx /= n, my /= n, md /= n;
  double sxx = 0, sxy = 0, syy = 0, sxd = 0, syd = 0;
  for (const auto& q : s) {
    const double dx = q.x - mx, dy = q.y - my, dd = q.d - md;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy, sxd += dx * dd, syd += dy * dd;
  }
  const double det = sxx * syy - sxy * sxy;
  if (det <= 1e-9 * std::max(1.0, sxx * syy)) {
    // Collinear support (a one-pixel-wide strip): fronto-parallel at the mean.
    p.a = p.b = 0;
  } else {
    p.a = (sxd * syy - syd * sxy) / det;
    p.b = (syd * sxx - sxd * sxy) / det;
  }
  p.c = md - p.a * mx - p.b * my;
  return true;
}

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

FusedDisparity fuseDisparity(const PixelWinners& winners, const cv::Mat& consistent,
                             const Superpixels& superpixels, const SuperpixelDisparity& fallback,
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

}  // namespace msstereo
