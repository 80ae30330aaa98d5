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
#include <type_traits>

#include "matching/round_half_away.hpp"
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

// 16 lanes (GCC/Clang vector extensions: AVX-512 or two AVX2 registers on x86, four NEON
// registers on aarch64): the 121 samples of a window are 8 vector steps.
typedef float vf __attribute__((vector_size(64)));
typedef std::int32_t vi __attribute__((vector_size(64)));
constexpr int kLanes = 16;

inline vf splat(float v) {
  return vf{} + v;
}
inline float sumLanes(vf v) {
  float total = 0.f;
  for (int l = 0; l < kLanes; ++l) total += v[l];
  return total;
}
inline vf bitsAsFloat(vi v) {
  vf f;
  std::memcpy(&f, &v, sizeof f);
  return f;
}
inline vi floatAsBits(vf v) {
  vi i;
  std::memcpy(&i, &v, sizeof i);
  return i;
}

// The summed weight of the samples whose bin lies in [low, high]; m a multiple of kLanes. The
// weighted median asks this about 6 times per guess.
inline float weightBetween(const float* weights, const float* bins, int m, float low, float high) {
  vf sum = {};
  const vf lo = splat(low), hi = splat(high);
  for (int k = 0; k < m; k += kLanes) {
    vf wv, bv;
    std::memcpy(&wv, weights + k, sizeof wv);
    std::memcpy(&bv, bins + k, sizeof bv);
    sum += bitsAsFloat(floatAsBits(wv) & ((bv >= lo) & (bv <= hi)));
  }
  return sumLanes(sum);
}

// A pixel's packed colour with the top byte 1: not reliable.
constexpr std::uint32_t kNotReliable = 1u << 24;

struct WindowWeights {
  float total;            // of all samples
  float lowest, highest;  // bins of the reliable samples (lowest > highest: none)
};

// weights[k] = exp(-(|dB| + |dG| + |dR|) / kColourScale) of samples[k] against `here`, 0 where
// the sample is not reliable; m a multiple of kLanes. exp as 2^x with a degree-4 polynomial for
// the fraction (relative error under 0.3 %): a table lookup per sample, a gather in vector code,
// took most of the stage.
inline WindowWeights colourWeights(const std::uint32_t* samples, const float* bins, int m,
                                   std::uint32_t here, float* weights) {
  const vi hb = vi{} + static_cast<std::int32_t>(here & 255),
           hg = vi{} + static_cast<std::int32_t>(here >> 8 & 255),
           hr = vi{} + static_cast<std::int32_t>(here >> 16 & 255);
  const float to_exponent = -1.f / (kColourScale * 0.69314718f);
  vf total = {}, lowest = splat(1e9f), highest = splat(-1.f);
  for (int k = 0; k < m; k += kLanes) {
    vi v;
    std::memcpy(&v, samples + k, sizeof v);
    vf bv;
    std::memcpy(&bv, bins + k, sizeof bv);
    vi db = (v & 255) - hb, dg = (v >> 8 & 255) - hg, dr = (v >> 16 & 255) - hr;
    db = db < 0 ? -db : db;
    dg = dg < 0 ? -dg : dg;
    dr = dr < 0 ? -dr : dr;
    const vf x = __builtin_convertvector(db + dg + dr, vf) * to_exponent;  // in [-56, 0]
    const vi xi = __builtin_convertvector(x, vi);                          // towards 0
    const vf f = x - __builtin_convertvector(xi, vf);                      // in (-1, 0]
    const vf p = 1.f + f * (0.69314718f + f * (0.24022651f + f * (0.05550411f + f * 0.00961813f)));
    const vi reliable = (v >> 24) == 0;
    const vf wv = bitsAsFloat(floatAsBits(bitsAsFloat((xi + 127) << 23) * p) & reliable);
    std::memcpy(weights + k, &wv, sizeof wv);
    total += wv;
    lowest = reliable ? (bv < lowest ? bv : lowest) : lowest;
    highest = reliable ? (bv > highest ? bv : highest) : highest;
  }
  WindowWeights r{sumLanes(total), lowest[0], highest[0]};
  for (int l = 1; l < kLanes; ++l)
    r.lowest = std::min(r.lowest, lowest[l]), r.highest = std::max(r.highest, highest[l]);
  return r;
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
    bin_of[q].create(qh, qw, CV_32FC1);  // float, to compare with the weights in the same lanes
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
        bin_of[q].ptr<float>(y >> 1)[x >> 1] = static_cast<float>(
            reliable ? std::min(std::max(roundHalfAway(d[x]), 0), bins - 1) : bins);
      }
    }
  });
  constexpr int kHalf = kRadius / kStep;  // window half-width in a quarter
  constexpr int kSide = 2 * kHalf + 1;
  constexpr int kMaxSamples = (kSide * kSide + kLanes - 1) / kLanes * kLanes;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    // The window's samples: colour, bin and weight, padded with unreliable samples (weight 0)
    // to whole vectors.
    alignas(64) std::uint32_t samples[kMaxSamples];
    alignas(64) float sample_bins[kMaxSamples];
    alignas(64) float weights[kMaxSamples];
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
        int m = 0;
        // The window's rows of `count` values each. Away from the side borders count is kSide,
        // passed as a compile-time constant so that the copies have a fixed size the compiler
        // inlines (a memcpy call per row and array took about a third of the stage).
        auto copyRows = [&](auto count) {
          for (int sj = j0; sj <= j1; ++sj, m += count) {
            std::memcpy(samples + m, packed[q].ptr<std::uint32_t>(sj) + i0,
                        static_cast<std::size_t>(count) * sizeof(std::uint32_t));
            std::memcpy(sample_bins + m, bin_of[q].ptr<float>(sj) + i0,
                        static_cast<std::size_t>(count) * sizeof(float));
          }
        };
        if (n == kSide)
          copyRows(std::integral_constant<int, kSide>{});
        else
          copyRows(n);
        for (; m % kLanes; ++m) samples[m] = kNotReliable, sample_bins[m] = 0.f;
        const WindowWeights ww =
            colourWeights(samples, sample_bins, m, packed[q].ptr<std::uint32_t>(j)[i], weights);
        // (A total above the minimum means a reliable sample, so lowest <= highest below.)
        if (!(ww.total > kMinTotalWeight)) continue;
        // The weighted median: the first bin t with weight(bin <= t) >= total / 2, found by
        // halving between the lowest and highest reliable bin (the weight below t grows with t).
        int lo = static_cast<int>(ww.lowest), hi = static_cast<int>(ww.highest);
        while (lo < hi) {
          const int mid = (lo + hi) / 2;
          if (weightBetween(weights, sample_bins, m, 0.f, static_cast<float>(mid)) >=
              0.5f * ww.total)
            hi = mid;
          else
            lo = mid + 1;
        }
        const float near = weightBetween(weights, sample_bins, m, static_cast<float>(lo - 1),
                                         static_cast<float>(lo + 1));
        d[x] = static_cast<float>(lo);
        c[x] = max_confidence * std::min(std::max(near / ww.total, 0.f), 1.f);
      }
    }
  });
}

}  // namespace msstereo
