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

class RowBands {
 public:
  /// One band per worker thread (at most one per row): fixed, not the ranges parallel_for_ picks,
  /// so that the halos can be saved beforehand.
  explicit RowBands(int height)
      : height(height), count(std::max(1, std::min(height, cv::getNumThreads()))) {}

  /// First row of band b; band b is [start(b), start(b + 1)).
  int start(int b) const { return static_cast<int>(static_cast<long>(height) * b / count); }

  /// For a filter in place: saves band b's original rows [start - r, start) then [end, end + r),
  /// clipped to the image, from `volume` (rows of `row_len` bytes), before any band writes.
  void saveHalos(const std::uint8_t* volume, std::size_t row_len, int radius) {
    row_len_ = row_len;
    radius_ = radius;
    halo_.assign(count, {});
    for (int b = 0; b < count; ++b) {
      const int a = start(b), e = start(b + 1);
      const int above = a - std::max(0, a - radius), below = std::min(height, e + radius) - e;
      halo_[b].resize((above + below) * row_len);
      if (halo_[b].empty()) continue;  // one band: no halo (and memcpy must not see a null pointer)
      std::memcpy(halo_[b].data(), volume + (a - above) * row_len, above * row_len);
      std::memcpy(halo_[b].data() + above * row_len, volume + e * row_len, below * row_len);
    }
  }

  /// The original costs of row y for band b (start - r <= y < end + r): a saved halo row, or row y
  /// of `input` (the input volume; in place, band b's own rows are still original when read).
  const std::uint8_t* original(int b, int y, const std::uint8_t* input, std::size_t row_len) const {
    const int a = start(b), e = start(b + 1);
    if (halo_.empty() || (y >= a && y < e)) return input + static_cast<std::size_t>(y) * row_len;
    const int above = a - std::max(0, a - radius_);
    const int k = y < a ? y - (a - above) : above + y - e;
    return halo_[b].data() + static_cast<std::size_t>(k) * row_len_;
  }

  const int height, count;

 private:
  std::vector<std::vector<std::uint8_t>> halo_;
  std::size_t row_len_ = 0;
  int radius_ = 0;
};

}  // namespace msstereo
