// Semi-global aggregation of the pre-match costs (our addition, beyond the paper): 4 or 8 scan
// lines with the usual small (P1) and large (P2) penalties for disparity changes between
// neighbours; P2 can shrink across image edges of the guide (Hirschmueller's P2 / gradient), so a
// depth step is cheap where the image has an edge and expensive inside a uniform region.
// Measured on xspectral-middlebury it roughly halves the share of wrong minima compared with
// per-pixel costs, because single binary-descriptor costs across bands are too noisy for a
// winner-takes-all (see README, "Accuracy").
//
// Speed: the recursion over d runs on GCC/Clang vector extensions of 16 x uint16 lanes, which the
// compiler lowers to AVX2 / AVX-512 on x86 and to NEON pairs on aarch64 (no intrinsics, so it
// builds for any target). The three paths that come from the row above (or below) are swept row
// by row, all columns of a row in parallel; the two horizontal paths run per row. The obvious
// loops are aggregateSemiGlobalReference (aggregate_semi_global_reference.cpp); tests hold the
// two bit-exact.
//
// Costs stay 16-bit while aggregating; the result is the mean over the paths, saturated to
// kMaxCost - 1 so that kMaxCost keeps meaning "outside the NIR image".
//
// In place (out is costs): after the vertical sweeps a row's costs are read only by that row's
// horizontal paths and its final mean, which read each cost before writing it, so the result can
// overwrite the input row by row and the pipeline keeps one 8-bit volume.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstring>

#include "matching/semi_global_penalties.hpp"

