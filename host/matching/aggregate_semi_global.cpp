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
// in any order, so the result is the same bit for bit. With a guide, the P2 of each vertical and
// horizontal step is held too (StepPenaltyMaps: 2 x 16 bits per pixel, 5 MB at 1280x1024).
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
#include <cstdint>
#include <cstring>
#include <vector>

#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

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
// 16 costs widened to 16 bit. A full chunk is a fixed-size copy the compiler turns into one
// vector load. So is the tail chunk while 16 bytes from c stay inside the row (the bytes past
// the pixel's nd are the next pixel's costs, and the caller masks their lanes); only the last
// pixel of a row pays for a variable-length copy (a memcpy call per pixel and path step cost
// about a fifth of the recursion). That copy is out of line: inline, it made GCC assemble every
// chunk on the stack and widen it in two halves (measured: the aggregation 6-7 % slower).
[[gnu::noinline]] v16u loadCostsTail(const std::uint8_t* c, int count) {
  v16b b{};
  std::memcpy(&b, c, static_cast<std::size_t>(count));
  return __builtin_convertvector(b, v16u);
}
inline v16u loadCosts(const std::uint8_t* c, int count, const std::uint8_t* end) {
  if (__builtin_expect(count >= kLanes || c + kLanes <= end, 1)) {
    v16b b;
    std::memcpy(&b, c, sizeof b);
    return __builtin_convertvector(b, v16u);
  }
  return loadCostsTail(c, count);
}
// The smallest lane. On x86 the two halves' minimum, then phminposuw (the minimum of 8 u16 in
// one instruction): the step's next one waits on this value, and the halving below took 4
// dependent shuffle-and-minimum pairs (measured: the horizontal paths 3-4 ms faster at 1280x1024 x
// 101). Elsewhere by halving: 4 vector minima instead of 15 scalar ones.
inline std::uint16_t hmin(v16u v) {
#if defined(__SSE4_1__)
  typedef std::uint16_t v8u __attribute__((vector_size(16)));
  const v8u lo = __builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7);
  const v8u hi = __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15);
  const v8u m = lo < hi ? lo : hi;
  __m128i r;
  std::memcpy(&r, &m, sizeof r);
  return static_cast<std::uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(r)));
#else
  v = vmin(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  v = vmin(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11));
  v = vmin(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13));
  v = vmin(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
  return v[0];
#endif
}

// One path buffer per pixel: slot 0 and the slots after d = nd - 1 hold kFar (the sentinels the
// recursion reads at d - 1 and d + 1), slots 1..nd the path costs L(d). A pixel's sums take
// `padded` slots, so every store is a whole vector (the slots from nd on are never read).
// `tail_far`: the lanes of the last chunk at d >= nd.
struct Layout {
  int nd, padded, stride;
  v16u tail_far;
  explicit Layout(int n) : nd(n), padded((n + kLanes - 1) / kLanes * kLanes), stride(padded + 2) {
    const int first = padded - kLanes;
    for (int i = 0; i < kLanes; ++i) tail_far[i] = first + i >= nd ? 0xFFFF : 0;
  }
};

// P2 of every step between vertical neighbours (at the lower pixel: the step between rows y - 1
// and y is at row y) and between horizontal ones (the step between columns x - 1 and x at column
// x), the same values as SemiGlobalPenalties::p2At. Four of the sweeps take them from here instead
// of computing them from the guide at each pixel (measured: a sweep 6 ms less CPU at 1280x1024).
// The diagonal paths (8 paths) still call p2At. Kept from frame to frame, like the line buffers.
class StepPenaltyMaps {
 public:
  StepPenaltyMaps(const SemiGlobalPenalties& pen, const cv::Mat& guide, int w, int h)
      : w_(w), vertical_(kept(0)), horizontal_(kept(1)) {
    if (!pen.hasGuide()) {  // constant P2: no maps (and none left from an earlier call)
      vertical_.clear();
      horizontal_.clear();
      return;
    }
    vertical_.resize(static_cast<std::size_t>(w) * h);
    horizontal_.resize(static_cast<std::size_t>(w) * h);
    switch (guide.channels()) {
      case 1:
        fill<1>(pen, guide);
        break;
      case 3:
        fill<3>(pen, guide);
        break;
      default:
        fill<0>(pen, guide);
    }
  }
  bool empty() const { return vertical_.empty(); }
  /// P2 from row y - 1 to row y (or back) at column x, 1 <= y < h.
  std::uint16_t vertical(int x, int y) const {
    return vertical_[static_cast<std::size_t>(y) * w_ + x];
  }
  /// P2 from column x - 1 to column x (or back) in row y, 1 <= x < w.
  std::uint16_t horizontal(int x, int y) const {
    return horizontal_[static_cast<std::size_t>(y) * w_ + x];
  }

