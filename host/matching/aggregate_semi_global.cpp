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
// Memory: the 16-bit sums of all paths over the whole volume (265 MB at 1280x1024 x 101) are
// never held. The down paths run once to save their state at the first row of each band of rows;
// then, band by band from the bottom, they run again from that checkpoint into the band's sums,
// the up paths and the horizontal paths add to them, and the band is finished. That costs one
// more run of the down paths (3 of 8 paths) for about 30 MB of scratch. The sums are modulo 2^16
// in any order, so the result is the same bit for bit.
//
// Costs stay 16-bit while aggregating; the result is the mean over the paths, saturated to
// kMaxCost - 1 so that kMaxCost keeps meaning "outside the NIR image".
//
// In place (out is costs): once a band's up paths have run, its costs are read only by its own
// rows' horizontal paths and final means, which read each cost before writing it, and the bands
// above read none of its rows; so the result can overwrite the input and the pipeline keeps one
// 8-bit volume.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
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

// What a path step does with the pixel's sums: nothing, write them (the first path), add to them.
enum class Sum { kNone, kWrite, kAdd };

// L(p,d) = C(p,d) + min(L(q,d), L(q,d-1) + P1, L(q,d+1) + P1, min L(q) + P2) - min L(q), with q the
// previous pixel of the path; lanes beyond nd stay kFar. L(p) also goes into the pixel's sums
// (`sum`, nd of them) while it is in registers. Returns min L(p).
template <Sum mode>
inline std::uint16_t pathStep(const Layout& l, const std::uint8_t* c, const std::uint16_t* prev,
                              std::uint16_t prev_min, std::uint16_t p1, std::uint16_t p2,
                              std::uint16_t* next, std::uint16_t* sum) {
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
    if constexpr (mode != Sum::kNone) {
      if (d + kLanes <= l.nd) {
        store(sum + d, mode == Sum::kWrite ? out : load(sum + d) + out);
      } else {
        for (int i = 0; d + i < l.nd; ++i)
          sum[d + i] =
              static_cast<std::uint16_t>(mode == Sum::kWrite ? out[i] : sum[d + i] + out[i]);
      }
    }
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

// The paths coming from the previous row (dy = +1: top to bottom, -1: bottom to top), advanced
// one row at a time; dxs are their x steps (0 = vertical, +-1 = diagonals). The state between
// rows (the last row's path costs and minima) can be saved and restored, so a sweep can be
// re-run from a checkpoint.
class VerticalPaths {
 public:
  VerticalPaths(const CostVolume& costs, const SemiGlobalPenalties& pen, int dy,
                const std::vector<int>& dxs)
      : costs_(costs),
        pen_(pen),
        dy_(dy),
        dxs_(dxs),
        l_(costs.disparities),
        row_(static_cast<std::size_t>(costs.width) * l_.stride),
        prev_(row_ * dxs.size() + costs.width * dxs.size(), kFar),
        next_(prev_) {}

  /// u16 elements of a saved state.
  std::size_t stateSize() const { return prev_.size(); }
  void save(std::uint16_t* state) const { std::copy(prev_.begin(), prev_.end(), state); }
  void restore(const std::uint16_t* state) {
    std::copy(state, state + prev_.size(), prev_.begin());
  }

  /// Row y's path costs; `start`: y is the first row of the sweep. Added into `sum` (row y's w * nd
  /// sums) unless it is null; with first_write the first path writes the sums instead.
  void advance(int y, bool start, std::uint16_t* sum, bool first_write) {
    const int w = costs_.width, nd = costs_.disparities;
    const int np = static_cast<int>(dxs_.size());
    const std::size_t mins = row_ * np;  // the minima follow the path costs of all paths
    cv::parallel_for_(cv::Range(0, w), [&](const cv::Range& cols) {
      for (int x = cols.start; x < cols.end; ++x) {
        const std::uint8_t* c = costs_.at(x, y);
        for (int k = 0; k < np; ++k) {
          const int qx = x - dxs_[k];
          std::uint16_t* out = next_.data() + k * row_ + static_cast<std::size_t>(x) * l_.stride;
          std::uint16_t& m = next_[mins + static_cast<std::size_t>(k) * w + x];
          std::uint16_t* s = sum ? sum + static_cast<std::size_t>(x) * nd : nullptr;
          const bool write = first_write && k == 0;
          if (start || qx < 0 || qx >= w) {
            m = pathStart(l_, c, out);
            if (s) addInto(s, out, nd, write);
            continue;
          }
          const std::uint16_t* q =
              prev_.data() + k * row_ + static_cast<std::size_t>(qx) * l_.stride;
          const std::uint16_t q_min = prev_[mins + static_cast<std::size_t>(k) * w + qx];
          const std::uint16_t p2 = pen_.p2At(x, y, qx, y - dy_);
          if (!s)
            m = pathStep<Sum::kNone>(l_, c, q, q_min, pen_.p1, p2, out, s);
          else if (write)
            m = pathStep<Sum::kWrite>(l_, c, q, q_min, pen_.p1, p2, out, s);
          else
            m = pathStep<Sum::kAdd>(l_, c, q, q_min, pen_.p1, p2, out, s);
        }
      }
    });
    prev_.swap(next_);
  }

 private:
  const CostVolume& costs_;
  const SemiGlobalPenalties& pen_;
  const int dy_;
  const std::vector<int>& dxs_;
  const Layout l_;
  const std::size_t row_;
  std::vector<std::uint16_t> prev_, next_;  // path costs, then the minima per path and column
};

// The horizontal paths of rows [first, end), added into their sums (`sums`: row first's), then
// the mean of the paths into 8 bits. Reads the costs of those rows only, each before writing it,
// so `out` may be `costs`.
void finishRows(const CostVolume& costs, const SemiGlobalPenalties& pen, int first, int end,
                int shift, std::uint16_t* sums, CostVolume& out) {
  const int w = costs.width, nd = costs.disparities;
  cv::parallel_for_(cv::Range(first, end), [&](const cv::Range& rows) {
    const Layout l(nd);
    std::vector<std::uint16_t> a(l.stride, kFar), b(l.stride, kFar);
    for (int y = rows.start; y < rows.end; ++y) {
      std::uint16_t* s = sums + static_cast<std::size_t>(y - first) * w * nd;
      for (int dir = 0; dir < 2; ++dir) {
        std::uint16_t prev_min = 0;
        for (int i = 0; i < w; ++i) {
          const int x = dir == 0 ? i : w - 1 - i, qx = dir == 0 ? x - 1 : x + 1;
          const std::uint8_t* c = costs.at(x, y);
          std::uint16_t* sx = s + static_cast<std::size_t>(x) * nd;
          if (i == 0) {
            prev_min = pathStart(l, c, b.data());
            addInto(sx, b.data(), nd, false);
          } else {
            prev_min = pathStep<Sum::kAdd>(l, c, a.data(), prev_min, pen.p1, pen.p2At(x, y, qx, y),
                                           b.data(), sx);
          }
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

// Bands of `band` rows, finished from the bottom up: a band's sums are its down paths (re-run
// from the checkpoint saved at its first row), its up paths (carried on from the band below) and
// its horizontal paths. The band height balances the checkpoints against the band's sums
// (sqrt(h * state / row sums)); at 1280x1024 x 101 both take ~15 MB, against 265 MB for the
// sums of the whole volume, for one more run of the down paths.
struct BandPlan {
  std::size_t state, row_sums;  // u16 elements of a checkpoint, of one row's sums
  int band, bands;
  BandPlan(int w, int h, int nd, int paths)
      : state(static_cast<std::size_t>(paths == 8 ? 3 : 1) * w * (Layout(nd).stride + 1)),
        row_sums(static_cast<std::size_t>(w) * nd),
        band(std::clamp(
            static_cast<int>(std::ceil(std::sqrt(double(h) * double(state) / double(row_sums)))), 1,
            std::max(h, 1))),
        bands((h + band - 1) / band) {}
  std::size_t elements() const { return state * (bands - 1) + row_sums * band; }
};

}  // namespace

std::size_t semiGlobalScratchSize(int width, int height, int disparities, int paths) {
  if (width <= 0 || height <= 0 || disparities <= 0) return 0;
  return BandPlan(width, height, disparities, paths).elements();
}

void aggregateSemiGlobal(const CostVolume& costs, const SemiGlobalParams& params,
                         const cv::Mat& guide, CostVolume& out,
                         LargeBuffer<std::uint16_t>& scratch) {
  const SemiGlobalPenalties pen(params, guide, costs.width, costs.height);
  const int w = costs.width, h = costs.height, nd = costs.disparities;
  out.width = w;
  out.height = h;
  out.disparities = nd;
  out.cost.resize(costs.cost.size());
  if (w == 0 || h == 0 || nd == 0) return;
  const int shift = params.paths == 8 ? 3 : 2;
  const std::vector<int> dxs = params.paths == 8 ? std::vector<int>{0, 1, -1} : std::vector<int>{0};
  VerticalPaths down(costs, pen, +1, dxs), up(costs, pen, -1, dxs);

  const BandPlan plan(w, h, nd, params.paths);
  const std::size_t state = plan.state, row_sums = plan.row_sums;
  const int band = plan.band, bands = plan.bands;
  CV_Assert(state == down.stateSize());
  scratch.resize(plan.elements());
  std::uint16_t* const checkpoints = scratch.data();  // band j >= 1 at j - 1
  std::uint16_t* const sums = checkpoints + state * (bands - 1);
  const int last = (bands - 1) * band;  // its sums come from the first run
  for (int y = 0; y < h; ++y) {
    if (y > 0 && y % band == 0) down.save(checkpoints + state * (y / band - 1));
    down.advance(y, y == 0, y >= last ? sums + (y - last) * row_sums : nullptr, true);
  }
  for (int j = bands - 1; j >= 0; --j) {
    const int first = j * band, end = std::min(h, first + band);
    if (j < bands - 1) {
      if (j > 0) down.restore(checkpoints + state * (j - 1));
      for (int y = first; y < end; ++y)
        down.advance(y, y == 0, sums + (y - first) * row_sums, true);
    }
    for (int y = end - 1; y >= first; --y)
      up.advance(y, y == h - 1, sums + (y - first) * row_sums, false);
    finishRows(costs, pen, first, end, shift, sums, out);
  }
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
