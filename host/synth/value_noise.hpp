// Deterministic procedural noise for the synthetic scene (internal to host/synth).
#pragma once

#include <cmath>
#include <cstdint>

namespace msstereo::synth {

// Integer hashing instead of a permutation table: no state to seed, identical on every platform.
inline std::uint32_t mixBits(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

inline std::uint32_t hashCell(std::int32_t ix, std::int32_t iy, std::uint32_t seed) {
  return mixBits(static_cast<std::uint32_t>(ix) * 0x8da6b343u ^
                 mixBits(static_cast<std::uint32_t>(iy) * 0xd8163841u ^ seed));
}

/// Uniform value in [0, 1) from a hash.
inline float unitFromHash(std::uint32_t h) {
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

/// 2-D value noise in [0, 1] with unit lattice spacing, C1-smooth.
inline float valueNoise(float x, float y, std::uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = unitFromHash(hashCell(ix, iy, seed));
  const float b = unitFromHash(hashCell(ix + 1, iy, seed));
  const float c = unitFromHash(hashCell(ix, iy + 1, seed));
  const float d = unitFromHash(hashCell(ix + 1, iy + 1, seed));
  const float top = a + (b - a) * tx;
  const float bottom = c + (d - c) * tx;
  return top + (bottom - top) * ty;
}

/// Fractal sum of `octaves` value-noise layers starting at `frequency` (cycles per unit), in
/// [0, 1]. Layers whose cells would be smaller than about two `footprint`s (the size of one
/// pixel on the surface) fade to their mean: without that, the two cameras would see different
/// aliasing of the same surface and the texture would stop being matchable.
inline float fractalNoise(float x, float y, float frequency, int octaves, float footprint,
                          std::uint32_t seed) {
  float sum = 0.0f, norm = 0.0f, amp = 1.0f;
  for (int k = 0; k < octaves; ++k) {
    const float cell = 1.0f / frequency;
    float w = cell / footprint - 1.0f;
    w = w < 0.0f ? 0.0f : (w > 1.0f ? 1.0f : w);
    const float n =
        w > 0.0f ? valueNoise(x * frequency, y * frequency, seed + 0x9e3779b9u * k) : 0.5f;
    sum += amp * (w * n + (1.0f - w) * 0.5f);
    norm += amp;
    amp *= 0.55f;
    frequency *= 2.0f;
  }
  return sum / norm;
}

/// Small deterministic generator for the scene layout (std distributions differ between
/// standard libraries, which would make the "same seed, same images" promise platform-bound).
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

}  // namespace msstereo::synth
