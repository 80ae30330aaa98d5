// prematchCosts (host/matching/prematch_costs.cpp) and fusedPrematchCosts
// (host/matching/fused_prematch_costs.cpp) as kernels: one work-item per pixel writes its
// disparities 0..D-1, the [y][x][d] layout's contiguous run. The run is split at the last
// disparity whose match is inside the other image (as the reference does), so the loops have no
// per-element branch; combinedCost's division by 16384 is a
// shift (the sum is never negative, so both round the same way). The volume may be produced in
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

// One pixel's disparities, shared by both kernels: `fused` is a constant at each call, so the
// compiler drops the second cost from the plain kernel after inlining. The other view's pixel of
// disparity d is at x - d (rgb_is_left) or x + d, i.e. at o + sign * d with o = p + x.
inline void prematch_pixel(__global const ulong* ref_local, __global const ulong* ref_area,
                           __global const ulong* other_local, __global const ulong* other_area,
                           __global const ulong* ref_second, __global const ulong* other_second,
                           int fused, uint df, uint sf, int width, int disparities, int weight,
                           int rgb_is_left, size_t p, int x, __global uchar* out) {
  const ulong l = ref_local[p + x], a = ref_area[p + x];
  const ulong s = fused ? ref_second[p + x] : 0;
  const int last = min(disparities - 1, rgb_is_left ? x : width - 1 - x);
  const int wl = weight * 255, wa = (256 - weight) * 255;
  const uint8 wl8 = (uint8)(wl), wa8 = (uint8)(wa);
  // Eight disparities at a time with vector popcounts, then the remainder one by one.
  int d = 0;
  if (rgb_is_left) {
    // Disparities d..d+7 read other[x-d-7 .. x-d] reversed.
    for (; d + 7 <= last; d += 8) {
      const ulong8 ol = vload8(0, other_local + p + x - d - 7).s76543210;
      const ulong8 oa = vload8(0, other_area + p + x - d - 7).s76543210;
      const uint8 c = (wl8 * convert_uint8(popcount8(ol ^ (ulong8)(l))) +
                       wa8 * convert_uint8(popcount8(oa ^ (ulong8)(a)))) >> 14;
      if (fused)
        vstore8(convert_uchar8(fused8(
                    c, popcount8(vload8(0, other_second + p + x - d - 7).s76543210 ^ (ulong8)(s)),
                    df, sf)),
                0, out + d);
      else
        vstore8(convert_uchar8(c), 0, out + d);
    }
    for (; d <= last; ++d) {
      const size_t o = p + x - d;
      const uint c = (wl * (int)popcount(l ^ other_local[o]) +
                      wa * (int)popcount(a ^ other_area[o])) >> 14;
      out[d] = fused ? fused1(c, (uint)popcount(s ^ other_second[o]), df, sf) : (uchar)c;
    }
  } else {
    for (; d + 7 <= last; d += 8) {
      const ulong8 ol = vload8(0, other_local + p + x + d);
      const ulong8 oa = vload8(0, other_area + p + x + d);
      const uint8 c = (wl8 * convert_uint8(popcount8(ol ^ (ulong8)(l))) +
                       wa8 * convert_uint8(popcount8(oa ^ (ulong8)(a)))) >> 14;
      if (fused)
        vstore8(convert_uchar8(fused8(
                    c, popcount8(vload8(0, other_second + p + x + d) ^ (ulong8)(s)), df, sf)),
                0, out + d);
      else
        vstore8(convert_uchar8(c), 0, out + d);
    }
    for (; d <= last; ++d) {
      const size_t o = p + x + d;
      const uint c = (wl * (int)popcount(l ^ other_local[o]) +
                      wa * (int)popcount(a ^ other_area[o])) >> 14;
      out[d] = fused ? fused1(c, (uint)popcount(s ^ other_second[o]), df, sf) : (uchar)c;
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
