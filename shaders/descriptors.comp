#version 450
// computeDescriptors (host/matching/compute_descriptors.cpp): bit i = edge(p + a_i) >
// edge(p + b_i), samples clamped to the image (= the reference's replicated padding). The 64-bit
// descriptor is stored as two words, low word first: the memory layout of the host's uint64.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Edges { uint edges[]; };   // 16-bit, 2 per word
layout(std430, binding = 1) readonly buffer Pattern { ivec4 pattern[64]; };  // (ax, ay, bx, by)
layout(std430, binding = 2) writeonly buffer Dst { uvec2 dst[]; };

uint edgeAt(int x, int y) {
  const uint i = uint(clamp(y, 0, pc.height - 1) * pc.width + clamp(x, 0, pc.width - 1));
  return (edges[i >> 1] >> ((i & 1u) * 16u)) & 0xffffu;
}

void main() {
  const uint p = flatIndex();
  if (p >= pc.count) return;
  const int y = int(p / uint(pc.width)), x = int(p % uint(pc.width));
  uvec2 bits = uvec2(0u);
  for (int i = 0; i < 32; ++i) {
    const ivec4 s = pattern[i];
    bits.x |= uint(edgeAt(x + s.x, y + s.y) > edgeAt(x + s.z, y + s.w)) << i;
  }
  for (int i = 0; i < 32; ++i) {
    const ivec4 s = pattern[32 + i];
    bits.y |= uint(edgeAt(x + s.x, y + s.y) > edgeAt(x + s.z, y + s.w)) << i;
  }
  dst[p] = bits;
}
