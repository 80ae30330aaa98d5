// Second matching cost, fused into the descriptor volume before aggregation: the Hamming
// distance of two binary descriptor images (census, self-similarity), scaled to the 0..255 cost
// scale and blended with weight w:
//   c' = min(254, round(((256 - W) * c + W * 255 * h / bits) / 256)),   W = round(w * 256)
// in 16.16 fixed point, so every machine (x86, aarch64) gives the same bits. 254 caps a match
// inside the NIR image below kMaxCost, which stays "outside the NIR image".
//
// Speed: the popcounts of one pixel's disparities go to a small array first, then the blend
// runs over them in 32-bit lanes (vectorised); the volume is read and written once.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {

BinaryCostBlend binaryCostBlend(double weight, int bits) {
  if (bits < 1 || bits > 64) throw std::invalid_argument("binaryCostBlend: bits must be 1..64");
  BinaryCostBlend b;
  const int w = static_cast<int>(std::lround(std::min(1.0, std::max(0.0, weight)) * 256.0));
  b.descriptor_factor = static_cast<std::uint32_t>(256 - w) * 256u;
  b.second_factor = static_cast<std::uint32_t>(std::lround(w * 255.0 * 256.0 / bits));
  return b;
}

void fuseBinaryCosts(const DescriptorImage& ref, const DescriptorImage& other, int bits,
                     double weight, bool rgb_is_left, CostVolume& costs) {
  if (ref.width != costs.width || ref.height != costs.height || other.width != costs.width ||
      other.height != costs.height)
    throw std::invalid_argument(
        "fuseBinaryCosts: descriptor images and cost volume differ in size");
  const BinaryCostBlend blend = binaryCostBlend(weight, bits);
  const int w = costs.width, nd = costs.disparities;
  cv::parallel_for_(cv::Range(0, costs.height), [&](const cv::Range& rows) {
    std::vector<std::uint8_t> hamming(static_cast<std::size_t>(nd));
    for (int y = rows.start; y < rows.end; ++y) {
      const std::uint64_t* r = ref.bits.data() + static_cast<std::size_t>(y) * w;
      const std::uint64_t* o = other.bits.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        // Disparities whose match lies outside the NIR image keep kMaxCost.
        const int last = std::min(nd - 1, rgb_is_left ? x : w - 1 - x);
        const std::uint64_t rx = r[x];
        // __restrict: uint8 pointers may alias anything, which would stop the vectoriser.
        std::uint8_t* __restrict h = hamming.data();
        if (rgb_is_left) {
          const std::uint64_t* ox = o + x;
          for (int d = 0; d <= last; ++d)
            h[d] = static_cast<std::uint8_t>(__builtin_popcountll(rx ^ ox[-d]));
        } else {
          const std::uint64_t* ox = o + x;
          for (int d = 0; d <= last; ++d)
            h[d] = static_cast<std::uint8_t>(__builtin_popcountll(rx ^ ox[d]));
        }
        std::uint8_t* __restrict c = costs.at(x, y);
        for (int d = 0; d <= last; ++d) c[d] = fusedBinaryCost(c[d], h[d], blend);
      }
    }
  });
}

}  // namespace msstereo
