// std::lround's rounding (half away from zero) inline, for per-pixel loops: lroundf is a call into
// libm at every use, which cost about a quarter of refineGuesses's first pass.
#pragma once

#include <cmath>

namespace msstereo {

/// The nearest integer, halves away from zero, as std::lround for a finite float in int range;
/// written so that the kernels can do exactly the same in float: v - trunc(v) is exact, where
/// v + 0.5 would round for values just below a half.
inline int roundHalfAway(float v) {
  const float t = std::trunc(v);
  return static_cast<int>(t) + (std::fabs(v - t) >= 0.5f ? (v < 0.f ? -1 : 1) : 0);
}

}  // namespace msstereo
