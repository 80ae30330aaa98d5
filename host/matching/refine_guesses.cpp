// Matcher v2's guesses, second opinion. fillMissingDisparity guesses a hole from the nearest
// values along 8 lines, blind to what the hole shows: a hole beside a depth edge takes whichever
// side more lines reach. Here every guess takes the weighted median of the reliable disparities
// around it, each weighted by how close its colour is to the hole's (a pixel of the same colour
// most likely lies on the same surface). Measured on the 8 xspectral-middlebury sets (README
// "Matcher v2"): guesses are 13-25 % of the matchable pixels and 36-52 % of them were wrong;
// with this step the mean bad-2 went from 28.5 to 27.9 %, the warped sets' from 11.0 to 10.9 %
// and their thin posts from 80.1 to 80.9 % within 2 px. Many guesses move both ways (teddy:
// 3494 made right, 2919 made wrong): the median is a better guess on average, not an oracle.
//
// The pixels the fill took from the far side as occluded (occludedInOtherView) are refined too:
// keeping their far-side value undid most of the gain (dev suite, Middlebury mean 27.9 -> 28.4 %),
// as many of them are not occluded at all (those truly occluded lose 1-2 points, art, laundry,
// reindeer: their nearer neighbour often has a similar colour).
//
// Only guesses change (confidence < max_confidence); reliable pixels, the only ones read, keep
// theirs, so the rows are independent and run in parallel.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// The window: every second pixel of +-kRadius in both directions (121 samples), wide enough to
// reach past a hole of a few dozen pixels to both surfaces around it, at a fixed cost. Measured
// on the dev suite: +-14 px (225 samples) gave 0.2 points less bad-2 on the Middlebury and the
// warped sets but 0.7 points fewer thin-post pixels; every fourth pixel lost thin posts too.
constexpr int kRadius = 10;
constexpr int kStep = 2;
// Colour weight exp(-(|dB| + |dG| + |dR|) / kColourScale) (8-bit levels).
constexpr float kColourScale = 20.f;
// Below this summed weight (every sample of another colour) the guess stays as it was.
constexpr float kMinTotalWeight = 1e-3f;

// The first window row (or column) at or after centre - kRadius inside the image, on the grid of
// kStep around the centre.
inline int firstOnGrid(int centre) {
  return centre - std::min(kRadius, centre / kStep * kStep);
}

// The summed weight of the samples whose bin is <= t; m a multiple of kLanes. In vector steps
// (GCC/Clang vector extensions: AVX on x86, NEON pairs on aarch64): the weighted median asks
// this about 8 times per guess.
typedef float v8f __attribute__((vector_size(32)));
typedef std::int32_t v8i __attribute__((vector_size(32)));
constexpr int kLanes = 8;

inline float weightUpTo(const float* weights, const float* bins, int m, float t) {
  v8f sum = {};
  v8f limit;
  for (int l = 0; l < kLanes; ++l) limit[l] = t;
  for (int k = 0; k < m; k += kLanes) {
    v8f wv, bv;
    std::memcpy(&wv, weights + k, sizeof wv);
    std::memcpy(&bv, bins + k, sizeof bv);
    const v8i below = bv <= limit;
    sum += reinterpret_cast<v8f>(reinterpret_cast<v8i>(wv) & below);
  }
  float total = 0.f;
  for (int l = 0; l < kLanes; ++l) total += sum[l];
  return total;
}

// A pixel's packed colour with the top byte 1: not reliable.
constexpr std::uint32_t kNotReliable = 1u << 24;

// weights[k] = exp(-(|dB| + |dG| + |dR|) / kColourScale) of samples[k] against `here`, 0 where
// the sample is not reliable; m a multiple of kLanes. exp as 2^x with a degree-4 polynomial for
// the fraction (relative error under 0.3 %): a table lookup per sample, a gather in vector code,
// took most of the stage.
inline void colourWeights(const std::uint32_t* samples, int m, std::uint32_t here, float* weights) {
  v8i hb, hg, hr;
  for (int l = 0; l < kLanes; ++l)
    hb[l] = here & 255, hg[l] = here >> 8 & 255, hr[l] = here >> 16 & 255;
  const float to_exponent = -1.f / (kColourScale * 0.69314718f);
  for (int k = 0; k < m; k += kLanes) {
    v8i v;
    std::memcpy(&v, samples + k, sizeof v);
    v8i db = (v & 255) - hb, dg = (v >> 8 & 255) - hg, dr = (v >> 16 & 255) - hr;
    db = db < 0 ? -db : db;
    dg = dg < 0 ? -dg : dg;
    dr = dr < 0 ? -dr : dr;
    const v8f x = __builtin_convertvector(db + dg + dr, v8f) * to_exponent;  // in [-56, 0]
    const v8i xi = __builtin_convertvector(x, v8i);                          // towards 0
    const v8f f = x - __builtin_convertvector(xi, v8f);                      // in (-1, 0]
    const v8f p = 1.f + f * (0.69314718f + f * (0.24022651f + f * (0.05550411f + f * 0.00961813f)));
    const v8i scale_bits = (xi + 127) << 23;
    v8f scale;
    std::memcpy(&scale, &scale_bits, sizeof scale);
    const v8i reliable = (v >> 24) == 0;
    const v8f wv = scale * p;
    const v8i masked = reinterpret_cast<const v8i&>(wv) & reliable;
    std::memcpy(weights + k, &masked, sizeof masked);
  }
}

}  // namespace

