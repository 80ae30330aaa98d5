// Random cost volumes for the matching tests.
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/matching.hpp"

namespace msstereo::test {

/// Random costs 0..254 with about `share_max` of the elements set to kMaxCost.
inline CostVolume randomVolume(int w, int h, int nd, cv::RNG& rng, double share_max) {
  CostVolume v;
  v.width = w;
  v.height = h;
  v.disparities = nd;
  v.cost.resize(static_cast<std::size_t>(w) * h * nd);
  for (auto& c : v.cost)
    c = rng.uniform(0.0, 1.0) < share_max ? std::uint8_t{CostVolume::kMaxCost}
                                          : static_cast<std::uint8_t>(rng.uniform(0, 255));
  return v;
}

}  // namespace msstereo::test
