#version 450
// prematchCosts (host/matching/prematch_costs.cpp) for one tile of rows starting at first_row:
// invocation k writes cost bytes 4k..4k+3 of the tile ([y][x][d], d fastest) as one word.
// Hamming distances use bitCount on the two 32-bit halves: bitCount of a 64-bit integer is not
// valid SPIR-V for Vulkan. combinedCost's division by 16384 is a shift (the sum is >= 0).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer RefLocal { uvec2 ref_local[]; };
layout(std430, binding = 1) readonly buffer RefArea { uvec2 ref_area[]; };
layout(std430, binding = 2) readonly buffer OtherLocal { uvec2 other_local[]; };
layout(std430, binding = 3) readonly buffer OtherArea { uvec2 other_area[]; };
layout(std430, binding = 4) writeonly buffer Dst { uint dst[]; };

uint hamming(uvec2 a, uvec2 b) {
  const uvec2 v = a ^ b;
  return uint(bitCount(v.x) + bitCount(v.y));
}

uint costAt(uint byte_in_tile) {
  if (byte_in_tile >= pc.bytes) return 0u;  // padding of the last word
  const uint D = uint(pc.disparities), W = uint(pc.width);
  const uint pixel_in_tile = byte_in_tile / D;
  const int d = int(byte_in_tile - pixel_in_tile * D);
  const uint row = pixel_in_tile / W;
  const int x = int(pixel_in_tile - row * W);
  const int xo = pc.rgb_is_left != 0 ? x - d : x + d;
  if (xo < 0 || xo >= pc.width) return 255u;  // CostVolume::kMaxCost
  const uint p = (uint(pc.first_row) + row) * W;
  const uint l = hamming(ref_local[p + uint(x)], other_local[p + uint(xo)]);
  const uint a = hamming(ref_area[p + uint(x)], other_area[p + uint(xo)]);
  return ((uint(pc.weight) * l + uint(256 - pc.weight) * a) * 255u) >> 14;
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  // The tile's byte count need not be a multiple of 4: the last word is padded.
  uint word = 0u;
  for (uint j = 0u; j < 4u; ++j) word |= costAt(4u * k + j) << (8u * j);
  dst[k] = word;
}
