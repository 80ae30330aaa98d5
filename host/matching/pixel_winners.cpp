// Winner-takes-all of the aggregated costs in both views, and the left-right check between them
// (matcher v2). The other view's costs are the same volume read along the diagonal d -> x + d, so
// the check costs one extra pass over the volume and no second volume (131 MB at 1280x1024x100).
//
// Vectorised (GCC/Clang vector extensions: AVX2/AVX-512 on x86, NEON on aarch64) on one key per
// cost, (cost << shift) | d: the least key is the least cost and, among equal costs, the least d,
// which is the tie rule of both views ("first of equal costs in d wins"), so a plain minimum
// replaces the compare-and-branch, and the other view's minimum is the same in any order the
// reference pixels are visited. Bit-exact with pixelWinnersReference (tests/
// test_pixel_stages_speed.cpp).
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstring>
#include <vector>

#include "matching/byte_lanes.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kLanes = 32;
typedef std::uint8_t v32b __attribute__((vector_size(kLanes)));
typedef std::uint16_t v32u __attribute__((vector_size(kLanes * 2)));
typedef std::uint32_t v32w __attribute__((vector_size(kLanes * 4)));

// 16-bit keys while d fits in 8 bits (nd <= 256, the usual case), 32-bit keys beyond.
struct Key16 {
  using Scalar = std::uint16_t;
  using Vec = v32u;
  static constexpr int kShift = 8;
};
struct Key32 {
  using Scalar = std::uint32_t;
  using Vec = v32w;
  static constexpr int kShift = 16;
};

