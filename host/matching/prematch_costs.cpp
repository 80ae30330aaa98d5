// matchDescriptorsForPixels of Algorithm 2: Hamming distances of both descriptors for every
// disparity, combined with the configurable weight into one 8-bit cost. 8 bits keep the
// 1280x1024x101 volume at 132 MB.
#include <opencv2/core/utility.hpp>

#include <array>
#include <cmath>

#include "msstereo/matching.hpp"

namespace msstereo {

int quantizedLocalWeight(double local_weight) {
  return static_cast<int>(std::lround(std::min(1.0, std::max(0.0, local_weight)) * 256.0));
}

void prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                   const DescriptorImage& other_local, const DescriptorImage& other_area,
                   int max_disparity, double local_weight, bool rgb_is_left, CostVolume& v) {
  CV_Assert(max_disparity >= 0);
  v.width = ref_local.width;
  v.height = ref_local.height;
  v.disparities = max_disparity + 1;
  v.cost.resize(static_cast<std::size_t>(v.width) * v.height * v.disparities);
  const int w = v.width;
  const int weight = quantizedLocalWeight(local_weight);
  // combinedCost for every pair of distances: one table look-up instead of the arithmetic.
  std::array<std::uint8_t, 65 * 65> table;
  for (int l = 0; l <= 64; ++l)
    for (int a = 0; a <= 64; ++a) table[l * 65 + a] = combinedCost(l, a, weight);
  cv::parallel_for_(cv::Range(0, v.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const std::uint64_t* rl = ref_local.bits.data() + static_cast<std::size_t>(y) * w;
      const std::uint64_t* ra = ref_area.bits.data() + static_cast<std::size_t>(y) * w;
      const std::uint64_t* ol = other_local.bits.data() + static_cast<std::size_t>(y) * w;
      const std::uint64_t* oa = other_area.bits.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        std::uint8_t* c = v.at(x, y);
        const std::uint64_t l = rl[x], a = ra[x];
        // Only disparities whose match lies inside the other image; the rest keep kMaxCost.
        const int last = std::min(v.disparities - 1, rgb_is_left ? x : w - 1 - x);
        std::fill(c + last + 1, c + v.disparities, static_cast<std::uint8_t>(CostVolume::kMaxCost));
        const std::uint64_t* olx = ol + x;
        const std::uint64_t* oax = oa + x;
        if (rgb_is_left) {
          for (int d = 0; d <= last; ++d)
            c[d] =
                table[__builtin_popcountll(l ^ olx[-d]) * 65 + __builtin_popcountll(a ^ oax[-d])];
        } else {
          for (int d = 0; d <= last; ++d)
            c[d] = table[__builtin_popcountll(l ^ olx[d]) * 65 + __builtin_popcountll(a ^ oax[d])];
        }
      }
    }
  });
}

}  // namespace msstereo
