#version 450
// medianFilter (host/preprocess/enhance_image.cpp): invocation k writes bytes 4k..4k+3 of an
// 8-bit image with pc.channels interleaved channels and a pc.ksize x pc.ksize window (odd);
// border pixels replicated. The median is found bit by bit from the
// top, as the largest m with fewer than half of the window below it: eight branch-free counting
// passes instead of a sort, exact for 8-bit values. The 3x3 window, the common one, takes a
// 19-exchange selection network instead (no array).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };

uint srcByte(uint i) {
  return (src[i >> 2] >> (8u * (i & 3u))) & 255u;
}

void sort2(inout uint a, inout uint b) {
  const uint lo = min(a, b);
  b = max(a, b);
  a = lo;
}

uint median9(uint p0, uint p1, uint p2, uint p3, uint p4, uint p5, uint p6, uint p7, uint p8) {
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p1); sort2(p3, p4); sort2(p6, p7);
  sort2(p1, p2); sort2(p4, p5); sort2(p7, p8);
  sort2(p0, p3); sort2(p5, p8); sort2(p4, p7);
  sort2(p3, p6); sort2(p1, p4); sort2(p2, p5);
  sort2(p4, p7); sort2(p4, p2); sort2(p6, p4);
  sort2(p4, p2);
  return p4;
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  const int C = pc.channels, ksize = pc.ksize;
  const int r = ksize / 2, half_count = ksize * ksize / 2;
  uint word = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    const uint b = 4u * k + j;
    if (b >= pc.bytes) break;  // padding of the last word
    const uint pixel = b / uint(C);
    const int c = int(b - pixel * uint(C));
    const int y = int(pixel / uint(pc.width)), x = int(pixel) - y * pc.width;
    if (ksize == 3) {
      const int row = pc.width * C;
      const int a = max(y - 1, 0) * row, m = y * row, d = min(y + 1, pc.height - 1) * row;
      const int l = max(x - 1, 0) * C + c, cx = x * C + c, r3 = min(x + 1, pc.width - 1) * C + c;
      const uint med = median9(srcByte(uint(a + l)), srcByte(uint(a + cx)), srcByte(uint(a + r3)),
                               srcByte(uint(m + l)), srcByte(uint(m + cx)), srcByte(uint(m + r3)),
                               srcByte(uint(d + l)), srcByte(uint(d + cx)), srcByte(uint(d + r3)));
      word |= med << (8u * j);
      continue;
    }
    uint v[49];
    int n = 0;
    for (int dy = -r; dy <= r; ++dy) {
      const int yy = clamp(y + dy, 0, pc.height - 1);
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = clamp(x + dx, 0, pc.width - 1);
        v[n++] = srcByte(uint((yy * pc.width + xx) * C + c));
      }
    }
    uint m = 0u;
    for (uint bit = 128u; bit > 0u; bit >>= 1) {
      const uint candidate = m | bit;
      int below = 0;
      for (int i = 0; i < n; ++i) below += v[i] < candidate ? 1 : 0;
      if (below <= half_count) m = candidate;
    }
    word |= m << (8u * j);
  }
  dst[k] = word;
}
