// One pixel's reliable match on a cost volume, as pixelWinners and leftRightConsistent define
// it, for the stages that test a sparse sample of pixels (the sky test, the colour model's fit)
// and so need no whole-image winner maps.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include "msstereo/matching.hpp"

namespace msstereo {

/// The reference pixel's winner (first of equal costs) and its margin (c2 - c1) / max(c2, 1),
/// c2 the least cost more than 1 px away; -1 = no match (every cost kMaxCost).
inline int winnerAt(const CostVolume& costs, int x, int y, float& margin) {
  const std::uint8_t* c = costs.at(x, y);
  int best = 0;
  for (int d = 1; d < costs.disparities; ++d)
    if (c[d] < c[best]) best = d;
  if (c[best] >= CostVolume::kMaxCost) return -1;
  int second = CostVolume::kMaxCost;
  for (int d = 0; d < costs.disparities; ++d)
    if (d < best - 1 || d > best + 1) second = std::min<int>(second, c[d]);
  margin = static_cast<float>(second - c[best]) / static_cast<float>(std::max(second, 1));
  return best;
}

/// The other view's winner at its pixel xo: the reference pixel xo + d (RGB left) or xo - d.
inline int otherWinnerAt(const CostVolume& costs, int xo, int y, bool rgb_is_left) {
  int best = -1, best_cost = CostVolume::kMaxCost;
  for (int d = 0; d < costs.disparities; ++d) {
    const int x = rgb_is_left ? xo + d : xo - d;
    if (x < 0 || x >= costs.width) break;
    const int v = costs.at(x, y)[d];
    if (v < best_cost) best_cost = v, best = d;
  }
  return best;
}

/// The reference pixel's winner if it is at least min_disparity, has a margin of at least
/// `uniqueness` and passes the left-right check within `lr_tolerance`; else -1.
inline int reliableMatchAt(const CostVolume& costs, int x, int y, bool rgb_is_left,
                           double uniqueness, int lr_tolerance, int min_disparity = 0) {
  float margin = 0;
  const int d = winnerAt(costs, x, y, margin);
  if (d < 0 || d < min_disparity || margin < uniqueness) return -1;
  const int xo = rgb_is_left ? x - d : x + d;
  if (xo < 0 || xo >= costs.width) return -1;
  const int other = otherWinnerAt(costs, xo, y, rgb_is_left);
  return other >= 0 && std::abs(other - d) <= lr_tolerance ? d : -1;
}

}  // namespace msstereo