 private:
  // The maps from a guide of kCh channels (0: any count, read at run time); a fixed count lets
  // the compiler vectorise the loops over the row.
  template <int kCh>
  void fill(const SemiGlobalPenalties& pen, const cv::Mat& guide) {
    const int w = w_, ch = kCh > 0 ? kCh : guide.channels();
    const auto difference = [ch](const std::uint8_t* a, const std::uint8_t* b) {
      return SemiGlobalPenalties::largestDifference(a, b, ch);
    };
    cv::parallel_for_(cv::Range(0, guide.rows), [&](const cv::Range& r) {
      for (int y = r.start; y < r.end; ++y) {
        // __restrict: the 16-bit stores could otherwise change the guide's bytes, for all the
        // compiler knows, and the loops would not vectorise.
        const std::uint8_t* __restrict a = guide.ptr<std::uint8_t>(y);
        const std::uint8_t* __restrict b = guide.ptr<std::uint8_t>(std::max(y - 1, 0));
        std::uint16_t* __restrict vrow = vertical_.data() + static_cast<std::size_t>(y) * w;
        std::uint16_t* __restrict hrow = horizontal_.data() + static_cast<std::size_t>(y) * w;
        for (int x = 0; x < w; ++x)
          vrow[x] = pen.p2ForDifference(difference(a + x * ch, b + x * ch));
        hrow[0] = pen.p2ForDifference(0);  // no step into column 0
        for (int x = 1; x < w; ++x)
          hrow[x] = pen.p2ForDifference(difference(a + x * ch, a + (x - 1) * ch));
      }
    });
  }
  static std::vector<std::uint16_t>& kept(int which) {
    thread_local std::vector<std::uint16_t> maps[2];
    return maps[which];
  }
  int w_;
  std::vector<std::uint16_t>&vertical_, &horizontal_;
};

// What a path step does with the pixel's sums: nothing, write them (the first path), add to them.
enum class Sum { kNone, kWrite, kAdd };