template <class V>
inline V vmin(V a, V b) {
  return a < b ? a : b;
}
// The smallest lane, by halving.
template <class V>
inline auto hmin(V v) {
  v = vmin(v,
           __builtin_shufflevector(v, v, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,
                                   31, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  v = vmin(
      v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7, 24, 25,
                                 26, 27, 28, 29, 30, 31, 16, 17, 18, 19, 20, 21, 22, 23));
  v = vmin(
      v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11, 20, 21,
                                 22, 23, 16, 17, 18, 19, 28, 29, 30, 31, 24, 25, 26, 27));
  v = vmin(
      v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13, 18, 19,
                                 16, 17, 22, 23, 20, 21, 26, 27, 24, 25, 30, 31, 28, 29));
  v = vmin(
      v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14, 17, 16,
                                 19, 18, 21, 20, 23, 22, 25, 24, 27, 26, 29, 28, 31, 30));
  return v[0];
}
template <class V>
inline V loadVec(const void* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
inline void storeVec(void* p, V v) {
  std::memcpy(p, &v, sizeof v);
}
// kLanes costs from c, widened. The bytes past a pixel's nd are the next pixel's costs (the
// caller masks their lanes); only near the end of the volume is the copy shortened (out of line,
// so that the usual path is one vector load).
template <class V>
[[gnu::noinline]] V loadLastCosts(const std::uint8_t* c, const std::uint8_t* end) {
  v32b b{};
  std::memcpy(&b, c, static_cast<std::size_t>(end - c));
  return __builtin_convertvector(b, V);
}
template <class V>
inline V loadCosts(const std::uint8_t* c, const std::uint8_t* end) {
  if (c + kLanes > end) return loadLastCosts<V>(c, end);
  return __builtin_convertvector(loadVec<v32b>(c), V);
}

// Output rows `rows` of `out`, each from image row r * row_step.
template <class K>
void winnersRows(const CostVolume& costs, bool rgb_is_left, const cv::Range& rows, int row_step,
                 PixelWinners& out) {
  using Scalar = typename K::Scalar;
  using Vec = typename K::Vec;
  const int w = costs.width, nd = costs.disparities;
  const int chunks = (nd + kLanes - 1) / kLanes, tail = (chunks - 1) * kLanes;
  const std::uint8_t* end = costs.cost.data() + costs.cost.size();
  const Scalar none = static_cast<Scalar>(~Scalar(0)), d_mask = (Scalar(1) << K::kShift) - 1;
  Vec lane{}, tail_none{};
  for (int i = 0; i < kLanes; ++i) {
    lane[i] = static_cast<Scalar>(i);
    tail_none[i] = tail + i >= nd ? none : 0;
  }
  const Vec all_none = Vec{} + none, max_cost = Vec{} + Scalar(CostVolume::kMaxCost);
  // The other view's least key per pixel xo, stored at xo (RGB right: xo = x + d) or at
  // w - 1 - xo (RGB left: xo = x - d), so that a reference pixel's keys for d, d + 1, ... land on
  // consecutive slots either way. The slots from w on catch the lanes whose xo is outside the
  // image (never read).
  std::vector<Scalar> other(static_cast<std::size_t>(w) + chunks * kLanes), best_keys(w);
  for (int r = rows.start; r < rows.end; ++r) {
    const int y = r * row_step;
    short* dref = out.disparity.ptr<short>(r);
    float* mref = out.margin.ptr<float>(r);
    std::fill(other.begin(), other.end(), none);
    // Two passes over the row, each short enough that the out-of-order core overlaps several
    // pixels' minimum chains. First the winner's key of both views.
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* c = costs.at(x, y);
      Scalar* o = other.data() + (rgb_is_left ? w - 1 - x : x);
      Vec m = all_none;
      for (int j = 0; j < chunks; ++j) {
        const int d0 = j * kLanes;
        Vec key = (loadCosts<Vec>(c + d0, end) << K::kShift) | (lane + Scalar(d0));
        if (d0 == tail) key |= tail_none;
        m = vmin(m, key);
        storeVec(o + d0, vmin(loadVec<Vec>(o + d0), key));
      }
      best_keys[x] = hmin(m);
    }
    for (int x = 0; x < w; ++x) {
      const int best_cost = best_keys[x] >> K::kShift;
      if (best_cost >= CostVolume::kMaxCost) {
        dref[x] = -1;
        mref[x] = 0.f;
        continue;
      }
      // The second candidate must be a different match, not the winner's own slope: the least
      // cost outside best-1 .. best+1 (those lanes and the ones past nd read as kMaxCost).
      const std::uint8_t* c = costs.at(x, y);
      const int best = best_keys[x] & d_mask;
      const Scalar below = static_cast<Scalar>(best - 1);
      Vec s = max_cost;
      for (int j = 0; j < chunks; ++j) {
        const int d0 = j * kLanes;
        const Vec d = lane + Scalar(d0);
        Vec cw = loadCosts<Vec>(c + d0, end);
        cw = (Vec(d - below) <= 2) ? max_cost : cw;
        if (d0 == tail) cw |= tail_none & max_cost;
        s = vmin(s, cw);
      }
      const int second = hmin(s);
      dref[x] = static_cast<short>(best);
      mref[x] = static_cast<float>(second - best_cost) / static_cast<float>(std::max(second, 1));
    }
    short* doth = out.other_disparity.ptr<short>(r);
    for (int xo = 0; xo < w; ++xo) {
      const Scalar k = other[rgb_is_left ? w - 1 - xo : xo];
      doth[xo] =
          (k >> K::kShift) >= CostVolume::kMaxCost ? short(-1) : static_cast<short>(k & d_mask);
    }
  }
}

// The costs of a pixel in kChunks byte steps, the lanes at or past nd read as kMaxCost (`past`:
// 0xFF there). The bytes past nd are the next pixel's; only near the end of the volume is the copy
// shortened (out of line, so that the usual path is plain loads).
template <int kChunks>
[[gnu::noinline]] void loadLastByteCosts(const std::uint8_t* c, const std::uint8_t* end,
                                         byte_lanes::vbytes* v) {
  std::uint8_t bytes[kChunks * byte_lanes::kLanes] = {};
  std::memcpy(bytes, c, static_cast<std::size_t>(end - c));
  for (int i = 0; i < kChunks; ++i) v[i] = byte_lanes::loadBytes(bytes + i * byte_lanes::kLanes);
}

