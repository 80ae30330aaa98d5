// 64 lanes of bytes (GCC/Clang vector extensions: one AVX-512 register, two AVX2 registers, four
// NEON registers) and the few operations on them that the per-pixel scans of a cost volume need
// (superpixelDisparity, pixelWinners): loads, minima, the least lane, lane masks as bits.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__AVX2__) || defined(__AVX512BW__)
#include <immintrin.h>
#endif

namespace msstereo {
namespace byte_lanes {

typedef std::uint8_t vbytes __attribute__((vector_size(64)));
constexpr int kLanes = 64;

inline vbytes loadBytes(const std::uint8_t* p) {
  vbytes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline vbytes vmin(vbytes a, vbytes b) {
  return a < b ? a : b;
}

// The smallest lane, by halving (in registers: halves taken by shuffles, not through memory,
// whose narrower reloads of a wide store stall).
inline int hmin(vbytes m) {
  typedef std::uint8_t v32 __attribute__((vector_size(32)));
  typedef std::uint8_t v16 __attribute__((vector_size(16)));
  const v32 lo =
      __builtin_shufflevector(m, m, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17,
                              18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31);
  const v32 hi =
      __builtin_shufflevector(m, m, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47,
                              48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63);
  const v32 q = lo < hi ? lo : hi;
  const v16 a0 =
      __builtin_shufflevector(q, q, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const v16 a1 =
      __builtin_shufflevector(q, q, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31);
  v16 a = a0 < a1 ? a0 : a1;
  auto step = [](v16 v, v16 w) { return v < w ? v : w; };
  a = step(a, __builtin_shufflevector(a, a, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  a = step(a, __builtin_shufflevector(a, a, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11));
  a = step(a, __builtin_shufflevector(a, a, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13));
  a = step(a, __builtin_shufflevector(a, a, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
  return a[0];
}

// Bit i set where lane i is all ones (the lanes of a comparison are 0 or 0xFF).
inline std::uint64_t laneBits(vbytes v) {
#if defined(__AVX512BW__)
  __m512i m;
  std::memcpy(&m, &v, sizeof m);
  return static_cast<std::uint64_t>(_mm512_movepi8_mask(m));
#elif defined(__AVX2__)
  __m256i lo, hi;
  std::memcpy(&lo, &v, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&v) + 32, sizeof hi);
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(lo)) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm256_movemask_epi8(hi))) << 32);
#else
  // Portable: each 64-bit word's eight 0/1 bytes gathered into its top byte by one multiply (the
  // eight partial products land on distinct bits, so nothing carries).
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "lane order of the words");
  std::uint64_t words[8];
  std::memcpy(words, &v, sizeof words);
  std::uint64_t bits = 0;
  for (int w = 0; w < 8; ++w)
    bits |= (((words[w] & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56) << (8 * w);
  return bits;
#endif
}

inline void storeBytes(std::uint8_t* p, vbytes v) {
  std::memcpy(p, &v, sizeof v);
}

}  // namespace byte_lanes
}  // namespace msstereo
