// findMatchesForSuperpixels of Algorithm 2. The paper's description, step by step, and the
// choices it leaves open:
//  1. every valid pixel contributes its minimum cost disparity and the other local minima close
//     to it ("additional minima located near the minimum matching result are also stored");
//  2. per superpixel and disparity: count and mean cost of those minima;
//  3. the minimum mean cost is found; disparities whose mean cost is close to it enter a second,
//     count-weighted histogram with few bins;
//  4. the bin with the highest count wins and the superpixel gets the mean disparity inside it.
// Our choice: the bin is a window of the bin width slid over the disparity range, so a peak that
// straddles two fixed bins is not split in half.
//
// Speed: steps 1 and 2 are one streaming pass over the volume in row bands (cv::parallel_for_),
// each band adding its pixels' minima straight into its own per-superpixel histograms (integer
// counts and cost sums, so neither the band split nor the pixel order changes a sum); steps 3
// and 4 read the bands' histograms per superpixel. The per-pixel scan is vectorised (GCC/Clang
// vector extensions: AVX2/AVX-512 on x86, NEON on aarch64) and reads the costs in place. Bit-exact
// with the scalar loops it replaced (tests/test_matching_superpixel_vector.cpp).
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "matching/byte_lanes.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// 64 lanes: two steps cover the usual 101 disparities.
using byte_lanes::hmin;
using byte_lanes::kLanes;
using byte_lanes::laneBits;
using byte_lanes::loadBytes;
using byte_lanes::vbytes;
using byte_lanes::vmin;

// The lane masks of a pixel's costs in vector steps: which lanes are disparities (< nd), and the
// lanes whose left (d = 0) or right (d = nd - 1) neighbour is outside the costs.
struct ChunkMasks {
  int chunks = 0;
  std::vector<vbytes> inside, no_left, no_right;
  vbytes lane;  // 0, 1, ..., kLanes - 1
  explicit ChunkMasks(int nd)
      : chunks((nd + kLanes - 1) / kLanes), inside(chunks), no_left(chunks), no_right(chunks) {
    for (int l = 0; l < kLanes; ++l) lane[l] = static_cast<std::uint8_t>(l);
    for (int i = 0; i < chunks; ++i)
      for (int l = 0; l < kLanes; ++l) {
        const int d = i * kLanes + l;
        inside[i][l] = d < nd ? 0xFF : 0;
        no_left[i][l] = d == 0 ? 0xFF : 0;
        no_right[i][l] = d == nd - 1 ? 0xFF : 0;
      }
  }
};

// dst[l] += v[l] for the kLanes lanes, widened to 32 bits. A plain loop: GCC 12 turns a
// __builtin_convertvector of 64 8- or 16-bit lanes to 32 bits into an extract and an insert per
// lane, the loop into a few vpmovzx + vpaddd (the stage's time did not measurably change: a run
// of a superpixel is flushed once per several pixels).
template <class Lanes>
inline void addWidened(std::uint32_t* __restrict dst, const Lanes& v) {
  typename std::remove_reference<decltype(v[0])>::type lanes[kLanes];
  std::memcpy(lanes, &v, sizeof lanes);
  for (int l = 0; l < kLanes; ++l) dst[l] += lanes[l];
}

// A band has at most kMaxBandPixels pixels, so a cost sum (255 per pixel at most) fits 32 bits.
constexpr std::int64_t kMaxBandPixels = std::int64_t{1} << 24;

typedef std::uint16_t vwords __attribute__((vector_size(2 * kLanes)));

