// The argument checks and output sizing of fusedPrematchCosts, shared by the CPU function and the
// device backends so that every backend refuses the same input with the same message.
#pragma once

#include <cstddef>
#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

/// Sizes `v` for a fusedPrematchCosts call and checks its arguments (std::invalid_argument): inputs
/// ref_local, ref_area, other_local, other_area, ref_second, other_second of one size,
/// max_disparity >= 0, second_bits 1..64. Returns the blend's factors.
inline BinaryCostBlend prepareFusedPrematchCosts(const DescriptorImage* const (&inputs)[6],
                                                 int second_bits, double second_weight,
                                                 int max_disparity, CostVolume& v) {
  if (max_disparity < 0) throw std::invalid_argument("fusedPrematchCosts: max_disparity < 0");
  const DescriptorImage& r = *inputs[0];
  for (const DescriptorImage* d : inputs)
    if (d->width != r.width || d->height != r.height ||
        d->bits.size() != static_cast<std::size_t>(d->width) * d->height)
      throw std::invalid_argument("fusedPrematchCosts: the six descriptor images differ in size");
  const BinaryCostBlend blend = binaryCostBlend(second_weight, second_bits);  // checks the bits
  v.width = r.width;
  v.height = r.height;
  v.disparities = max_disparity + 1;
  v.cost.resize(static_cast<std::size_t>(v.width) * v.height * v.disparities);
  return blend;
}

}  // namespace msstereo
