// Matcher v2: depth edges moved onto colour edges. Every cost that compares windows (the
// descriptors' patches, the support window, the semi-global paths) lets a textured foreground
// win a few pixels of the background beside it: its depth spreads past its outline
// ("fattening"), with full confidence, and the left-right check agrees, since both views fatten
// alike. Counted on the dev suite before this step: background pixels carrying a nearer
// surface's disparity (within 2 px of it, more than 2 px off their own, a step of over 4 px
// within 8 px) were 3.3-10.6 % of the known pixels of the Middlebury sets and 0.6-1.5 % of the
// warped sets' (the posts' sides), a fifth to a third of all their bad pixels.
//
// Fattening takes the background side of the true outline, so each disparity step along a row
// looks for a stronger colour edge within `radius` px on its nearer side; where one exists, and
// the pixels between it and the step look more like the far side than like the near side, those
// pixels take the far side's disparity and become guesses, which refineGuesses then decides from
// their reliable neighbours of a like colour.
//
// Rows only: the search runs along them, so that is where windows fatten most. Columns too were
// measured (dev suite): 0.3 points less bad-2 on the Middlebury sets, but thin posts lost 0.7
// points (a post's column broken by a wrong pixel is a step, and the post's own texture gives
// stronger edges than its top). A thin object is a short run of its depth along the row; it
// keeps every pixel (a run must keep `radius` px beyond the new edge), so a post or rod stays as
// wide as matched.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// Neighbours further apart than this (px) are a depth step; closer ones are one surface.
constexpr float kMinStep = 2.f;
// The colour edge a step moves to must be at least this strong (|dB| + |dG| + |dR|, 8-bit
// levels): below it the outline is too faint to tell where the surface ends.
constexpr int kMinContrast = 24;

inline int contrast(const cv::Vec3b& a, const cv::Vec3b& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// The summed colour of pixels [first, last] and their count.
struct ColourSum {
  int bgr[3] = {0, 0, 0};
  int n = 0;
};

ColourSum sumColours(const cv::Vec3b* colour, int first, int last) {
  ColourSum s;
  for (int p = first; p <= last; ++p)
    for (int ch = 0; ch < 3; ++ch) s.bgr[ch] += colour[p][ch];
  s.n = last - first + 1;
  return s;
}

// |dB| + |dG| + |dR| between the two sums' mean colours.
float meanDistance(const ColourSum& a, const ColourSum& b) {
  int d = 0;
  for (int ch = 0; ch < 3; ++ch) d += std::abs(a.bgr[ch] * b.n - b.bgr[ch] * a.n);
  return static_cast<float>(d) / static_cast<float>(a.n * b.n);
}

inline bool sameSurface(float a, float b) {
  return std::isfinite(a) && std::isfinite(b) && std::fabs(a - b) <= kMinStep;
}

// One row of n pixels; `original` is its disparity before this step, where the steps are found
// (a moved step is not moved again), `d` and `c` are written.
int snapRow(float* d, float* c, const cv::Vec3b* colour, const float* original, int n, int radius,
            float guess_confidence) {
  int moved = 0;
  for (int x = 0; x + 1 < n; ++x) {
    const float a = original[x], b = original[x + 1];
    if (!std::isfinite(a) || !std::isfinite(b) || std::fabs(a - b) <= kMinStep) continue;
    // The near side runs from the step towards dir (-1: left of it, +1: right); its first pixel
    // is `start`, the far side's `far`.
    const int dir = a > b ? -1 : 1;
    const int start = dir < 0 ? x : x + 1, far = dir < 0 ? x + 1 : x;
    // The strongest edge between pixels q and q + dir (q on the near surface, within radius of
    // the step), stronger than the step's own; pixels start..q would move.
    int best = contrast(colour[far], colour[start]), best_q = -1;
    for (int k = 0; k < radius; ++k) {
      const int q = start + dir * k, next = q + dir;
      if (next < 0 || next >= n || !sameSurface(original[q], original[next])) break;
      const int s = contrast(colour[q], colour[next]);
      if (s > best) best = s, best_q = q;
    }
    if (best_q < 0 || best < kMinContrast) continue;
    // The near surface must go on for `radius` px beyond the edge (not a thin object), and for
    // the two pixels the colour test reads there at least.
    const int keep = std::max(radius, 2);
    int beyond = 0;
    for (int q = best_q + dir; beyond < keep; q += dir, ++beyond) {
      const int prev = q - dir;
      if (q < 0 || q >= n || !sameSurface(original[prev], original[q])) break;
    }
    if (beyond < keep) continue;
    // The moved pixels must look more like the far side's first two pixels than like the near
    // side's two beyond the edge.
    const int lo = std::min(start, best_q), hi = std::max(start, best_q);
    const int far_end = std::min(std::max(far - dir, 0), n - 1);
    const int near_a = best_q + dir, near_b = best_q + 2 * dir;  // inside: beyond >= 2
    const ColourSum moved_sum = sumColours(colour, lo, hi);
    if (!(meanDistance(moved_sum,
                       sumColours(colour, std::min(far, far_end), std::max(far, far_end))) <
          meanDistance(moved_sum,
                       sumColours(colour, std::min(near_a, near_b), std::max(near_a, near_b)))))
      continue;
    for (int p = lo; p <= hi; ++p) {
      d[p] = original[far];
      c[p] = guess_confidence;
    }
    moved += hi - lo + 1;
  }
  return moved;
}

}  // namespace

int snapDepthEdges(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& bgr, int radius,
                   float guess_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            confidence.size() == disparity.size());
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == disparity.size());
  CV_Assert(radius >= 0);
  if (radius == 0) return 0;
  const int w = disparity.cols;
  std::atomic<int> moved{0};
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    std::vector<float> original(static_cast<std::size_t>(w));
    int count = 0;
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      std::copy(d, d + w, original.begin());
      count += snapRow(d, confidence.ptr<float>(y), bgr.ptr<cv::Vec3b>(y), original.data(), w,
                       radius, guess_confidence);
    }
    moved += count;
  });
  return moved;
}

}  // namespace msstereo
