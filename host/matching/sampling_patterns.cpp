// The fixed sampling patterns of the two binary descriptors. The paper fixes only their
// character (local: concentrated at the centre; area: wider spread) and length (64 bit). We draw
// the pairs once from a Gaussian with a fixed-seed generator of our own (splitmix64 + Box-Muller),
// so the patterns do not depend on the standard library and are documented by this code.
#include <cmath>
#include <cstdint>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double uniform01(std::uint64_t& state) {
  return (static_cast<double>(splitmix64(state) >> 11) + 0.5) / 9007199254740992.0;
}

int gaussianOffset(std::uint64_t& state, double sigma, int radius) {
  const double u1 = uniform01(state), u2 = uniform01(state);
  const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  const long v = std::lround(g * sigma);
  return static_cast<int>(std::max<long>(-radius, std::min<long>(radius, v)));
}

SamplingPattern drawPattern(int radius, double sigma, std::uint64_t seed) {
  if (radius < 1 || radius > 127) throw std::invalid_argument("pattern radius must be 1..127");
  SamplingPattern pattern{};
  std::uint64_t state = seed;
  for (auto& pair : pattern) {
    do {
      pair.ax = static_cast<std::int8_t>(gaussianOffset(state, sigma, radius));
      pair.ay = static_cast<std::int8_t>(gaussianOffset(state, sigma, radius));
      pair.bx = static_cast<std::int8_t>(gaussianOffset(state, sigma, radius));
      pair.by = static_cast<std::int8_t>(gaussianOffset(state, sigma, radius));
    } while (pair.ax == pair.bx && pair.ay == pair.by);
  }
  return pattern;
}

}  // namespace

SamplingPattern localPattern(int radius, double sigma) {
  return drawPattern(radius, sigma, 0x4C4F43414CULL /* "LOCAL" */);
}

SamplingPattern areaPattern(int radius, double sigma) {
  return drawPattern(radius, sigma, 0x41524541ULL /* "AREA" */);
}

}  // namespace msstereo