// winnersRows for nd <= 192 with the costs in bytes, 64 lanes a step, and everything of a pixel
// from one load of its costs: half the vector operations of the 16-bit keys. The other view's
// least cost per slot (as in winnersRows) and its d in two byte arrays; its ties go to the least d
// as the keys' do: visited in increasing x, one slot sees d decrease (RGB right), so an equal
// cost replaces, or increase (RGB left), so it does not. (nd <= 192: the excluded lanes
// best - 1 .. best + 1 of the second candidate, found by a wrapping byte subtraction, stay apart
// from lane 255.)
template <int kChunks>
void winnersRowsBytes(const CostVolume& costs, bool rgb_is_left, const cv::Range& rows,
                      int row_step, PixelWinners& out) {
  using byte_lanes::vbytes;
  constexpr int kL = byte_lanes::kLanes;
  const int w = costs.width, nd = costs.disparities;
  const std::uint8_t* end = costs.cost.data() + costs.cost.size();
  const vbytes max_cost = vbytes{} + static_cast<std::uint8_t>(CostVolume::kMaxCost);
  vbytes lane[kChunks], past[kChunks];
  for (int i = 0; i < kChunks; ++i)
    for (int l = 0; l < kL; ++l) {
      lane[i][l] = static_cast<std::uint8_t>(i * kL + l);
      past[i][l] = i * kL + l >= nd ? 0xFF : 0;
    }
  const std::size_t slots = static_cast<std::size_t>(w) + kChunks * kL;
  std::vector<std::uint8_t> other_cost(slots), other_d(slots);
  for (int r = rows.start; r < rows.end; ++r) {
    const int y = r * row_step;
    short* dref = out.disparity.ptr<short>(r);
    float* mref = out.margin.ptr<float>(r);
    std::fill(other_cost.begin(), other_cost.end(), std::uint8_t{CostVolume::kMaxCost});
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* c = costs.at(x, y);
      vbytes v[kChunks];
      if (c + kChunks * kL > end)
        loadLastByteCosts<kChunks>(c, end, v);
      else
        for (int i = 0; i < kChunks; ++i) v[i] = byte_lanes::loadBytes(c + i * kL);
      vbytes m = v[0] |= past[0];
      for (int i = 1; i < kChunks; ++i) m = byte_lanes::vmin(m, v[i] |= past[i]);
      const int best_cost = byte_lanes::hmin(m);
      const std::size_t slot = rgb_is_left ? w - 1 - x : x;
      for (int i = 0; i < kChunks; ++i) {
        std::uint8_t* oc = other_cost.data() + slot + i * kL;
        std::uint8_t* od = other_d.data() + slot + i * kL;
        const vbytes cost = byte_lanes::loadBytes(oc);
        const vbytes take = rgb_is_left ? v[i] < cost : v[i] <= cost;
        byte_lanes::storeBytes(oc, take ? v[i] : cost);
        byte_lanes::storeBytes(od, take ? lane[i] : byte_lanes::loadBytes(od));
      }
      if (best_cost >= CostVolume::kMaxCost) {
        dref[x] = -1;
        mref[x] = 0.f;
        continue;
      }
      const vbytes at_best = vbytes{} + static_cast<std::uint8_t>(best_cost);
      int best = 0;
      for (int i = 0; i < kChunks; ++i) {
        const std::uint64_t bits = byte_lanes::laneBits(v[i] == at_best);
        if (bits) {
          best = i * kL + __builtin_ctzll(bits);
          break;
        }
      }
      // The second candidate, as in winnersRows: the least cost outside best-1 .. best+1.
      const vbytes below = vbytes{} + static_cast<std::uint8_t>(best - 1);
      vbytes second_v = max_cost;
      for (int i = 0; i < kChunks; ++i)
        second_v = byte_lanes::vmin(second_v, vbytes(lane[i] - below) <= 2 ? max_cost : v[i]);
      const int second = byte_lanes::hmin(second_v);
      dref[x] = static_cast<short>(best);
      mref[x] = static_cast<float>(second - best_cost) / static_cast<float>(std::max(second, 1));
    }
    short* doth = out.other_disparity.ptr<short>(r);
    for (int xo = 0; xo < w; ++xo) {
      const std::size_t slot = rgb_is_left ? w - 1 - xo : xo;
      doth[xo] = other_cost[slot] >= CostVolume::kMaxCost ? short(-1) : short(other_d[slot]);
    }
  }
}

