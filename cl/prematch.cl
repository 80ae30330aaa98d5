// prematchCosts (host/matching/prematch_costs.cpp) as a kernel: one work-item per pixel writes its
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

__kernel void prematch(__global const ulong* ref_local, __global const ulong* ref_area,
                       __global const ulong* other_local, __global const ulong* other_area,
                       int width, int disparities, int weight, int rgb_is_left, int first_row,
                       __global uchar* dst) {
  const int x = get_global_id(0);
  const int row = get_global_id(1);
  if (x >= width) return;  // the global size is rounded up to whole work-groups
  const size_t p = (size_t)(first_row + row) * width;
  const ulong l = ref_local[p + x], a = ref_area[p + x];
  __global uchar* out = dst + ((size_t)row * width + x) * disparities;
  const int last = min(disparities - 1, rgb_is_left ? x : width - 1 - x);
  const int wl = weight * 255, wa = (256 - weight) * 255;
  const ulong8 wl8 = (ulong8)(wl), wa8 = (ulong8)(wa);
  // Eight disparities at a time with vector popcounts, then the remainder one by one.
  int d = 0;
  if (rgb_is_left) {
    // Disparities d..d+7 read other[x-d-7 .. x-d] reversed.
    for (; d + 7 <= last; d += 8) {
      const ulong8 ol = vload8(0, other_local + p + x - d - 7).s76543210;
      const ulong8 oa = vload8(0, other_area + p + x - d - 7).s76543210;
      const ulong8 c = (wl8 * popcount8(ol ^ (ulong8)(l)) + wa8 * popcount8(oa ^ (ulong8)(a))) >> 14;
      vstore8(convert_uchar8(c), 0, out + d);
    }
    for (; d <= last; ++d)
      out[d] = (uchar)((wl * (int)popcount(l ^ other_local[p + x - d]) +
                        wa * (int)popcount(a ^ other_area[p + x - d])) >> 14);
  } else {
    for (; d + 7 <= last; d += 8) {
      const ulong8 ol = vload8(0, other_local + p + x + d);
      const ulong8 oa = vload8(0, other_area + p + x + d);
      const ulong8 c = (wl8 * popcount8(ol ^ (ulong8)(l)) + wa8 * popcount8(oa ^ (ulong8)(a))) >> 14;
      vstore8(convert_uchar8(c), 0, out + d);
    }
    for (; d <= last; ++d)
      out[d] = (uchar)((wl * (int)popcount(l ^ other_local[p + x + d]) +
                        wa * (int)popcount(a ^ other_area[p + x + d])) >> 14);
  }
  for (int d = last + 1; d < disparities; ++d) out[d] = 255;  // CostVolume::kMaxCost: outside
}