// Lane masks (0xFF: kept) of one pixel's minima: its local minima (no neighbour lower) with a
// cost <= best + tolerance, or the `keep` lowest (cost, d) pairs of them where there are more.
// Returns the pixel's best cost; kMaxCost (no disparity inside the NIR image): no mask written.
// `c` must be readable from c - 1 to c + chunks * kLanes (the bytes outside the pixel's nd are
// masked); `v` receives the costs, `kept` the masks (chunks elements each); `scratch` has
// 2 * chunks elements. kChunks: masks.chunks where known at compile time (the loops unrolled,
// the vectors in registers), 0 otherwise.
template <int kChunks>
inline int keptMinima(const std::uint8_t* c, const ChunkMasks& masks, int tolerance, int keep,
                      vbytes* v, vbytes* kept, vbytes* scratch) {
  const int chunks = kChunks > 0 ? kChunks : masks.chunks;
  v[0] = loadBytes(c);
  vbytes m = v[0] | ~masks.inside[0];
  for (int i = 1; i < chunks; ++i) {
    v[i] = loadBytes(c + i * kLanes);
    m = vmin(m, v[i] | ~masks.inside[i]);
  }
  const int best = hmin(m);
  if (best >= CostVolume::kMaxCost) return best;
  const vbytes lim = vbytes{} + static_cast<std::uint8_t>(std::min(best + tolerance, 255));
  int total = 0;
  for (int i = 0; i < chunks; ++i) {
    const std::uint8_t* p = c + i * kLanes;
    const vbytes l = loadBytes(p - 1) | masks.no_left[i];
    const vbytes r = loadBytes(p + 1) | masks.no_right[i];
    kept[i] = (v[i] <= lim) & (v[i] <= l) & (v[i] <= r) & masks.inside[i];
    total += __builtin_popcountll(laneBits(kept[i]));
  }
  if (total <= keep) return best;  // all of them (the usual case)
  // More than `keep`: the `keep` lowest (cost, d) pairs, cost level by cost level (the least cost
  // of the hits not taken yet, then its hits in d order), so equal costs go to the lower d.
  vbytes* const r = scratch;           // hits not taken yet
  vbytes* const t = scratch + chunks;  // taken
  for (int i = 0; i < chunks; ++i) {
    r[i] = kept[i];
    t[i] = vbytes{};
  }
  for (int need = keep; need > 0;) {
    vbytes lowest = v[0] | ~r[0];
    for (int i = 1; i < chunks; ++i) lowest = vmin(lowest, v[i] | ~r[i]);
    const vbytes level = vbytes{} + static_cast<std::uint8_t>(hmin(lowest));
    for (int i = 0; i < chunks && need > 0; ++i) {
      vbytes at_level = (v[i] == level) & r[i];
      r[i] &= ~at_level;
      std::uint64_t b = laneBits(at_level);
      const int count = __builtin_popcountll(b);
      if (count > need) {  // only the lowest `need` lanes of this level: up to the need-th
        for (int j = 1; j < need; ++j) b &= b - 1;
        at_level &= masks.lane <= static_cast<std::uint8_t>(__builtin_ctzll(b));
        need = 0;
      } else {
        need -= count;
      }
      t[i] |= at_level;
    }
  }
  for (int i = 0; i < chunks; ++i) kept[i] = t[i];
  return best;
}

// One band's histograms: its superpixels in order of appearance (slot[label], -1: none of its
// pixels in the band), per slot `lanes` counts then `lanes` cost sums of the minima per
// disparity, the sum of the best costs and the number of voters.
struct BandHistograms {
  std::vector<int> slot;
  std::vector<std::uint32_t> hist;  // slot * 2 * lanes + (0: count, lanes: cost sum) + d
  std::vector<std::int64_t> best_sum;
  std::vector<int> voters;
};

// What every band's scan reads.
struct BandScan {
  const CostVolume& costs;
  const Superpixels& superpixels;
  const cv::Mat& invalid_mask;
  const cv::Mat& winners;  // CV_16SC1 winner per pixel (-1: none), or empty
  const ChunkMasks& masks;
  int tolerance, keep, superpixel_count, bands;
};

