// Fixed bands of rows for the in-place window filters (aggregateCosts, aggregateCrossSupport):
// each band is one task, and the original rows a band needs beyond its own, which the
// neighbouring bands overwrite, are saved before any band starts.
#pragma once

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace msstereo {

struct RowBands {
  /// One band per worker thread (at most one per row): fixed, not the ranges parallel_for_ picks,
  /// so that the halos can be saved beforehand.
  explicit RowBands(int height)
      : height(height), count(std::max(1, std::min(height, cv::getNumThreads()))) {}

  /// First row of band b; band b is [start(b), start(b + 1)).
  int start(int b) const { return static_cast<int>(static_cast<long>(height) * b / count); }

  /// halo[b]: band b's original rows [start - r, start) then [end, end + r), clipped to the image,
  /// copied from `volume` (rows of `row_len` bytes).
  std::vector<std::vector<std::uint8_t>> saveHalos(const std::uint8_t* volume, std::size_t row_len,
                                                   int radius) const {
    std::vector<std::vector<std::uint8_t>> halo(count);
    for (int b = 0; b < count; ++b) {
      const int a = start(b), e = start(b + 1);
      const int above = a - std::max(0, a - radius), below = std::min(height, e + radius) - e;
      halo[b].resize((above + below) * row_len);
      if (halo[b].empty()) continue;  // one band: no halo (and memcpy must not see a null pointer)
      std::memcpy(halo[b].data(), volume + (a - above) * row_len, above * row_len);
      std::memcpy(halo[b].data() + above * row_len, volume + e * row_len, below * row_len);
    }
    return halo;
  }

  const int height, count;
};

}  // namespace msstereo
