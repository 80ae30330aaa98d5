#version 450
// medianFilter (host/preprocess/enhance_image.cpp): invocation k writes bytes 4k..4k+3 of an
// 8-bit image with pc.channels interleaved channels and a pc.ksize x pc.ksize window (odd);
// border pixels replicated. The median is found bit by bit from the
// top, as the largest m with fewer than half of the window below it: eight branch-free counting
// passes instead of a sort, exact for 8-bit values.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };

uint srcByte(uint i) {
  return (src[i >> 2] >> (8u * (i & 3u))) & 255u;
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