namespace msstereo {
namespace {

typedef std::uint16_t v16u __attribute__((vector_size(32)));
typedef std::uint8_t v16b __attribute__((vector_size(16)));
constexpr int kLanes = 16;

// Sentinel for the disparities beyond both ends: large, but far from overflowing when P1 is added.
constexpr std::uint16_t kFar = 0x3FFF;

inline v16u splat(std::uint16_t v) {
  return v16u{} + v;
}
inline v16u vmin(v16u a, v16u b) {
  return a < b ? a : b;
}
inline v16u load(const std::uint16_t* p) {
  v16u v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(std::uint16_t* p, v16u v) {
  std::memcpy(p, &v, sizeof v);
}
// 16 costs widened to 16 bit; the tail chunk reads only what is there (the rest becomes 0).
// A full chunk is a fixed-size copy the compiler turns into one vector load; only the tail pays
// for a variable-length copy (a memcpy call per chunk made the recursion several times slower).
inline v16u loadCosts(const std::uint8_t* c, int count) {
  v16b b{};
  if (count >= kLanes)
    std::memcpy(&b, c, sizeof b);
  else
    std::memcpy(&b, c, static_cast<std::size_t>(count));
  return __builtin_convertvector(b, v16u);
}
inline std::uint16_t hmin(v16u v) {
  std::uint16_t m = v[0];
  for (int i = 1; i < kLanes; ++i) m = std::min<std::uint16_t>(m, v[i]);
  return m;
}

// One path buffer per pixel: slot 0 and the slots after d = nd - 1 hold kFar (the sentinels the
// recursion reads at d - 1 and d + 1), slots 1..nd the path costs L(d).
struct Layout {
  int nd, padded, stride;
  explicit Layout(int n) : nd(n), padded((n + kLanes - 1) / kLanes * kLanes), stride(padded + 2) {}
};

// L(p,d) = C(p,d) + min(L(q,d), L(q,d-1) + P1, L(q,d+1) + P1, min L(q) + P2) - min L(q), with q the
// previous pixel of the path; lanes beyond nd stay kFar. Returns min L(p).
inline std::uint16_t pathStep(const Layout& l, const std::uint8_t* c, const std::uint16_t* prev,
                              std::uint16_t prev_min, std::uint16_t p1, std::uint16_t p2,
                              std::uint16_t* next) {
  const v16u vp1 = splat(p1), vjump = splat(static_cast<std::uint16_t>(prev_min + p2));
  const v16u vbase = splat(prev_min), far = splat(kFar);
  v16u m = splat(0xFFFF);
  for (int d = 0; d < l.padded; d += kLanes) {
    v16u v = vmin(load(prev + 1 + d), vmin(load(prev + d) + vp1, load(prev + 2 + d) + vp1));
    v = vmin(v, vjump);
    v16u out = loadCosts(c + d, l.nd - d) + v - vbase;
    if (d + kLanes > l.nd) {
      v16u lane;
      for (int i = 0; i < kLanes; ++i) lane[i] = static_cast<std::uint16_t>(d + i);
      out = lane < splat(static_cast<std::uint16_t>(l.nd)) ? out : far;
    }
    store(next + 1 + d, out);
    m = vmin(m, out);
  }
  return hmin(m);
}

inline std::uint16_t pathStart(const Layout& l, const std::uint8_t* c, std::uint16_t* next) {
  std::uint16_t m = 0xFFFF;
  for (int d = 0; d < l.padded; ++d) {
    next[1 + d] = d < l.nd ? c[d] : kFar;
    if (d < l.nd) m = std::min<std::uint16_t>(m, c[d]);
  }
  return m;
}

inline void addInto(std::uint16_t* s, const std::uint16_t* path, int nd, bool first) {
  int d = 0;
  for (; d + kLanes <= nd; d += kLanes)
    store(s + d, first ? load(path + 1 + d) : load(s + d) + load(path + 1 + d));
  for (; d < nd; ++d) s[d] = static_cast<std::uint16_t>(first ? path[1 + d] : s[d] + path[1 + d]);
}

// The sweep of the paths coming from the previous row (dy = +1: top to bottom, -1: bottom to
// top); dxs are the x steps of those paths (0 = vertical, +-1 = diagonals).
void verticalSweep(const CostVolume& costs, const SemiGlobalPenalties& pen, int dy,
                   const std::vector<int>& dxs, bool first_write, std::uint16_t* sum) {
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  const Layout l(nd);
  const int np = static_cast<int>(dxs.size());
  const std::size_t row = static_cast<std::size_t>(w) * l.stride;
  std::vector<std::uint16_t> prev(row * np, kFar), next(row * np, kFar);
  std::vector<std::uint16_t> prev_min(static_cast<std::size_t>(w) * np), next_min(prev_min);
  for (int i = 0; i < h; ++i) {
    const int y = dy > 0 ? i : h - 1 - i;
    cv::parallel_for_(cv::Range(0, w), [&](const cv::Range& cols) {
      for (int x = cols.start; x < cols.end; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        std::uint16_t* s = sum + (static_cast<std::size_t>(y) * w + x) * nd;
        for (int k = 0; k < np; ++k) {
          const int qx = x - dxs[k];
          std::uint16_t* out = next.data() + k * row + static_cast<std::size_t>(x) * l.stride;
          std::uint16_t& m = next_min[static_cast<std::size_t>(k) * w + x];
          if (i == 0 || qx < 0 || qx >= w) {
            m = pathStart(l, c, out);
          } else {
            const std::uint16_t* q =
                prev.data() + k * row + static_cast<std::size_t>(qx) * l.stride;
            m = pathStep(l, c, q, prev_min[static_cast<std::size_t>(k) * w + qx], pen.p1,
                         pen.p2At(x, y, qx, y - dy), out);
          }
          addInto(s, out, nd, first_write && k == 0);
        }
      }
    });
    prev.swap(next);
    prev_min.swap(next_min);
  }
}

}  // namespace

void aggregateSemiGlobal(const CostVolume& costs, const SemiGlobalParams& params,
                         const cv::Mat& guide, CostVolume& out, LargeBuffer<std::uint16_t>& sum) {
  const SemiGlobalPenalties pen(params, guide, costs.width, costs.height);
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  const std::size_t n = costs.cost.size();
  sum.resize(n);
  // The first path of the first sweep writes the sums, the others add (no clearing pass).
  const std::vector<int> dxs = params.paths == 8 ? std::vector<int>{0, 1, -1} : std::vector<int>{0};
  verticalSweep(costs, pen, +1, dxs, true, sum.data());
  verticalSweep(costs, pen, -1, dxs, false, sum.data());

  out.width = w;
  out.height = h;
  out.disparities = nd;
  out.cost.resize(n);
  const int shift = params.paths == 8 ? 3 : 2;
  // Horizontal paths per row, then the mean of the paths into 8 bits.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    const Layout l(nd);
    std::vector<std::uint16_t> a(l.stride, kFar), b(l.stride, kFar);
    for (int y = rows.start; y < rows.end; ++y) {
      std::uint16_t* s = sum.data() + static_cast<std::size_t>(y) * w * nd;
      for (int dir = 0; dir < 2; ++dir) {
        std::uint16_t prev_min = 0;
        for (int i = 0; i < w; ++i) {
          const int x = dir == 0 ? i : w - 1 - i, qx = dir == 0 ? x - 1 : x + 1;
          const std::uint8_t* c = costs.at(x, y);
          prev_min =
              i == 0 ? pathStart(l, c, b.data())
                     : pathStep(l, c, a.data(), prev_min, pen.p1, pen.p2At(x, y, qx, y), b.data());
          addInto(s + static_cast<std::size_t>(x) * nd, b.data(), nd, false);
          a.swap(b);
        }
      }
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* c = costs.at(x, y);
        const std::uint16_t* sp = s + static_cast<std::size_t>(x) * nd;
        std::uint8_t* o = out.at(x, y);
        for (int d = 0; d < nd; ++d) {
          const int mean = sp[d] >> shift;
          o[d] = c[d] >= CostVolume::kMaxCost
                     ? static_cast<std::uint8_t>(CostVolume::kMaxCost)
                     : static_cast<std::uint8_t>(std::min(mean, CostVolume::kMaxCost - 1));
        }
      }
    }
  });
}

void aggregateSemiGlobal(const CostVolume& costs, int p1, int p2, CostVolume& out,
                         LargeBuffer<std::uint16_t>& scratch) {
  SemiGlobalParams params;
  params.p1 = p1;
  params.p2 = p2;
  params.paths = 4;
  params.p2_edge = 0;
  aggregateSemiGlobal(costs, params, cv::Mat(), out, scratch);
}

}  // namespace msstereo