// Rows y0..y1-1 into `bh`. A run of pixels of one superpixel is summed in 8/16-bit lanes (at most
// 255 pixels: 255 * 255 fits 16 bits), then added to its histogram.
template <int kChunks>
void scanBand(const BandScan& scan, int y0, int y1, BandHistograms& bh) {
  const CostVolume& costs = scan.costs;
  const ChunkMasks& masks = scan.masks;
  const int nd = costs.disparities, w = costs.width, n = scan.superpixel_count;
  const int chunks = kChunks > 0 ? kChunks : masks.chunks, lanes = chunks * kLanes;
  const std::uint8_t* const volume_begin = costs.cost.data();
  const std::uint8_t* const volume_end =
      volume_begin + static_cast<std::size_t>(w) * costs.height * nd;
  const std::size_t reach = static_cast<std::size_t>(chunks) * kLanes;
  // Pixels whose vector reads would leave the volume (its first and last ones) are read from a
  // copy between kMaxCost bytes.
  std::vector<std::uint8_t> padded(reach + 2 * kLanes, CostVolume::kMaxCost);
  constexpr int kFixed = kChunks > 0 ? kChunks : 1;
  vbytes v_fixed[kFixed], kept_fixed[kFixed], count_fixed[kFixed], scratch_fixed[2 * kFixed];
  vwords cost_fixed[kFixed];
  std::vector<vbytes> v_dyn, kept_dyn, count_dyn, scratch_dyn;
  std::vector<vwords> cost_dyn;
  if (kChunks == 0) {
    v_dyn.resize(chunks);
    kept_dyn.resize(chunks);
    count_dyn.resize(chunks);
    scratch_dyn.resize(2 * chunks);
    cost_dyn.resize(chunks);
  }
  vbytes* const v = kChunks > 0 ? v_fixed : v_dyn.data();
  vbytes* const kept = kChunks > 0 ? kept_fixed : kept_dyn.data();
  vbytes* const run_count = kChunks > 0 ? count_fixed : count_dyn.data();
  vbytes* const scratch = kChunks > 0 ? scratch_fixed : scratch_dyn.data();
  vwords* const run_cost = kChunks > 0 ? cost_fixed : cost_dyn.data();

  bh.slot.assign(n, -1);
  // About as many superpixels as rows in the band allow, more on the band's border.
  const std::size_t expected = static_cast<std::size_t>(n) / scan.bands + 64;
  bh.hist.reserve(expected * 2 * lanes);
  bh.best_sum.reserve(expected);
  bh.voters.reserve(expected);
  int s = -1, run = 0, run_voters = 0;
  std::int64_t run_best = 0;
  for (int i = 0; i < chunks; ++i) {
    run_count[i] = vbytes{};
    run_cost[i] = vwords{};
  }
  auto flush = [&] {
    if (s < 0 || run == 0) return;
    std::uint32_t* hk = bh.hist.data() + static_cast<std::size_t>(s) * 2 * lanes;
    for (int i = 0; i < chunks; ++i) {
      addWidened(hk + i * kLanes, run_count[i]);
      addWidened(hk + lanes + i * kLanes, run_cost[i]);
      run_count[i] = vbytes{};
      run_cost[i] = vwords{};
    }
    bh.best_sum[s] += run_best;
    bh.voters[s] += run_voters;
    run = run_voters = 0;
    run_best = 0;
  };
  int last_label = -1;
  for (int y = y0; y < y1; ++y) {
    const int* lab = scan.superpixels.labels.ptr<int>(y);
    const std::uint8_t* inv =
        scan.invalid_mask.empty() ? nullptr : scan.invalid_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (inv && inv[x]) continue;
      const int k = lab[x];
      if (k != last_label || run == 255) {
        flush();
        last_label = k;
        s = bh.slot[k];
        if (s < 0) {
          s = bh.slot[k] = static_cast<int>(bh.voters.size());
          bh.voters.push_back(0);
          bh.best_sum.push_back(0);
          bh.hist.resize(bh.hist.size() + 2 * lanes, 0);
        }
      }
      const std::uint8_t* c = costs.at(x, y);
      if (c == volume_begin || c + reach + 1 > volume_end) {
        std::memcpy(padded.data() + kLanes, c, static_cast<std::size_t>(nd));
        c = padded.data() + kLanes;
      }
      ++run;
      const int best = keptMinima<kChunks>(c, masks, scan.tolerance, scan.keep, v, kept, scratch);
      if (best >= CostVolume::kMaxCost) continue;  // no disparity inside the NIR image
      for (int i = 0; i < chunks; ++i) {
        run_count[i] -= kept[i];  // 0xFF = -1: one more
        run_cost[i] += __builtin_convertvector(v[i] & kept[i], vwords);
      }
      run_best += best;
      ++run_voters;
    }
  }
  flush();
}

