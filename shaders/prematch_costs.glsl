// prematchCosts (host/matching/prematch_costs.cpp) for one tile of rows starting at first_row,
// the body of prematch.comp and, with FUSED defined, of fused_prematch.comp (fusedPrematchCosts:
// the second binary cost blended in as fusedBinaryCost does). Invocation k writes cost bytes
// 16k..16k+15 of the tile ([y][x][d], d fastest) as four words.
// The byte's pixel and disparity are divided out once per invocation and then stepped: integer
// division does not vectorise on CPU drivers such as lavapipe, and was most of the time when it
// ran for every byte. Hamming distances use bitCount on the two 32-bit halves: bitCount of a
// 64-bit integer is not valid SPIR-V for Vulkan. combinedCost's division by 16384 is a shift
// (the sum is never negative).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer RefLocal { uvec2 ref_local[]; };
layout(std430, binding = 1) readonly buffer RefArea { uvec2 ref_area[]; };
layout(std430, binding = 2) readonly buffer OtherLocal { uvec2 other_local[]; };
layout(std430, binding = 3) readonly buffer OtherArea { uvec2 other_area[]; };
#ifdef FUSED
layout(std430, binding = 4) readonly buffer RefSecond { uvec2 ref_second[]; };
layout(std430, binding = 5) readonly buffer OtherSecond { uvec2 other_second[]; };
layout(std430, binding = 6) writeonly buffer Dst { uint dst[]; };
#else
layout(std430, binding = 4) writeonly buffer Dst { uint dst[]; };
#endif

uint hamming(uvec2 a, uvec2 b) {
  const uvec2 v = a ^ b;
  return uint(bitCount(v.x) + bitCount(v.y));
}

void main() {
  const uint k = flatIndex();
  if (k >= pc.count) return;
  const uint D = uint(pc.disparities), W = uint(pc.width);
  uint b = 16u * k;
  const uint pixel_in_tile = b / D;
  uint d = b - pixel_in_tile * D;
  uint row = pixel_in_tile / W;
  uint x = pixel_in_tile - row * W;
  const uint wl = uint(pc.weight) * 255u, wa = uint(256 - pc.weight) * 255u;
  // The reference pixel's descriptors, read again only when the byte run reaches the next pixel:
  // every storage-buffer read is a gather on CPU drivers.
  uint p = (uint(pc.first_row) + row) * W;
  uvec2 rl = ref_local[p + x], ra = ref_area[p + x];
#ifdef FUSED
  uvec2 rs = ref_second[p + x];
#endif
  // The host pads the buffer to whole groups of four words; bytes past the tile stay 0.
  for (uint w = 0u; w < 4u; ++w) {
    uint word = 0u;
    for (uint j = 0u; j < 4u; ++j, ++b) {
      uint cost = 0u;
      if (b < pc.bytes) {
        const int xo = pc.rgb_is_left != 0 ? int(x) - int(d) : int(x + d);
        cost = 255u;  // CostVolume::kMaxCost: the match lies outside the other image
        if (xo >= 0 && xo < pc.width) {
          const uint l = hamming(rl, other_local[p + uint(xo)]);
          const uint a = hamming(ra, other_area[p + uint(xo)]);
          cost = (wl * l + wa * a) >> 14;
#ifdef FUSED
          // fusedBinaryCost: below 2^31 (cost <= 255, h <= 64), so 32-bit words do not wrap.
          const uint h = hamming(rs, other_second[p + uint(xo)]);
          cost = min((pc.descriptor_factor * cost + pc.second_factor * h + 32768u) >> 16, 254u);
#endif
        }
      }
      word |= cost << (8u * j);
      if (++d == D) {
        d = 0u;
        if (++x == W) {
          x = 0u;
          ++row;
          p += W;
        }
        // The next pixel (none past the tile's last byte: its reads would leave the buffers).
        if (b + 1u < pc.bytes) {
          rl = ref_local[p + x];
          ra = ref_area[p + x];
#ifdef FUSED
          rs = ref_second[p + x];
#endif
        }
      }
    }
    dst[4u * k + w] = word;
  }
}
