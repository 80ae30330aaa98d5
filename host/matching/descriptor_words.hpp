// Binary descriptors built 16 bits at a time (internal to host/matching). A descriptor's 64 bits
// come from comparisons of 8- or 16-bit values; set bit by bit in the 64-bit words, every pass
// over a row widened its comparisons to 64-bit lanes, and that took most of the descriptors'
// time. So the rows are built as four 16-bit words per pixel (bits 16m .. 16m + 15 in word m),
// where a comparison and its bit stay in 16-bit lanes, and joined at the end.
#pragma once

#include <cstddef>
#include <cstdint>

namespace msstereo::detail {

/// out[x] = words[x] | words[w + x] << 16 | words[2w + x] << 32 | words[3w + x] << 48: the
/// descriptors of a row of w pixels from its four words (4 rows of w, bits 0-15 first).
inline void joinDescriptorWords(const std::uint16_t* words, int w, std::uint64_t* __restrict out) {
  const std::uint16_t* __restrict w0 = words;
  const std::uint16_t* __restrict w1 = words + w;
  const std::uint16_t* __restrict w2 = words + 2 * static_cast<std::size_t>(w);
  const std::uint16_t* __restrict w3 = words + 3 * static_cast<std::size_t>(w);
  for (int x = 0; x < w; ++x)
    out[x] = std::uint64_t{w0[x]} | std::uint64_t{w1[x]} << 16 | std::uint64_t{w2[x]} << 32 |
             std::uint64_t{w3[x]} << 48;
}

}  // namespace msstereo::detail
