#version 450
// laplaceEdges (host/preprocess/laplace_edges.cpp): |4-neighbour Laplacian|, replicated border.
// Invocation k writes the 16-bit results of flat pixels 2k and 2k+1 as one word.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint src[]; };  // 8-bit pixels, 4 per word
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };  // 16-bit edges, 2 per word

int pixel(int x, int y) {
  const uint i = uint(y * pc.width + x);
  return int((src[i >> 2] >> ((i & 3u) * 8u)) & 0xffu);
}

uint laplaceAt(uint i) {
  const int y = int(i / uint(pc.width)), x = int(i % uint(pc.width));
  const int xl = max(x - 1, 0), xr = min(x + 1, pc.width - 1);
  const int yu = max(y - 1, 0), yd = min(y + 1, pc.height - 1);
  const int v = pixel(x, yu) + pixel(x, yd) + pixel(xl, y) + pixel(xr, y) - 4 * pixel(x, y);
  return uint(abs(v));
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  const uint n = uint(pc.width * pc.height);
  const uint lo = laplaceAt(2u * k);
  const uint hi = 2u * k + 1u < n ? laplaceAt(2u * k + 1u) : 0u;
  dst[k] = lo | (hi << 16);
}