// The lowest `keep` (cost, d) pairs of the hits k0, k1 (costs v0, v1) of two vector steps, where
// there are more: keptMinima's selection, out of line so that the usual path keeps its vectors in
// registers.
[[gnu::noinline]] void selectLowest(const ChunkMasks& masks, int keep, vbytes v0, vbytes v1,
                                    vbytes& k0, vbytes& k1) {
  const vbytes v[2] = {v0, v1};
  vbytes r[2] = {k0, k1}, t[2] = {vbytes{}, vbytes{}};  // hits not taken yet, taken
  for (int need = keep; need > 0;) {
    const vbytes lowest = vmin(v[0] | ~r[0], v[1] | ~r[1]);
    const vbytes level = vbytes{} + static_cast<std::uint8_t>(hmin(lowest));
    for (int i = 0; i < 2 && need > 0; ++i) {
      vbytes at_level = (v[i] == level) & r[i];
      r[i] &= ~at_level;
      std::uint64_t b = laneBits(at_level);
      const int count = __builtin_popcountll(b);
      if (count > need) {  // only the lowest `need` lanes of this level: up to the need-th
        for (int j = 1; j < need; ++j) b &= b - 1;
        at_level &= masks.lane <= static_cast<std::uint8_t>(__builtin_ctzll(b));
        need = 0;
      } else {
        need -= count;
      }
      t[i] |= at_level;
    }
  }
  k0 = t[0];
  k1 = t[1];
}

// scanBand for two vector steps (65..128 disparities, the usual 101 and 65 among them), written
// out so that the costs, masks and run sums stay in registers.
void scanBand2(const BandScan& scan, int y0, int y1, BandHistograms& bh) {
  const CostVolume& costs = scan.costs;
  const ChunkMasks& masks = scan.masks;
  CV_DbgAssert(masks.chunks == 2);
  const int nd = costs.disparities, w = costs.width, n = scan.superpixel_count;
  const int lanes = 2 * kLanes, tolerance = scan.tolerance, keep = scan.keep;
  const std::uint8_t* const volume_begin = costs.cost.data();
  const std::uint8_t* const volume_end =
      volume_begin + static_cast<std::size_t>(w) * costs.height * nd;
  std::vector<std::uint8_t> padded(lanes + 2 * kLanes, CostVolume::kMaxCost);
  const vbytes in0 = masks.inside[0], in1 = masks.inside[1];
  const vbytes nl0 = masks.no_left[0], nl1 = masks.no_left[1];
  const vbytes nr0 = masks.no_right[0], nr1 = masks.no_right[1];

  bh.slot.assign(n, -1);
  const std::size_t expected = static_cast<std::size_t>(n) / scan.bands + 64;
  bh.hist.reserve(expected * 2 * lanes);
  bh.best_sum.reserve(expected);
  bh.voters.reserve(expected);
  int s = -1, run = 0, run_voters = 0, last_label = -1;
  std::int64_t run_best = 0;
  vbytes n0{}, n1{};  // the run's counts per disparity
  vwords s0{}, s1{};  // the run's cost sums
  for (int y = y0; y < y1; ++y) {
    const int* lab = scan.superpixels.labels.ptr<int>(y);
    const std::uint8_t* inv =
        scan.invalid_mask.empty() ? nullptr : scan.invalid_mask.ptr<std::uint8_t>(y);
    const std::uint8_t* c_row = costs.at(0, y);
    const short* win = scan.winners.empty() ? nullptr : scan.winners.ptr<short>(y);
    for (int x = 0; x < w; ++x) {
      if (inv && inv[x]) continue;
      const int k = lab[x];
      if (k != last_label || run == 255) {
        if (run > 0) {
          std::uint32_t* hk = bh.hist.data() + static_cast<std::size_t>(s) * 2 * lanes;
          addWidened(hk, n0);
          addWidened(hk + kLanes, n1);
          addWidened(hk + lanes, s0);
          addWidened(hk + lanes + kLanes, s1);
          bh.best_sum[s] += run_best;
          bh.voters[s] += run_voters;
          n0 = n1 = vbytes{};
          s0 = s1 = vwords{};
          run = run_voters = 0;
          run_best = 0;
        }
        last_label = k;
        s = bh.slot[k];
        if (s < 0) {
          s = bh.slot[k] = static_cast<int>(bh.voters.size());
          bh.voters.push_back(0);
          bh.best_sum.push_back(0);
          bh.hist.resize(bh.hist.size() + 2 * lanes, 0);
        }
      }
      ++run;
      const std::uint8_t* c = c_row + static_cast<std::size_t>(x) * nd;
      if (x + 16 < w) {
        __builtin_prefetch(c + 16 * nd);
        __builtin_prefetch(c + 16 * nd + 64);
      }
      if (c == volume_begin || c + lanes + 1 > volume_end) {
        std::memcpy(padded.data() + kLanes, c, static_cast<std::size_t>(nd));
        c = padded.data() + kLanes;
      }
      const vbytes v0 = loadBytes(c), v1 = loadBytes(c + kLanes);
      int best;
      if (win) {  // the winner's cost is the least
        if (win[x] < 0) continue;
        best = c[win[x]];
      } else {
        best = hmin(vmin(v0 | ~in0, v1 | ~in1));
      }
      if (best >= CostVolume::kMaxCost) continue;  // no disparity inside the NIR image
      const vbytes lim = vbytes{} + static_cast<std::uint8_t>(std::min(best + tolerance, 255));
      vbytes k0 =
          (v0 <= lim) & (v0 <= (loadBytes(c - 1) | nl0)) & (v0 <= (loadBytes(c + 1) | nr0)) & in0;
      vbytes k1 = (v1 <= lim) & (v1 <= (loadBytes(c + kLanes - 1) | nl1)) &
                  (v1 <= (loadBytes(c + kLanes + 1) | nr1)) & in1;
      if (__builtin_popcountll(laneBits(k0)) + __builtin_popcountll(laneBits(k1)) > keep)
        selectLowest(masks, keep, v0, v1, k0, k1);
      n0 -= k0;  // 0xFF = -1: one more
      n1 -= k1;
      s0 += __builtin_convertvector(v0 & k0, vwords);
      s1 += __builtin_convertvector(v1 & k1, vwords);
      run_best += best;
      ++run_voters;
    }
  }
  if (run > 0) {
    std::uint32_t* hk = bh.hist.data() + static_cast<std::size_t>(s) * 2 * lanes;
    addWidened(hk, n0);
    addWidened(hk + kLanes, n1);
    addWidened(hk + lanes, s0);
    addWidened(hk + lanes + kLanes, s1);
    bh.best_sum[s] += run_best;
    bh.voters[s] += run_voters;
  }
}

}  // namespace

