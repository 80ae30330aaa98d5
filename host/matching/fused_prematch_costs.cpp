// Matcher v2's pre-matching in one pass: the descriptor cost of prematchCosts and the second
// binary cost of fuseBinaryCosts for each pixel and disparity, blended as they are computed, so
// the 8-bit volume (132 MB at 1280x1024 x 101) is written once instead of written, read and
// written again. Bit for bit prematchCosts followed by fuseBinaryCosts (the tests hold it to that).
//
// Speed: for rgb_is_left the other view's pixel x - d runs backwards with d; each row of the
// other view is first copied reversed, so the disparity loop reads all three descriptor rows
// forwards and vectorises (64-bit popcounts, then the integer blend in 32-bit lanes).
#include <opencv2/core/utility.hpp>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "matching/disparity_blocks.hpp"
#include "matching/fused_prematch_checks.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// The fused costs of disparities [0, n) of one pixel; `pl`, `pa`, `ps`: the other view's
// descriptors of disparity 0 on (forwards). With n a compile-time constant the loop has no tail
// for the vectoriser to peel.
template <typename Count>
inline void pixelCosts(std::uint64_t l, std::uint64_t a, std::uint64_t s,
                       const std::uint64_t* __restrict pl, const std::uint64_t* __restrict pa,
                       const std::uint64_t* __restrict ps, int lw, const BinaryCostBlend b, Count n,
                       std::uint8_t* __restrict c) {
  for (int d = 0; d < n; ++d) {
    const int hl = __builtin_popcountll(l ^ pl[d]);
    const int ha = __builtin_popcountll(a ^ pa[d]);
    const std::uint32_t hs = static_cast<std::uint32_t>(__builtin_popcountll(s ^ ps[d]));
    c[d] = fusedBinaryCost(combinedCost(hl, ha, lw), hs, b);
  }
}

#if defined(__AVX512F__) && defined(__AVX512VPOPCNTDQ__) && defined(__AVX512BW__)
// 32 costs, for x86 with AVX-512 popcounts (GCC vectorised the loop above in 256-bit halves with
// a mix of lane widths, 29 ms for the 1280x1024 x 101 volume; this takes 16): the popcounts in
// 64-bit lanes, their low halves joined into 32-bit lanes in order (vpermt2d), the blends in
// 16 x 32-bit lanes, the same integer formulas as combinedCost and fusedBinaryCost.
typedef std::uint32_t v16u32 __attribute__((vector_size(64)));
typedef std::uint8_t v16u8 __attribute__((vector_size(16)));
inline void pixelCosts(std::uint64_t l, std::uint64_t a, std::uint64_t s,
                       const std::uint64_t* __restrict pl, const std::uint64_t* __restrict pa,
                       const std::uint64_t* __restrict ps, int lw, const BinaryCostBlend b,
                       DisparityBlock, std::uint8_t* __restrict c) {
  static_assert(kDisparityBlock == 32, "two 16-lane halves per block");
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  // The 16 Hamming distances of v to p[16 k] .. p[16 k + 15].
  const auto counts = [&](std::uint64_t v, const std::uint64_t* p, int k) {
    const __m512i vv = _mm512_set1_epi64(static_cast<long long>(v));
    const __m512i lo = _mm512_popcnt_epi64(_mm512_xor_si512(vv, _mm512_loadu_si512(p + 16 * k)));
    const __m512i hi =
        _mm512_popcnt_epi64(_mm512_xor_si512(vv, _mm512_loadu_si512(p + 16 * k + 8)));
    return reinterpret_cast<v16u32>(_mm512_permutex2var_epi32(lo, even, hi));
  };
  const std::uint32_t wl = static_cast<std::uint32_t>(lw), wa = 256u - wl;
  for (int k = 0; k < 2; ++k) {
    const v16u32 x = wl * counts(l, pl, k) + wa * counts(a, pa, k);
    const v16u32 cost = ((x << 8) - x) >> 14;  // combinedCost: x * 255 / 16384
    v16u32 v = (b.descriptor_factor * cost + b.second_factor * counts(s, ps, k) + 32768u) >> 16;
    v = v < 254u ? v : 254u;
    const v16u8 bytes = __builtin_convertvector(v, v16u8);
    std::memcpy(c + 16 * k, &bytes, sizeof bytes);
  }
}
#endif

}  // namespace

void fusedPrematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                        const DescriptorImage& other_local, const DescriptorImage& other_area,
                        const DescriptorImage& ref_second, const DescriptorImage& other_second,
                        int second_bits, double second_weight, int max_disparity,
                        double local_weight, bool rgb_is_left, CostVolume& v, int row_step) {
  if (row_step < 1) throw std::invalid_argument("fusedPrematchCosts: row_step < 1");
  const DescriptorImage* const inputs[6] = {&ref_local,  &ref_area,   &other_local,
                                            &other_area, &ref_second, &other_second};
  const BinaryCostBlend blend =
      prepareFusedPrematchCosts(inputs, second_bits, second_weight, max_disparity, v);
  const int w = v.width, nd = v.disparities;
  const int weight = quantizedLocalWeight(local_weight);
  cv::parallel_for_(cv::Range(0, (v.height + row_step - 1) / row_step), [&](const cv::Range& rows) {
    // Local copies: through the lambda's references the compiler must assume that the stores of
    // the costs (uint8, which may alias anything) change them, and the loop would not vectorise.
    const BinaryCostBlend b = blend;
    const int lw = weight;
    // The other view's rows, reversed when the match runs backwards (rgb_is_left).
    std::vector<std::uint64_t> rev_l, rev_a, rev_s;
    if (rgb_is_left) {
      rev_l.resize(static_cast<std::size_t>(w));
      rev_a.resize(static_cast<std::size_t>(w));
      rev_s.resize(static_cast<std::size_t>(w));
    }
    for (int i = rows.start; i < rows.end; ++i) {
      const int y = i * row_step;
      const std::size_t row = static_cast<std::size_t>(y) * w;
      const std::uint64_t* rl = ref_local.bits.data() + row;
      const std::uint64_t* ra = ref_area.bits.data() + row;
      const std::uint64_t* rs = ref_second.bits.data() + row;
      const std::uint64_t* ol = other_local.bits.data() + row;
      const std::uint64_t* oa = other_area.bits.data() + row;
      const std::uint64_t* os = other_second.bits.data() + row;
      if (rgb_is_left) {
        std::reverse_copy(ol, ol + w, rev_l.begin());
        std::reverse_copy(oa, oa + w, rev_a.begin());
        std::reverse_copy(os, os + w, rev_s.begin());
        ol = rev_l.data();
        oa = rev_a.data();
        os = rev_s.data();
      }
      for (int x = 0; x < w; ++x) {
        // Only disparities whose match lies inside the other image; the rest keep kMaxCost.
        const int last = std::min(nd - 1, rgb_is_left ? x : w - 1 - x);
        // __restrict: uint8 pointers may alias anything, which would stop the vectoriser.
        std::uint8_t* __restrict c = v.at(x, y);
        std::fill(c + last + 1, c + nd, static_cast<std::uint8_t>(CostVolume::kMaxCost));
        // Match of disparity d: index base + d of the (possibly reversed) other row.
        const int base = rgb_is_left ? w - 1 - x : x;
        const std::uint64_t* __restrict pl = ol + base;
        const std::uint64_t* __restrict pa = oa + base;
        const std::uint64_t* __restrict ps = os + base;
        const std::uint64_t l = rl[x], a = ra[x], s = rs[x];
        inDisparityBlocks(last + 1, [&](int first, auto n) {
          pixelCosts(l, a, s, pl + first, pa + first, ps + first, lw, b, n, c + first);
        });
      }
    }
  });
}

}  // namespace msstereo