void refineGuesses(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& bgr, int max_disparity,
                   float reliable_confidence, float max_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            confidence.size() == disparity.size());
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == disparity.size());
  CV_Assert(max_disparity >= 0);
  const int w = disparity.cols, h = disparity.rows;
  const int bins = max_disparity + 2;  // and one more, the bin of pixels that are not reliable
  // Reliable pixels are only read, guesses only written: decided before any row changes. The
  // samples of a pixel share its column and row parity, so the image is split into its four
  // parity quarters (quarter (py, px) holds the pixels x = 2 i + px, y = 2 j + py), where a
  // window row is kSide consecutive values. Per pixel its colour (B, G, R in the low bytes, 1 in
  // the top byte where it is not reliable) and its disparity's bin.
  const int qw = (w + 1) / 2, qh = (h + 1) / 2;
  std::array<cv::Mat, 4> packed, bin_of;
  for (int q = 0; q < 4; ++q) {
    packed[q].create(qh, qw, CV_32SC1);
    bin_of[q].create(qh, qw, CV_16UC1);
  }
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* d = disparity.ptr<float>(y);
      const float* c = confidence.ptr<float>(y);
      const cv::Vec3b* colour = bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const int q = (y & 1) * 2 + (x & 1);
        const bool reliable = std::isfinite(d[x]) && c[x] >= reliable_confidence;
        packed[q].ptr<std::uint32_t>(y >> 1)[x >> 1] =
            colour[x][0] | colour[x][1] << 8 | colour[x][2] << 16 | (reliable ? 0u : kNotReliable);
        bin_of[q].ptr<std::uint16_t>(y >> 1)[x >> 1] = static_cast<std::uint16_t>(
            reliable ? std::min(std::max(static_cast<int>(std::lround(d[x])), 0), bins - 1) : bins);
      }
    }
  });
  constexpr int kHalf = kRadius / kStep;  // window half-width in a quarter
  constexpr int kSide = 2 * kHalf + 1;
  constexpr int kMaxSamples = (kSide * kSide + kLanes - 1) / kLanes * kLanes;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    // The window's samples: weight and bin (as float, to compare in the same lanes), padded
    // with weight 0 to whole vectors.
    alignas(32) std::uint32_t samples[kMaxSamples];
    alignas(32) float weights[kMaxSamples];
    alignas(32) float sample_bins[kMaxSamples];
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      const int j = y >> 1;
      // Quarter rows of this pixel's parity inside the image.
      const int qrows = (h - (y & 1) + 1) / 2;
      const int j0 = std::max(j - kHalf, 0), j1 = std::min(j + kHalf, qrows - 1);
      for (int x = 0; x < w; ++x) {
        // A guess on which all 8 lines agreed (confidence max_confidence) is kept: the samples
        // around it lie on those lines' surface too.
        if (!std::isfinite(d[x]) || !(c[x] < max_confidence)) continue;
        const int q = (y & 1) * 2 + (x & 1), i = x >> 1;
        const int qcols = (w - (x & 1) + 1) / 2;
        const int i0 = std::max(i - kHalf, 0), n = std::min(i + kHalf, qcols - 1) - i0 + 1;
        const std::uint32_t here = packed[q].ptr<std::uint32_t>(j)[i];
        int m = 0;
        // The range of the reliable samples' bins (the unreliable bin, `bins`, is the largest).
        int lowest = bins, highest = 0;
        for (int sj = j0; sj <= j1; ++sj, m += n) {
          std::memcpy(samples + m, packed[q].ptr<std::uint32_t>(sj) + i0,
                      static_cast<std::size_t>(n) * sizeof(std::uint32_t));
          const std::uint16_t* sb = bin_of[q].ptr<std::uint16_t>(sj) + i0;
          for (int k = 0; k < n; ++k) {
            sample_bins[m + k] = sb[k];
            lowest = std::min(lowest, static_cast<int>(sb[k]));
            highest = std::max(highest, sb[k] < bins ? static_cast<int>(sb[k]) : 0);
          }
        }
        for (int k = m; k % kLanes; ++k) samples[k] = kNotReliable, sample_bins[k] = 0.f;
        colourWeights(samples, (m + kLanes - 1) / kLanes * kLanes, here, weights);
        m = (m + kLanes - 1) / kLanes * kLanes;
        const float total = weightUpTo(weights, sample_bins, m, static_cast<float>(bins));
        if (!(total > kMinTotalWeight)) continue;
        // The weighted median: the first bin t with weight(bin <= t) >= total / 2, found by
        // halving (the weight below t grows with t).
        int lo = lowest, hi = highest;
        while (lo < hi) {
          const int mid = (lo + hi) / 2;
          if (weightUpTo(weights, sample_bins, m, static_cast<float>(mid)) >= 0.5f * total)
            hi = mid;
          else
            lo = mid + 1;
        }
        const float near = weightUpTo(weights, sample_bins, m, static_cast<float>(lo + 1)) -
                           weightUpTo(weights, sample_bins, m, static_cast<float>(lo - 2));
        d[x] = static_cast<float>(lo);
        c[x] = max_confidence * std::min(std::max(near / total, 0.f), 1.f);
      }
    }
  });
}

}  // namespace msstereo