// L(p,d) = C(p,d) + min(L(q,d), L(q,d-1) + P1, L(q,d+1) + P1, min L(q) + P2) - min L(q), with q the
// previous pixel of the path; lanes beyond nd stay kFar. L(p) also goes into the pixel's sums
// (`sum`, l.padded of them) while it is in registers. `end`: the end of the pixel's row of costs.
// Returns min L(p).
template <Sum mode>
inline std::uint16_t pathStep(const Layout& l, const std::uint8_t* c, const std::uint8_t* end,
                              const std::uint16_t* prev, std::uint16_t prev_min, std::uint16_t p1,
                              std::uint16_t p2, std::uint16_t* next, std::uint16_t* sum) {
  const v16u vp1 = splat(p1), vjump = splat(static_cast<std::uint16_t>(prev_min + p2));
  const v16u vbase = splat(prev_min), far = splat(kFar);
  v16u m = splat(0xFFFF);
  for (int d = 0; d < l.padded; d += kLanes) {
    v16u v = vmin(load(prev + 1 + d), vmin(load(prev + d) + vp1, load(prev + 2 + d) + vp1));
    v = vmin(v, vjump);
    v16u out = loadCosts(c + d, l.nd - d, end) + v - vbase;
    if (d + kLanes == l.padded) out = l.tail_far ? far : out;
    store(next + 1 + d, out);
    m = vmin(m, out);
    if constexpr (mode == Sum::kWrite) store(sum + d, out);
    if constexpr (mode == Sum::kAdd) store(sum + d, load(sum + d) + out);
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

inline void addInto(std::uint16_t* s, const std::uint16_t* path, const Layout& l, bool first) {
  for (int d = 0; d < l.padded; d += kLanes)
    store(s + d, first ? load(path + 1 + d) : load(s + d) + load(path + 1 + d));
}

// The paths coming from the previous row (dy = +1: top to bottom, -1: bottom to top); dxs are
// their x steps (0 = vertical, +-1 = diagonals). The state between sweeps (the last row's path
// costs and minima, per column) can be saved and restored, so a sweep can be re-run from a
// checkpoint.
//
// A sweep over a band of rows runs one path at a time, split into lines that never meet: the
// columns for the vertical path, the diagonals for the others (a diagonal pixel depends only on
// the pixel before it on the same diagonal). So a band costs one parallel call per path; a
// parallel call per row, with all columns of the row in it, spent more on waking and joining the
// worker threads than it gained from the second core.
class VerticalPaths {
 public:
  VerticalPaths(const CostVolume& costs, const SemiGlobalPenalties& pen,
                const StepPenaltyMaps& maps, int dy, const std::vector<int>& dxs)
      : costs_(costs),
        pen_(pen),
        maps_(maps),
        dy_(dy),
        dxs_(dxs),
        l_(costs.disparities),
        row_(static_cast<std::size_t>(costs.width) * l_.stride),
        state_(kept(dy, 0)),
        lines_(kept(dy, 1)),
        line_min_(kept(dy, 2)) {
    state_.assign(row_ * dxs.size() + costs.width * dxs.size(), kFar);
    lines_.clear();
    line_min_.clear();
  }
  // The buffers of the calling thread's down (dy > 0) or up sweeps, kept from call to call and
  // refilled with kFar: made afresh per frame, they landed wherever the heap had room, and the
  // aggregation took 3-5 ms longer at 1280x1024 when other stages' allocations moved them
  // (measured in alternated runs). (The worker threads see the calling thread's buffers through
  // the references.)
  static std::vector<std::uint16_t>& kept(int dy, int which) {
    thread_local std::vector<std::uint16_t> buffers[6];
    return buffers[(dy > 0 ? 0 : 3) + which];
  }

  /// u16 elements of a saved state.
  std::size_t stateSize() const { return state_.size(); }
  void save(std::uint16_t* state) const { std::copy(state_.begin(), state_.end(), state); }
  void restore(const std::uint16_t* state) {
    std::copy(state, state + state_.size(), state_.begin());
  }

  /// Rows [first, end) in the path's direction, carrying on from the saved state; `starts`: the
  /// paths start at the sweep's first row (the image's first row in this direction). Added into
  /// `sums` (w * padded per row, from row `first` on) unless it is null; with first_write the
  /// first path writes the sums instead.
  void sweep(int first, int end, bool starts, std::uint16_t* sums, bool first_write) {
    for (int k = 0; k < static_cast<int>(dxs_.size()); ++k) {
      const Sum mode = !sums ? Sum::kNone : first_write && k == 0 ? Sum::kWrite : Sum::kAdd;
      if (mode == Sum::kNone)
        sweepPath<Sum::kNone>(k, first, end - first, starts, sums);
      else if (mode == Sum::kWrite)
        sweepPath<Sum::kWrite>(k, first, end - first, starts, sums);
      else
        sweepPath<Sum::kAdd>(k, first, end - first, starts, sums);
    }
  }

 private:
  // Path k over n rows from `first`: line i is at column lo + i + dx * t at step t (row first + t
  // going down, first + n - 1 - t going up). Each line has two buffers (the previous step's and
  // this step's) and two minima.
  template <Sum mode>
  void sweepPath(int k, int first, int n, bool starts, std::uint16_t* sums) {
    const int w = costs_.width, nd = costs_.disparities, dx = dxs_[k], stride = l_.stride;
    const int lo = dx > 0 ? -(n - 1) : 0, lines = w + (n - 1) * std::abs(dx);
    if (lines_.size() < static_cast<std::size_t>(lines) * 2 * stride) {
      lines_.resize(static_cast<std::size_t>(lines) * 2 * stride, kFar);
      line_min_.resize(static_cast<std::size_t>(lines) * 2);
    }
    std::uint16_t* const col_state = state_.data() + k * row_;
    std::uint16_t* const col_min =
        state_.data() + row_ * dxs_.size() + static_cast<std::size_t>(k) * w;
    auto buffer = [&](int i, int parity) {
      return lines_.data() + (static_cast<std::size_t>(i) * 2 + parity) * stride;
    };
    const std::size_t row_sums = static_cast<std::size_t>(w) * l_.padded;
    const double stripes = 4.0 * std::max(1, cv::getNumThreads());
    cv::parallel_for_(
        cv::Range(0, lines),
        [&](const cv::Range& r) {
          if (!starts) {  // step 0 reads the row before the band from the saved state
            for (int i = r.start; i < r.end; ++i) {
              const int col = lo + i - dx;
              if (col < 0 || col >= w) continue;
              std::copy_n(col_state + static_cast<std::size_t>(col) * stride, stride, buffer(i, 1));
              line_min_[static_cast<std::size_t>(i) * 2 + 1] = col_min[col];
            }
          }
          for (int t = 0; t < n; ++t) {
            const int y = dy_ > 0 ? first + t : first + n - 1 - t, qy = y - dy_;
            const std::uint8_t* const row_end = costs_.at(0, y) + static_cast<std::size_t>(w) * nd;
            std::uint16_t* const row_sum =
                mode == Sum::kNone ? nullptr
                                   : sums + static_cast<std::size_t>(y - first) * row_sums;
            const int cur = t & 1, prev = cur ^ 1;
            for (int i = r.start; i < r.end; ++i) {
              const int x = lo + i + dx * t, qx = x - dx;
              if (x < 0 || x >= w) continue;
              const std::uint8_t* c = costs_.at(x, y);
              std::uint16_t* out = buffer(i, cur);
              std::uint16_t* s =
                  mode == Sum::kNone ? nullptr : row_sum + static_cast<std::size_t>(x) * l_.padded;
              std::uint16_t& m = line_min_[static_cast<std::size_t>(i) * 2 + cur];
              if ((t == 0 && starts) || qx < 0 || qx >= w) {
                m = pathStart(l_, c, out);
                if (mode != Sum::kNone) addInto(s, out, l_, mode == Sum::kWrite);
              } else {
                const std::uint16_t p2 = dx == 0 && !maps_.empty()
                                             ? maps_.vertical(x, std::max(y, qy))
                                             : pen_.p2At(x, y, qx, qy);
                m = pathStep<mode>(l_, c, row_end, buffer(i, prev),
                                   line_min_[static_cast<std::size_t>(i) * 2 + prev], pen_.p1, p2,
                                   out, s);
              }
            }
          }
        },
        stripes);
    // The state for the next sweep: each column's line after the last step.
    const int last = (n - 1) & 1;
    cv::parallel_for_(cv::Range(0, w), [&](const cv::Range& r) {
      for (int x = r.start; x < r.end; ++x) {
        const int i = x - dx * (n - 1) - lo;
        std::copy_n(buffer(i, last), stride, col_state + static_cast<std::size_t>(x) * stride);
        col_min[x] = line_min_[static_cast<std::size_t>(i) * 2 + last];
      }
    });
  }

  const CostVolume& costs_;
  const SemiGlobalPenalties& pen_;
  const StepPenaltyMaps& maps_;
  const int dy_;
  const std::vector<int>& dxs_;
  const Layout l_;
  const std::size_t row_;
  std::vector<std::uint16_t>& state_;  // path costs per column, then the minima per path and column
  std::vector<std::uint16_t>&lines_, &line_min_;  // a sweep's lines
};

// The mean of a pixel's path sums into 8 bits (kMaxCost stays kMaxCost). Reads each cost before
// writing it, so o may be c.
inline void meanOfPaths(const std::uint16_t* sp, const std::uint8_t* c, int nd, int shift,
                        std::uint8_t* o) {
  const v16u top = splat(CostVolume::kMaxCost - 1), outside = splat(CostVolume::kMaxCost);
  int d = 0;
  for (; d + kLanes <= nd; d += kLanes) {
    v16b cb;
    std::memcpy(&cb, c + d, sizeof cb);
    const v16u cw = __builtin_convertvector(cb, v16u);
    const v16u r = cw >= outside ? outside : vmin(load(sp + d) >> shift, top);
    const v16b rb = __builtin_convertvector(r, v16b);
    std::memcpy(o + d, &rb, sizeof rb);
  }
  for (; d < nd; ++d) {
    const int mean = sp[d] >> shift;
    o[d] = c[d] >= CostVolume::kMaxCost
               ? static_cast<std::uint8_t>(CostVolume::kMaxCost)
               : static_cast<std::uint8_t>(std::min(mean, CostVolume::kMaxCost - 1));
  }
}

// Rows whose horizontal paths advance side by side. Along one row each step waits for the
// previous pixel's minimum (a chain of dependent vector operations); the steps of other rows are
// independent, so the processor overlaps them (measured: the horizontal paths took over half of
// the aggregation with one row at a time). Two, not more: at 1280x1024 x 101 on the 2-core
// development VM (AVX-512, 2026-12-24) the semi-global stage took 106-107 ms with 1 or 2 rows,
// 130-131 with 4 and 144-148 with 3 (the vectors of more rows no longer stay in registers).
constexpr int kRowsAbreast = 2;
constexpr std::uintptr_t kCacheLine = 64;

// The horizontal paths of rows [first, end), added into their sums (`sums`: row first's), then
// the mean of the paths into 8 bits. Reads the costs of those rows only, each before writing it,
// so `out` may be `costs`.
void finishRows(const CostVolume& costs, const SemiGlobalPenalties& pen,
                const StepPenaltyMaps& maps, int first, int end, int shift, std::uint16_t* sums,
                CostVolume& out) {
  const int w = costs.width, nd = costs.disparities;
  const int groups = (end - first + kRowsAbreast - 1) / kRowsAbreast;
  cv::parallel_for_(cv::Range(0, groups), [&](const cv::Range& range) {
    const Layout l(nd);
    // Cache lines of this task's own, with a line of padding on either side: the two threads'
    // buffers are small heap blocks that may lie side by side, and a path step writes its buffer
    // (measured: with the blocks placed otherwise the horizontal paths took 47 -> 67-77 ms).
    const std::size_t used = 2 * kRowsAbreast * static_cast<std::size_t>(l.stride);
    std::vector<std::uint16_t> storage(used + 3 * kCacheLine / sizeof(std::uint16_t), kFar);
    std::uint16_t* const buffers = reinterpret_cast<std::uint16_t*>(
        (reinterpret_cast<std::uintptr_t>(storage.data()) + 2 * kCacheLine - 1) &
        ~static_cast<std::uintptr_t>(kCacheLine - 1));
    for (int g = range.start; g < range.end; ++g) {
      const int y0 = first + g * kRowsAbreast, n = std::min(kRowsAbreast, end - y0);
      std::uint16_t* s[kRowsAbreast];
      // Reads stop at the row's end: another thread may be writing the next row's results.
      const std::uint8_t* row_end[kRowsAbreast];
      for (int r = 0; r < n; ++r) {
        s[r] = sums + static_cast<std::size_t>(y0 + r - first) * w * l.padded;
        row_end[r] = costs.at(0, y0 + r) + static_cast<std::size_t>(w) * nd;
      }
      for (int dir = 0; dir < 2; ++dir) {
        std::uint16_t *a[kRowsAbreast], *b[kRowsAbreast], prev_min[kRowsAbreast];
        for (int r = 0; r < n; ++r) {
          a[r] = buffers + 2 * r * static_cast<std::size_t>(l.stride);
          b[r] = a[r] + l.stride;
        }
        for (int i = 0; i < w; ++i) {
          const int x = dir == 0 ? i : w - 1 - i, qx = dir == 0 ? x - 1 : x + 1;
          for (int r = 0; r < n; ++r) {
            const int y = y0 + r;
            const std::uint8_t* c = costs.at(x, y);
            std::uint16_t* sx = s[r] + static_cast<std::size_t>(x) * l.padded;
            if (i == 0) {
              prev_min[r] = pathStart(l, c, b[r]);
              addInto(sx, b[r], l, false);
            } else {
              const std::uint16_t p2 =
                  maps.empty() ? pen.p2At(x, y, qx, y) : maps.horizontal(std::max(x, qx), y);
              prev_min[r] =
                  pathStep<Sum::kAdd>(l, c, row_end[r], a[r], prev_min[r], pen.p1, p2, b[r], sx);
            }
            std::swap(a[r], b[r]);
          }
        }
      }
      for (int r = 0; r < n; ++r)
        for (int x = 0; x < w; ++x)
          meanOfPaths(s[r] + static_cast<std::size_t>(x) * l.padded, costs.at(x, y0 + r), nd, shift,
                      out.at(x, y0 + r));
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
        row_sums(static_cast<std::size_t>(w) * Layout(nd).padded),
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
  const StepPenaltyMaps maps(pen, guide, w, h);
  VerticalPaths down(costs, pen, maps, +1, dxs), up(costs, pen, maps, -1, dxs);

  const BandPlan plan(w, h, nd, params.paths);
  const std::size_t state = plan.state;
  const int band = plan.band, bands = plan.bands;
  CV_Assert(state == down.stateSize());
  scratch.resize(plan.elements());
  std::uint16_t* const checkpoints = scratch.data();  // band j >= 1 at j - 1
  std::uint16_t* const sums = checkpoints + state * (bands - 1);
  for (int j = 0; j < bands; ++j) {  // the first run: checkpoints, and the last band's sums
    const int first = j * band, end = std::min(h, first + band);
    if (j > 0) down.save(checkpoints + state * (j - 1));
    down.sweep(first, end, j == 0, j == bands - 1 ? sums : nullptr, true);
  }
  for (int j = bands - 1; j >= 0; --j) {
    const int first = j * band, end = std::min(h, first + band);
    if (j < bands - 1) {
      if (j > 0) down.restore(checkpoints + state * (j - 1));
      down.sweep(first, end, j == 0, sums, true);
    }
    up.sweep(first, end, j == bands - 1, sums, false);
    finishRows(costs, pen, maps, first, end, shift, sums, out);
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
