// computeDescriptors (host/matching/compute_descriptors.cpp) as a kernel: bit i of the 64-bit
// descriptor is edge(p + a_i) > edge(p + b_i). The host pads the edge image by the pattern's reach
// with replicated borders (the reference's own rule; 8 more columns on the right so a run of 8
// never reads past a row), so samples need no clamping. Each work-item computes a run of 8
// pixels with 8-wide vector compares: one pattern pair reads 8 neighbouring pixels at once,
// which is what makes this fast on CPU devices too, without relying on their auto-vectoriser.
__kernel void descriptors(__global const ushort* padded, int width, int height, int reach,
                          __constant char4* pattern, __global ulong* dst) {
  const int x0 = get_global_id(0) * 8, y = get_global_id(1);
  if (x0 >= width || y >= height) return;
  const int pitch = width + 2 * reach + 8;
  __global const ushort* centre = padded + (size_t)(y + reach) * pitch + x0 + reach;
  ulong8 bits = (ulong8)(0);
  for (int i = 0; i < 64; ++i) {
    const char4 s = pattern[i];  // (ax, ay, bx, by)
    const ushort8 ea = vload8(0, centre + s.y * pitch + s.x);
    const ushort8 eb = vload8(0, centre + s.w * pitch + s.z);
    // A vector comparison gives -1 (all bits) for true: keep bit 0, move it to bit i.
    bits |= (convert_ulong8(as_ushort8(ea > eb)) & (ulong8)(1)) << (ulong)i;
  }
  __global ulong* out = dst + (size_t)y * width + x0;
  if (x0 + 8 <= width) {
    vstore8(bits, 0, out);
  } else {
    const ulong b[8] = {bits.s0, bits.s1, bits.s2, bits.s3, bits.s4, bits.s5, bits.s6, bits.s7};
    for (int k = 0; k < width - x0; ++k) out[k] = b[k];
  }
}
