#version 450
// parabolaInputs (host/matching/subpixel_disparity.cpp) for one tile of cost-volume rows starting
// at first_row (the tile's bytes from offset 0); the coarse map and the output cover the whole
// image. Output per pixel: (best | c_minus << 16, c0 | c_plus << 16), which is CV_16SC4's memory
// layout (best = -1 is 0xffff). Finiteness is tested on the bits, as drivers may assume no NaN in
// float comparisons; the rounding is the reference's (half away from zero via trunc, exact).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Costs { uint costs[]; };
layout(std430, binding = 1) readonly buffer Coarse { float coarse[]; };
layout(std430, binding = 2) writeonly buffer Dst { uvec2 dst[]; };

uint costByte(uint i) {
  return (costs[i >> 2] >> (8u * (i & 3u))) & 255u;
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  const uint W = uint(pc.width);
  const uint row = k / W, x = k - row * W;
  const uint p = (uint(pc.first_row) + row) * W + x;
  const float v = coarse[p];
  uvec2 r = uvec2(0xffffu | (255u << 16), 255u | (255u << 16));
  if ((floatBitsToUint(v) & 0x7f800000u) != 0x7f800000u) {
    const int D = pc.disparities;
    const uint base = k * uint(D);
    const float cv = min(max(v, -1.0), float(D) + 1.0);
    const float t = trunc(cv);
    const int rounded = int(t) + (abs(cv - t) >= 0.5 ? (cv < 0.0 ? -1 : 1) : 0);
    const int d0 = min(D - 1, max(0, rounded));
    const int lo = max(0, d0 - pc.radius), hi = min(D - 1, d0 + pc.radius);
    int best = lo;
    uint best_cost = costByte(base + uint(lo));
    for (int d = lo + 1; d <= hi; ++d) {
      const uint cd = costByte(base + uint(d));
      if (cd < best_cost) {
        best_cost = cd;
        best = d;
      }
    }
    const uint c_minus = best > 0 ? costByte(base + uint(best - 1)) : 255u;
    const uint c_plus = best < D - 1 ? costByte(base + uint(best + 1)) : 255u;
    r = uvec2(uint(best) | (c_minus << 16), best_cost | (c_plus << 16));
  }
  dst[p] = r;
}
