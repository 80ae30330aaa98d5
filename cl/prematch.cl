// prematchCosts (host/matching/prematch_costs.cpp) and fusedPrematchCosts
// (host/matching/fused_prematch_costs.cpp) as kernels: one work-item per pixel writes its
// disparities 0..D-1, the [y][x][d] layout's contiguous run. The run is split at the last
// disparity whose match is inside the other image (as the reference does), so the loops have no
// per-element branch, and computed in groups of eight, the last group overlapping the one before
// instead of a scalar tail (measured on PoCL at 1280x1024 x 101: 45.6 -> 41.2 ms); combinedCost's
// division by 16384 is a shift (the sum is never negative, so both round the same way). The volume may be produced in
// tiles of rows starting at first_row when a device cannot allocate all of it at once.
// Bit counts of eight 64-bit words, SWAR style (equal to popcount): PoCL's x86 targets without
// VPOPCNTDQ split a vector popcount into 128-bit pieces, which costs more than this.
ulong8 popcount8(ulong8 v) {
  v = v - ((v >> 1) & (ulong8)(0x5555555555555555UL));
  v = (v & (ulong8)(0x3333333333333333UL)) + ((v >> 2) & (ulong8)(0x3333333333333333UL));
  v = (v + (v >> 4)) & (ulong8)(0x0f0f0f0f0f0f0f0fUL);
  return (v * (ulong8)(0x0101010101010101UL)) >> 56;
}

// fusedBinaryCost (include/msstereo/matching.hpp) of descriptor costs c and second-cost Hamming
// distances h: min(254, (df * c + sf * h + 2^15) >> 16), in 32-bit lanes as the reference
// computes it (the sum stays below 2^31: c <= 255, h <= 64, df <= 2^16, sf <= 2^24).
uint8 fused8(uint8 c, ulong8 h, uint df, uint sf) {
  return min(((uint8)(df) * c + (uint8)(sf) * convert_uint8(h) + (uint8)(32768u)) >> 16,
             (uint8)(254u));
}
uchar fused1(uint c, uint h, uint df, uint sf) {
  return (uchar)min((df * c + sf * h + 32768u) >> 16, 254u);
}

// Disparities d..d+7 of one pixel into out[d..d+7], from the other view's descriptors of those
// disparities (ol, oa, os; os unused unless fused).
inline void prematch_group8(ulong8 ol, ulong8 oa, ulong8 os, ulong l, ulong a, ulong s, int fused,
                            uint df, uint sf, uint8 wl8, uint8 wa8, int d, __global uchar* out) {
  const uint8 c = (wl8 * convert_uint8(popcount8(ol ^ (ulong8)(l))) +
                   wa8 * convert_uint8(popcount8(oa ^ (ulong8)(a)))) >> 14;
  if (fused)
    vstore8(convert_uchar8(fused8(c, popcount8(os ^ (ulong8)(s)), df, sf)), 0, out + d);
  else
    vstore8(convert_uchar8(c), 0, out + d);
}

// One pixel's disparities, shared by both kernels: `fused` is a constant at each call, so the
// compiler drops the second cost from the plain kernel after inlining. Groups of eight; the last
// group ends at the last disparity and overlaps the one before (it rewrites a few costs with the
// same values), so only a pixel with fewer than eight matches goes one by one.
inline void prematch_pixel(__global const ulong* ref_local, __global const ulong* ref_area,
                           __global const ulong* other_local, __global const ulong* other_area,
                           __global const ulong* ref_second, __global const ulong* other_second,
                           int fused, uint df, uint sf, int width, int disparities, int weight,
                           int rgb_is_left, size_t p, int x, __global uchar* out) {
  const ulong l = ref_local[p + x], a = ref_area[p + x];
  const ulong s = fused ? ref_second[p + x] : 0;
  const int last = min(disparities - 1, rgb_is_left ? x : width - 1 - x);
  const int wl = weight * 255, wa = (256 - weight) * 255;
  const size_t o = p + x;
  const uint8 wl8 = (uint8)(wl), wa8 = (uint8)(wa);
  // Groups of eight, the last one ending at `last`; a separate loop per side, so that the side is
  // not a branch inside the loop.
  if (last >= 7 && rgb_is_left) {
    for (int d = 0;; d += 8) {
      const int e = min(d, last - 7);  // disparities e..e+7 read other[o-e-7 .. o-e] reversed
      prematch_group8(vload8(0, other_local + o - e - 7).s76543210,
                      vload8(0, other_area + o - e - 7).s76543210,
                      fused ? vload8(0, other_second + o - e - 7).s76543210 : (ulong8)(0), l, a,
                      s, fused, df, sf, wl8, wa8, e, out);
      if (e == last - 7) break;
    }
  } else if (last >= 7) {
    for (int d = 0;; d += 8) {
      const int e = min(d, last - 7);
      prematch_group8(vload8(0, other_local + o + e), vload8(0, other_area + o + e),
                      fused ? vload8(0, other_second + o + e) : (ulong8)(0), l, a, s, fused, df,
                      sf, wl8, wa8, e, out);
      if (e == last - 7) break;
    }
  } else {
    for (int d = 0; d <= last; ++d) {
      const size_t m = rgb_is_left ? o - d : o + d;
      const uint c = (wl * (int)popcount(l ^ other_local[m]) +
                      wa * (int)popcount(a ^ other_area[m])) >> 14;
      out[d] = fused ? fused1(c, (uint)popcount(s ^ other_second[m]), df, sf) : (uchar)c;
    }
  }
  for (int d = last + 1; d < disparities; ++d) out[d] = 255;  // CostVolume::kMaxCost: outside
}

__kernel void prematch(__global const ulong* ref_local, __global const ulong* ref_area,
                       __global const ulong* other_local, __global const ulong* other_area,
                       int width, int disparities, int weight, int rgb_is_left, int first_row,
                       __global uchar* dst) {
  const int x = get_global_id(0);
  const int row = get_global_id(1);
  if (x >= width) return;  // the global size is rounded up to whole work-groups
  prematch_pixel(ref_local, ref_area, other_local, other_area, 0, 0, 0, 0u, 0u, width,
                 disparities, weight, rgb_is_left, (size_t)(first_row + row) * width, x,
                 dst + ((size_t)row * width + x) * disparities);
}

// The descriptor cost with the second binary cost blended in (df, sf: binaryCostBlend's
// descriptor_factor and second_factor), bit for bit prematch followed by fuseBinaryCosts.
__kernel void fused_prematch(__global const ulong* ref_local, __global const ulong* ref_area,
                             __global const ulong* other_local, __global const ulong* other_area,
                             __global const ulong* ref_second, __global const ulong* other_second,
                             uint df, uint sf, int width, int disparities, int weight,
                             int rgb_is_left, int first_row, __global uchar* dst) {
  const int x = get_global_id(0);
  const int row = get_global_id(1);
  if (x >= width) return;
  prematch_pixel(ref_local, ref_area, other_local, other_area, ref_second, other_second, 1, df,
                 sf, width, disparities, weight, rgb_is_left, (size_t)(first_row + row) * width, x,
                 dst + ((size_t)row * width + x) * disparities);
}