// The other view's winner at the pixel that x's winner matches; `found` false where x has no
// winner or the match is outside the image. Without branches (the read is clamped into the row):
// on real images the cases mix at random along a row.
inline int otherAtMatch(const short* d, const short* o, int x, int w, bool rgb_is_left,
                        bool& found) {
  const int dx = d[x], xo = rgb_is_left ? x - dx : x + dx;
  const int read = std::min(std::max(xo, 0), w - 1);
  found = dx >= 0 && xo == read;
  return o[read];
}
inline std::uint8_t consistentAt(const short* d, const short* o, int x, int w, bool rgb_is_left,
                                 int tolerance) {
  bool found;
  const int v = otherAtMatch(d, o, x, w, rgb_is_left, found);
  return found && v >= 0 && std::abs(v - d[x]) <= tolerance ? 255 : 0;
}
inline std::uint8_t occludedAt(const short* d, const short* o, int x, int w, bool rgb_is_left,
                               int tolerance) {
  bool found;
  const int v = otherAtMatch(d, o, x, w, rgb_is_left, found);
  return found && v > d[x] + tolerance ? 255 : 0;
}

}  // namespace

PixelWinners pixelWinnersOfRows(const CostVolume& costs, bool rgb_is_left, int row_step) {
  CV_Assert(row_step >= 1);
  const int w = costs.width, h = (costs.height + row_step - 1) / row_step, nd = costs.disparities;
  PixelWinners out;
  out.disparity.create(h, w, CV_16SC1);
  out.margin.create(h, w, CV_32FC1);
  out.other_disparity.create(h, w, CV_16SC1);
  const int chunks = (nd + byte_lanes::kLanes - 1) / byte_lanes::kLanes;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    if (nd <= 192) {
      if (chunks == 1)
        winnersRowsBytes<1>(costs, rgb_is_left, rows, row_step, out);
      else if (chunks == 2)
        winnersRowsBytes<2>(costs, rgb_is_left, rows, row_step, out);
      else
        winnersRowsBytes<3>(costs, rgb_is_left, rows, row_step, out);
    } else if (nd <= 256) {
      winnersRows<Key16>(costs, rgb_is_left, rows, row_step, out);
    } else {
      winnersRows<Key32>(costs, rgb_is_left, rows, row_step, out);
    }
  });
  return out;
}

PixelWinners pixelWinners(const CostVolume& costs, bool rgb_is_left) {
  return pixelWinnersOfRows(costs, rgb_is_left, 1);
}

cv::Mat leftRightConsistent(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out(h, w, CV_8UC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const short* d = winners.disparity.ptr<short>(y);
      const short* o = winners.other_disparity.ptr<short>(y);
      std::uint8_t* m = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) m[x] = consistentAt(d, o, x, w, rgb_is_left, tolerance);
    }
  });
  return out;
}

cv::Mat occludedInOtherView(const PixelWinners& winners, bool rgb_is_left, int tolerance) {
  const int w = winners.disparity.cols, h = winners.disparity.rows;
  cv::Mat out(h, w, CV_8UC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const short* d = winners.disparity.ptr<short>(y);
      const short* o = winners.other_disparity.ptr<short>(y);
      std::uint8_t* m = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) m[x] = occludedAt(d, o, x, w, rgb_is_left, tolerance);
    }
  });
  return out;
}

}  // namespace msstereo
