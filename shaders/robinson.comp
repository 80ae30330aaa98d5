#version 450
// robinsonEdges (host/preprocess/robinson_edges.cpp): largest |response| of the four compass
// masks whose negatives are the other four. Two pixels per invocation, as laplace.comp.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };

int pixel(int x, int y) {
  const uint i = uint(y * pc.width + x);
  return int((src[i >> 2] >> ((i & 3u) * 8u)) & 0xffu);
}

uint robinsonAt(uint i) {
  const int y = int(i / uint(pc.width)), x = int(i % uint(pc.width));
  const int xl = max(x - 1, 0), xr = min(x + 1, pc.width - 1);
  const int y0 = max(y - 1, 0), y2 = min(y + 1, pc.height - 1);
  const int a = pixel(xl, y0), b = pixel(x, y0), c = pixel(xr, y0);
  const int d = pixel(xl, y), f = pixel(xr, y);
  const int g = pixel(xl, y2), h = pixel(x, y2), j = pixel(xr, y2);
  const int n = (a + 2 * b + c) - (g + 2 * h + j);
  const int nw = (2 * a + b + d) - (f + h + 2 * j);
  const int w = (a + 2 * d + g) - (c + 2 * f + j);
  const int sw = (d + 2 * g + h) - (b + 2 * c + f);
  return uint(max(max(abs(n), abs(nw)), max(abs(w), abs(sw))));
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  const uint n = uint(pc.width * pc.height);
  const uint lo = robinsonAt(2u * k);
  const uint hi = 2u * k + 1u < n ? robinsonAt(2u * k + 1u) : 0u;
  dst[k] = lo | (hi << 16);
}