SuperpixelDisparity superpixelDisparity(const CostVolume& costs, const Superpixels& superpixels,
                                        const cv::Mat& invalid_mask,
                                        const SuperpixelMatchConfig& config,
                                        const cv::Mat& winners) {
  const int nd = costs.disparities, n = superpixels.count, w = costs.width, h = costs.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  SuperpixelDisparity out;
  out.disparity.assign(n, nan);
  out.confidence.assign(n, 0.f);
  out.best_cost.assign(n, static_cast<float>(CostVolume::kMaxCost));
  if (n <= 0 || nd <= 0 || w <= 0 || h <= 0) return out;
  CV_Assert(superpixels.labels.type() == CV_32SC1 && superpixels.labels.cols == w &&
            superpixels.labels.rows == h);
  CV_Assert(invalid_mask.empty() ||
            (invalid_mask.type() == CV_8UC1 && invalid_mask.cols == w && invalid_mask.rows == h));
  CV_Assert(winners.empty() ||
            (winners.type() == CV_16SC1 && winners.cols == w && winners.rows == h));

  const int minima_tol =
      static_cast<int>(std::lround(config.minima_tolerance * CostVolume::kMaxCost));
  const double cost_tol = config.cost_tolerance * CostVolume::kMaxCost;
  const int bin_width =
      std::max(1, (nd + config.histogram_bins - 1) / std::max(1, config.histogram_bins));
  // A pixel has at most nd local minima.
  const int keep = std::min(std::max(1, config.max_minima_per_pixel), nd);

  // Bands: a few per thread (the sky and the excluded columns make some rows cheap), each small
  // enough for 32-bit sums.
  const int min_bands =
      static_cast<int>((static_cast<std::int64_t>(w) * h + kMaxBandPixels - 1) / kMaxBandPixels);
  const int bands = std::min(h, std::max(min_bands, 4 * std::max(1, cv::getNumThreads())));
  const int band_rows = (h + bands - 1) / bands;
  CV_Assert(static_cast<std::int64_t>(band_rows) * w <= kMaxBandPixels);
  std::vector<BandHistograms> hist(bands);

  const ChunkMasks masks(nd);

  const int lanes = masks.chunks * kLanes;
  const BandScan scan{costs, superpixels, invalid_mask, winners, masks, minima_tol, keep, n, bands};
  cv::parallel_for_(
      cv::Range(0, bands),
      [&](const cv::Range& range) {
        for (int b = range.start; b < range.end; ++b) {
          const int y0 = b * band_rows, y1 = std::min(h, y0 + band_rows);
          switch (masks.chunks) {
            case 1:
              scanBand<1>(scan, y0, y1, hist[b]);
              break;
            case 2:
              scanBand2(scan, y0, y1, hist[b]);
              break;
            default:
              scanBand<0>(scan, y0, y1, hist[b]);
          }
        }
      },
      bands);

  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    // Counts and cost sums of all bands (32 bits: at most 255 * kMaxBandPixels per band, at most
    // kMaxBandPixels * bands in all, as in the 64-bit double sums first written).
    std::vector<int> count(lanes);
    std::vector<std::int64_t> cost_sum(lanes);
    std::vector<double> mean(nd);
    std::vector<std::uint64_t> used((lanes + 63) / 64);
    for (int k = range.start; k < range.end; ++k) {
      std::int64_t best_sum = 0;
      int voters = 0;
      bool first = true;
      for (const BandHistograms& bh : hist) {
        const int s = bh.slot[k];
        if (s < 0) continue;
        const std::uint32_t* cnt = bh.hist.data() + static_cast<std::size_t>(s) * 2 * lanes;
        const std::uint32_t* sum = cnt + lanes;
        if (first) {
          for (int d = 0; d < lanes; ++d) {
            count[d] = static_cast<int>(cnt[d]);
            cost_sum[d] = sum[d];
          }
          first = false;
        } else {
          for (int d = 0; d < lanes; ++d) {
            count[d] += static_cast<int>(cnt[d]);
            cost_sum[d] += sum[d];
          }
        }
        best_sum += bh.best_sum[s];
        voters += bh.voters[s];
      }
      if (voters == 0) continue;
      out.best_cost[k] = static_cast<float>(static_cast<double>(best_sum) / voters);

      // The disparities with minima (a few of the nd): their mean costs, the least of them.
      for (int i = 0; i < lanes / 64; ++i) {
        std::uint64_t bits = 0;
        for (int l = 0; l < 64; ++l) bits |= static_cast<std::uint64_t>(count[i * 64 + l] > 0) << l;
        used[i] = bits;
      }
      double min_mean = std::numeric_limits<double>::infinity();
      for (int i = 0; i < lanes / 64; ++i)
        for (std::uint64_t b = used[i]; b != 0; b &= b - 1) {
          const int d = i * 64 + __builtin_ctzll(b);
          mean[d] = static_cast<double>(cost_sum[d]) / count[d];
          min_mean = std::min(min_mean, mean[d]);
        }
      // Second histogram: count-weighted, only disparities whose mean cost is near the minimum.
      std::vector<int>& weight = count;
      for (int i = 0; i < lanes / 64; ++i)
        for (std::uint64_t b = used[i]; b != 0; b &= b - 1) {
          const int d = i * 64 + __builtin_ctzll(b);
          if (mean[d] > min_mean + cost_tol) weight[d] = 0;
        }
      int window = 0, best_window = -1, best_start = 0;
      for (int d = 0; d < nd; ++d) {
        window += weight[d];
        if (d >= bin_width) window -= weight[d - bin_width];
        if (window > best_window) best_window = window, best_start = std::max(0, d - bin_width + 1);
      }
      double wsum = 0, dsum = 0;
      for (int d = best_start; d < std::min(nd, best_start + bin_width); ++d) {
        wsum += weight[d];
        dsum += static_cast<double>(weight[d]) * d;
      }
      const double support = best_window / static_cast<double>(voters);
      out.confidence[k] = static_cast<float>(std::min(1.0, support));
      if (wsum > 0 && support >= config.min_support)
        out.disparity[k] = static_cast<float>(dsum / wsum);
    }
  });
  return out;
}

cv::Mat paintSuperpixelDisparity(const SuperpixelDisparity& sp, const Superpixels& superpixels,
                                 const cv::Mat& invalid_mask) {
  cv::Mat out(superpixels.labels.size(), CV_32FC1);
  for (int y = 0; y < out.rows; ++y) {
    const int* l = superpixels.labels.ptr<int>(y);
    const std::uint8_t* inv = invalid_mask.empty() ? nullptr : invalid_mask.ptr<std::uint8_t>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x)
      o[x] = (inv && inv[x]) ? std::numeric_limits<float>::quiet_NaN() : sp.disparity[l[x]];
  }
  return out;
}

}  // namespace msstereo
